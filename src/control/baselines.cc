#include "control/baselines.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace gridrl::control {
namespace {

// Applies the inverter circle with the chosen priority (P is already <= p_env).
void limit(Priority priority, double s, double* p, double* q) {
  if ((*p) * (*p) + (*q) * (*q) <= s * s) return;
  if (priority == Priority::kReactive) {
    *q = std::clamp(*q, -s, s);
    *p = std::min(*p, std::sqrt(std::max(0.0, s * s - (*q) * (*q))));
  } else {
    const double q_max = std::sqrt(std::max(0.0, s * s - (*p) * (*p)));
    *q = std::clamp(*q, -q_max, q_max);
  }
}

class Mppt : public Controller {
 public:
  std::string name() const override { return "none"; }
  bool loop_slopes(const env::PvEnv& env, LoopSlopes* out) const override {
    *out = LoopSlopes(env.num_agents());  // constant setpoints: no feedback at all
    return true;
  }
  void act(const env::PvEnv& env, double* p_kw, double* q_kvar) override {
    for (int i = 0; i < env.num_agents(); ++i) {
      p_kw[i] = env.p_env_kw(i);
      q_kvar[i] = 0;
    }
  }
};

class Curves : public Controller {
 public:
  Curves(const BaselineOptions& o, bool vv, bool vw) : o_(o), vv_(vv), vw_(vw) {}
  std::string name() const override {
    return vv_ && vw_ ? "voltvar-voltwatt" : (vv_ ? "voltvar" : "voltwatt");
  }
  // Proportional laws (no memory): their curves' steepest slopes.
  bool loop_slopes(const env::PvEnv& env, LoopSlopes* out) const override {
    *out = LoopSlopes(env.num_agents());
    const VoltVarCurve& c = o_.volt_var;
    const double q_slope =
        std::max(std::fabs(c.q1 - c.q2) / (c.v2 - c.v1), std::fabs(c.q4 - c.q3) / (c.v4 - c.v3));
    const VoltWattCurve& w = o_.volt_watt;
    const double p_slope = std::fabs(w.p1 - w.p2) / (w.v2 - w.v1);  // pu of rated P
    for (int i = 0; i < env.num_agents(); ++i) {
      if (vv_) out->per_v[static_cast<size_t>(2 * i + 1)] = -q_slope;
      if (vw_) out->per_v[static_cast<size_t>(2 * i)] = -p_slope * env.p_rated_kw(i) / env.s_kva(i);
    }
    return true;
  }
  void act(const env::PvEnv& env, double* p_kw, double* q_kvar) override {
    for (int i = 0; i < env.num_agents(); ++i) {
      const double s = env.s_kva(i);
      const double v = env.measured_v_pu(i);
      double p = env.p_env_kw(i);
      if (vw_) p = std::min(p, volt_watt_p_pu(o_.volt_watt, v) * env.p_rated_kw(i));
      double q = vv_ ? volt_var_q_pu(o_.volt_var, v) * s : 0.0;
      limit(o_.priority, s, &p, &q);
      p_kw[i] = p;
      q_kvar[i] = q;
    }
  }

 private:
  BaselineOptions o_;
  bool vv_, vw_;
};

// Integral Volt-VAR; `stable` chooses each inverter's gain from the feeder's sensitivities in
// design() (voltvar-stable), otherwise every gain is integral_gain.
class IntegralVoltVar : public Controller {
 public:
  IntegralVoltVar(const BaselineOptions& o, bool stable) : o_(o), stable_(stable) {}
  std::string name() const override { return stable_ ? "voltvar-stable" : "voltvar-integral"; }
  void design(env::PvEnv* env) override {
    gain_.assign(static_cast<size_t>(env->num_agents()), o_.integral_gain);
    if (stable_) {
      gain_ =
          stable_integral_gains(design_sensitivities(env), o_.integral_gain, o_.stable_gain_budget);
    }
  }
  bool loop_slopes(const env::PvEnv& env, LoopSlopes* out) const override {
    *out = LoopSlopes(env.num_agents());
    for (int i = 0; i < env.num_agents(); ++i) out->set_integral_q(i, gain(i));
    return true;
  }
  void act(const env::PvEnv& env, double* p_kw, double* q_kvar) override {
    const VoltVarCurve& c = o_.volt_var;
    const double q_floor = std::min(c.q4, 0.0), q_ceiling = std::max(c.q1, 0.0);
    for (int i = 0; i < env.num_agents(); ++i) {
      const double s = env.s_kva(i);
      const double v = env.measured_v_pu(i);
      // Error toward the dead band: positive when V is low (inject), negative when high.
      const double error = v < c.v2 ? c.v2 - v : (v > c.v3 ? c.v3 - v : 0.0);
      const double step = std::clamp(gain(i) * error, -o_.integral_max_step, o_.integral_max_step);
      double q = std::clamp(env.q_kvar(i) / s + step, q_floor, q_ceiling) * s;
      double p = env.p_env_kw(i);
      limit(o_.priority, s, &p, &q);
      p_kw[i] = p;
      q_kvar[i] = q;
    }
  }

 private:
  // Before design() (a caller that never designs): the rule's own gain.
  double gain(int i) const {
    return static_cast<size_t>(i) < gain_.size() ? gain_[static_cast<size_t>(i)] : o_.integral_gain;
  }
  BaselineOptions o_;
  bool stable_;
  std::vector<double> gain_;
};

}  // namespace

std::vector<double> stable_integral_gains(const env::VoltageSensitivities& x, double rule_gain,
                                          double budget) {
  std::vector<double> gains = q_column_sums(x);
  for (double& g : gains) g = g > 0 ? std::min(rule_gain, budget / g) : rule_gain;
  // The 1-norm bound keeps every mode's size within the budget but not its direction: on
  // unbalanced, resistive feeders X_Q G has complex modes that a gain of the bound's size
  // still drives outside the unit circle. Shrink all gains together until they are inside it.
  const double alpha = stable_gain_scale(x, gains, {}, kStableGainMargin);
  for (double& g : gains) g *= alpha;
  return gains;
}

env::VoltageSensitivities design_sensitivities(env::PvEnv* env, std::uint64_t seed) {
  env->reset(seed);
  const std::vector<double> off(static_cast<size_t>(env->num_agents()), 0.0);
  std::vector<double> v(off.size());
  double reward = 0;
  env::VoltageSensitivities x;
  if (!env::FeederProbe(env).probe(off.data(), off.data(), 1e-10, v.data(), &reward, &x)) {
    throw Error("voltvar-stable: the feeder with every inverter off does not solve");
  }
  return x;
}

std::vector<std::string> baseline_names() {
  return {"none", "voltvar", "voltvar-integral", "voltvar-stable", "voltwatt", "voltvar-voltwatt"};
}

std::unique_ptr<Controller> make_baseline(const std::string& name, const BaselineOptions& o) {
  if (!o.volt_var.IsValid()) throw Error("Volt-VAR curve needs v1 < v2 <= v3 < v4");
  if (!o.volt_watt.IsValid()) throw Error("Volt-Watt curve needs v1 < v2 and p2 <= p1");
  if (name == "none" || name == "mppt") return std::make_unique<Mppt>();
  if (name == "voltvar") return std::make_unique<Curves>(o, true, false);
  if (name == "voltwatt") return std::make_unique<Curves>(o, false, true);
  if (name == "voltvar-voltwatt") return std::make_unique<Curves>(o, true, true);
  if (name == "voltvar-integral") return std::make_unique<IntegralVoltVar>(o, false);
  if (name == "voltvar-stable") return std::make_unique<IntegralVoltVar>(o, true);
  std::string known;
  for (const std::string& n : baseline_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown controller '" + name + "' (known: " + known + ", policy:DIR)");
}

Priority parse_priority(const std::string& text) {
  if (text == "reactive" || text == "q") return Priority::kReactive;
  if (text == "active" || text == "p") return Priority::kActive;
  throw Error("unknown priority '" + text + "' (use reactive or active)");
}

}  // namespace gridrl::control
