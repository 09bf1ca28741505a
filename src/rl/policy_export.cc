#include "rl/policy_export.h"

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/atomic_file.h"
#include "common/error.h"
#include "control/evaluate.h"
#include "rl/deadband_actor.h"
#include "rl/policy_export_c.h"

namespace gridrl::rl {
namespace {

constexpr double kVoltageScale = 0.05;  // x = (V - 1) / 0.05 (deadband_actor.h)

const char* measure_name(env::VoltageMeasure m) {
  switch (m) {
    case env::VoltageMeasure::kPositiveSequence:
      return "positive-sequence";
    case env::VoltageMeasure::kMeanPhase:
      return "mean-phase";
    case env::VoltageMeasure::kLineToLine:
      return "line-to-line";
  }
  return "";
}

// C99's exact text of a double or a float ("%a"): no digit is lost on the way to the C side.
std::string hex(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

// The law in plain units, one inverter: what an engineer reads (inverters.csv, law.json).
struct PlainTerms {
  double q_low_pu, q_high_pu;             // Q dead band
  double q_absorb_gain, q_inject_gain;    // kvar per pu of voltage beyond it, per step
  double p_threshold_pu;                  // P curtailed above it
  double p_curtail_gain, p_return_gain;   // kW per pu of voltage, per step
  double q_step_max_kvar, p_step_max_kw;  // the largest change per step
};

PlainTerms plain_terms(const PolicyLaw& law, const InverterLaw& inv) {
  using A = DeadbandActor;
  const double q_step = law.dq_max_frac * inv.s_kva, p_step = law.dp_max_frac * inv.s_kva;
  PlainTerms t;
  t.q_low_pu = 1 - kVoltageScale * inv.e[A::kBandLow];
  t.q_high_pu = 1 + kVoltageScale * inv.e[A::kBandHigh];
  t.q_absorb_gain = inv.e[A::kGainHigh] * q_step / kVoltageScale;
  t.q_inject_gain = inv.e[A::kGainLow] * q_step / kVoltageScale;
  t.p_threshold_pu = 1 + kVoltageScale * inv.e[A::kPThreshold];
  t.p_curtail_gain = law.q_only ? 0 : inv.e[A::kCurtailGain] * p_step / kVoltageScale;
  t.p_return_gain = law.q_only ? 0 : inv.e[A::kReturnGain] * p_step / kVoltageScale;
  t.q_step_max_kvar = q_step;
  t.p_step_max_kw = law.q_only ? 0 : p_step;
  return t;
}

std::string csv_text(const PolicyLaw& law) {
  std::ostringstream out;
  out << "agent,load,bus,nodes,measure,s_kva,p_rated_kw,q_deadband_low_pu,q_deadband_high_pu,"
         "q_absorb_kvar_per_pu_step,q_inject_kvar_per_pu_step,p_threshold_pu,"
         "p_curtail_kw_per_pu_step,p_return_kw_per_pu_step,q_step_max_kvar,p_step_max_kw\n";
  char buf[512];
  for (size_t i = 0; i < law.inverters.size(); ++i) {
    const InverterLaw& inv = law.inverters[i];
    const PlainTerms t = plain_terms(law, inv);
    std::snprintf(
        buf, sizeof buf, "%zu,%s,%s,%s,%s,%.6g,%.6g,%.6f,%.6f,%.6g,%.6g,%.6f,%.6g,%.6g,%.6g,%.6g\n",
        i, inv.load.c_str(), inv.bus.c_str(), inv.nodes.c_str(), inv.measure.c_str(), inv.s_kva,
        inv.p_rated_kw, t.q_low_pu, t.q_high_pu, t.q_absorb_gain, t.q_inject_gain, t.p_threshold_pu,
        t.p_curtail_gain, t.p_return_gain, t.q_step_max_kvar, t.p_step_max_kw);
    out << buf;
  }
  return out.str();
}

nlohmann::json law_json(const PolicyLaw& law) {
  nlohmann::json j;
  j["form"] = "dead-band";
  j["dp_max_frac"] = law.dp_max_frac;
  j["dq_max_frac"] = law.dq_max_frac;
  j["delta"] = law.delta;
  j["q_only"] = law.q_only;
  j["inverters"] = nlohmann::json::array();
  for (const InverterLaw& inv : law.inverters) {
    const PlainTerms t = plain_terms(law, inv);
    nlohmann::json e = nlohmann::json::array();
    for (float v : inv.e) e.push_back(hex(v));
    j["inverters"].push_back({{"load", inv.load},
                              {"bus", inv.bus},
                              {"nodes", inv.nodes},
                              {"measure", inv.measure},
                              {"s_kva", inv.s_kva},
                              {"p_rated_kw", inv.p_rated_kw},
                              {"q_deadband_pu", {t.q_low_pu, t.q_high_pu}},
                              {"q_absorb_kvar_per_pu_step", t.q_absorb_gain},
                              {"q_inject_kvar_per_pu_step", t.q_inject_gain},
                              {"p_threshold_pu", t.p_threshold_pu},
                              {"p_curtail_kw_per_pu_step", t.p_curtail_gain},
                              {"p_return_kw_per_pu_step", t.p_return_gain},
                              {"q_step_max_kvar", t.q_step_max_kvar},
                              {"p_step_max_kw", t.p_step_max_kw},
                              {"g_hi_b_hi_g_lo_b_lo_c_b_p_r", e}});
  }
  return j;
}

std::string inverters_header(const PolicyLaw& law) {
  std::ostringstream out;
  out << "/* gridrl_inverters.h: the parameters of " << law.inverters.size()
      << " inverters' learned law, written by `gridrl export` (see gridrl_policy.h). */\n"
         "#ifndef GRIDRL_INVERTERS_H\n#define GRIDRL_INVERTERS_H\n\n#include "
         "\"gridrl_policy.h\"\n\n"
      << "#define GRIDRL_INVERTER_COUNT " << law.inverters.size() << "\n\n"
      << "static const gridrl_limits gridrl_policy_limits = {" << hex(law.dp_max_frac) << ", "
      << hex(law.dq_max_frac) << ", " << (law.q_only ? 1 : 0) << "};\n\n"
      << "/* load, S kVA, rated P kW, then g_hi, b_hi, g_lo, b_lo, c, b_P, r */\n"
      << "static const gridrl_inverter gridrl_inverters[GRIDRL_INVERTER_COUNT] = {\n";
  for (const InverterLaw& inv : law.inverters) {
    out << "    {\"" << inv.load << "\", " << hex(inv.s_kva) << ", " << hex(inv.p_rated_kw);
    for (float v : inv.e) out << ", " << hex(v) << "f";
    out << "},\n";
  }
  out << "};\n\n#endif /* GRIDRL_INVERTERS_H */\n";
  return out.str();
}

}  // namespace

PolicyLaw policy_law(const PolicyController& policy, env::PvEnv& env) {
  if (policy.settings().policy != PolicyKind::kDeadband) {
    throw Error(std::string("gridrl export writes dead-band policies (the default method); this "
                            "one is ") +
                policy_kind_name(policy.settings().policy) +
                ", whose law is a neural network without a plain form");
  }
  const std::vector<env::Agent>& agents = env.agents();
  PolicyLaw law;
  law.dp_max_frac = env.config().dp_max_frac;
  law.dq_max_frac = env.config().dq_max_frac;
  law.delta = env.config().delta;
  law.q_only = env.config().q_only;
  // exp(theta) as evaluate's mean action computes it (the same torch op on the same tensor).
  torch::NoGradGuard no_grad;
  const torch::Tensor e = policy.actor().block().param(0).exp().contiguous();
  const float* ev = e.data_ptr<float>();
  const powerflow::Network& net = env.powerflow().network();
  for (size_t i = 0; i < agents.size(); ++i) {
    const env::Agent& a = agents[i];
    InverterLaw inv;
    inv.load = a.load_name;
    inv.measure = measure_name(a.measure);
    for (int k = 0; k < a.phases; ++k) {
      const int node = a.nodes[static_cast<size_t>(k)];
      if (node < 0) continue;
      const std::string name = net.node_name(node);  // "bus.n"
      const size_t dot = name.rfind('.');
      inv.bus = name.substr(0, dot);
      inv.nodes += (inv.nodes.empty() ? "" : ".") + name.substr(dot + 1);
    }
    inv.s_kva = a.s_kva;
    inv.p_rated_kw = a.p_rated_kw;
    for (size_t k = 0; k < inv.e.size(); ++k) inv.e[k] = ev[i * inv.e.size() + k];
    law.inverters.push_back(inv);
  }
  return law;
}

void write_policy_law(const PolicyLaw& law, const std::string& dir) {
  std::filesystem::create_directories(dir);
  write_file_atomic(dir + "/inverters.csv", csv_text(law));
  write_file_atomic(dir + "/law.json", law_json(law).dump(2) + "\n");
  write_file_atomic(dir + "/gridrl_policy.h", kPolicyHeaderC);
  write_file_atomic(dir + "/gridrl_inverters.h", inverters_header(law));
  write_file_atomic(dir + "/check.c", kCheckProgramC);
}

long long write_check_vectors(PolicyController* policy, env::PvEnv* env, int episodes,
                              std::uint64_t seed, const std::string& path) {
  const int n = env->num_agents();
  std::vector<double> actions(static_cast<size_t>(2 * n)), p(static_cast<size_t>(n)),
      q(static_cast<size_t>(n)), before(static_cast<size_t>(5 * n));
  std::ostringstream out;
  out << "episode,step,inverter,v_pu,p_kw,q_kvar,prev_load_kw,prev_load_kvar,p_avail_kw,load_kw,"
         "load_kvar,a_p,a_q,p_next_kw,q_next_kvar\n";
  long long rows = 0;
  for (int e = 0; e < episodes; ++e) {
    env->reset(seed + static_cast<std::uint64_t>(e));  // as control::evaluate
    policy->reset(*env);
    for (int t = 0;; ++t) {
      for (int i = 0; i < n; ++i) {
        const size_t b = static_cast<size_t>(5 * i);
        before[b] = env->measured_v_pu(i);
        before[b + 1] = env->p_kw(i);
        before[b + 2] = env->q_kvar(i);
        before[b + 3] = env->load_p_kw(i);
        before[b + 4] = env->load_q_kvar(i);
      }
      const env::StepResult r = control::controller_step(env, policy, &actions, &p, &q);
      if (r.powerflow_failed) break;
      for (int i = 0; i < n; ++i) {
        const size_t b = static_cast<size_t>(5 * i), k = static_cast<size_t>(i);
        out << e << ',' << t << ',' << i << ',' << hex(before[b]) << ',' << hex(before[b + 1])
            << ',' << hex(before[b + 2]) << ',' << hex(before[b + 3]) << ',' << hex(before[b + 4])
            << ',' << hex(env->p_env_kw(i)) << ',' << hex(env->load_p_kw(i)) << ','
            << hex(env->load_q_kvar(i)) << ',' << hex(actions[2 * k]) << ','
            << hex(actions[2 * k + 1]) << ',' << hex(env->p_kw(i)) << ',' << hex(env->q_kvar(i))
            << '\n';
        ++rows;
      }
      if (r.done) break;
    }
  }
  write_file_atomic(path, out.str());
  return rows;
}

}  // namespace gridrl::rl
