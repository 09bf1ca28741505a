#include "control/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/atomic_file.h"
#include "env/feeder_probe.h"
#include "env/step_metrics.h"

namespace gridrl::control {
namespace {

double ratio(double num, long long den) { return den > 0 ? num / static_cast<double>(den) : 0.0; }

}  // namespace

namespace {

// Scratch of the controller's outputs, allocated once per evaluation.
struct ControllerOutputs {
  explicit ControllerOutputs(int n)
      : actions(static_cast<size_t>(2 * n)),
        p_kw(static_cast<size_t>(n)),
        q_kvar(static_cast<size_t>(n)) {}
  std::vector<double> actions, p_kw, q_kvar;
};

env::StepResult run_controller_step(env::PvEnv* env, Controller* controller,
                                    ControllerOutputs* out) {
  return controller_step(env, controller, &out->actions, &out->p_kw, &out->q_kvar);
}

// The certificate at the episode's start (MPPT, unity power factor), or NaN.
double certificate(env::PvEnv* env, const Controller& controller, const EvaluationOptions& o,
                   int e) {
  LoopSlopes slopes;
  if (o.certificate_episodes >= 0 && e >= o.certificate_episodes) return std::nan("");
  if (!controller.loop_slopes(*env, &slopes)) return std::nan("");
  // A controller whose slopes never read the voltage closes no loop through the feeder: no
  // sensitivities (one power flow per agent) are needed.
  return loop_spectral_radius(slopes, slopes.reads_voltage()
                                          ? env::FeederProbe(env).sensitivities_now()
                                          : env::VoltageSensitivities{});
}

// Runs episode e to its end (or its failed power flow); each step's state is added to
// `episode` and to the agent's entry of `per_bus`.
EpisodeRecord run_episode(env::PvEnv* env, Controller* controller, const EvaluationOptions& o,
                          int e, ControllerOutputs* scratch, env::AgentStepTally* episode,
                          std::vector<env::AgentStepTally>* per_bus, long long* env_steps) {
  env->reset(o.seed + static_cast<std::uint64_t>(e));
  controller->reset(*env);
  EpisodeRecord rec;
  rec.episode = e;
  rec.hour = env->hour();
  rec.loop_spectral_radius = certificate(env, *controller, o, e);
  for (bool done = false; !done;) {
    const env::StepResult r = run_controller_step(env, controller, scratch);
    ++*env_steps;
    rec.reward += r.reward;
    done = r.done;
    if (r.powerflow_failed) {
      rec.failed = true;
      break;
    }
    episode->add_step(*env);
    for (int i = 0; i < env->num_agents(); ++i) (*per_bus)[static_cast<size_t>(i)].add(*env, i);
  }
  rec.violation_fraction = episode->violation_fraction();
  rec.v_min_pu = episode->v_min_pu();
  rec.v_max_pu = episode->v_max_pu();
  rec.p_over_penv = episode->mean_p_over_penv();
  rec.q_over_s = episode->mean_q_over_s();
  return rec;
}

BusRecord bus_record(const env::PvEnv& env, int i, const env::AgentStepTally& b,
                     double final_v_mean) {
  BusRecord out;
  out.load_name = env.agents()[static_cast<size_t>(i)].load_name;
  out.s_kva = env.s_kva(i);
  out.v_mean = b.v_mean_pu();
  out.v_min = b.v_min_pu();
  out.v_max = b.v_max_pu();
  out.v_final_mean = final_v_mean;
  out.p_over_penv = b.mean_p_over_penv();
  out.q_over_s = b.mean_q_over_s();
  out.violation_fraction = b.violation_fraction();
  return out;
}

}  // namespace

env::StepResult controller_step(env::PvEnv* env, Controller* controller,
                                std::vector<double>* actions, std::vector<double>* p_kw,
                                std::vector<double>* q_kvar) {
  if (controller->incremental()) {
    controller->act_incremental(*env, actions->data());
    return env->step(actions->data());
  }
  controller->act(*env, p_kw->data(), q_kvar->data());
  return env->step_setpoints(p_kw->data(), q_kvar->data());
}

EvaluationResult evaluate(env::PvEnv* env, Controller* controller, const EvaluationOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  EvaluationResult result;
  result.controller = controller->name();
  const int n = env->num_agents();
  result.agents = n;
  std::vector<env::AgentStepTally> per_bus(static_cast<size_t>(n));
  std::vector<double> final_v_sum(static_cast<size_t>(n), 0.0);
  env::AgentStepTally all;
  long long final_violations = 0;
  ControllerOutputs scratch(n);
  const long long failures_before = env->powerflow_failures();
  double reward_sum = 0;
  controller->design(env);
  std::vector<double> radii;
  for (int e = 0; e < o.episodes; ++e) {
    env::AgentStepTally episode;
    EpisodeRecord rec =
        run_episode(env, controller, o, e, &scratch, &episode, &per_bus, &result.env_steps);
    // The last step's state, per bus (for the distributions of where each controller ends).
    int final_viol = 0;
    for (int i = 0; i < n; ++i) {
      final_viol += env->violates(i) ? 1 : 0;
      final_v_sum[static_cast<size_t>(i)] += env->v_pu(i);
      result.finals.push_back(FinalState{e, i, env->v_pu(i), env::p_over_penv(*env, i),
                                         env->q_kvar(i) / env->s_kva(i)});
    }
    final_violations += final_viol;
    rec.final_violation_fraction = ratio(final_viol, n);
    all.merge(episode);
    reward_sum += rec.reward;
    if (!std::isnan(rec.loop_spectral_radius)) radii.push_back(rec.loop_spectral_radius);
    result.episodes.push_back(rec);
  }
  result.mean_episode_reward = o.episodes > 0 ? reward_sum / o.episodes : 0.0;
  result.violation_fraction = all.violation_fraction();
  result.final_violation_fraction =
      ratio(static_cast<double>(final_violations), static_cast<long long>(n) * o.episodes);
  result.v_min_pu = all.v_min_pu();
  result.v_max_pu = all.v_max_pu();
  result.mean_p_over_penv = all.mean_p_over_penv();
  result.mean_q_over_s = all.mean_q_over_s();
  result.curtailment_fraction = all.curtailment_fraction();
  result.certificate = summarize_certificate(std::move(radii));
  result.powerflow_failures = env->powerflow_failures() - failures_before;
  for (int i = 0; i < n; ++i) {
    const double final_v_mean =
        o.episodes > 0 ? final_v_sum[static_cast<size_t>(i)] / o.episodes : 0.0;
    result.buses.push_back(bus_record(*env, i, per_bus[static_cast<size_t>(i)], final_v_mean));
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void write_episode_csv(const EvaluationResult& r, const std::string& path) {
  std::ostringstream out;
  out << "episode,hour,reward,violation_fraction,final_violation_fraction,v_min_pu,v_max_pu,"
         "p_over_penv,q_over_s,powerflow_failed,loop_spectral_radius\n";
  char line[256];
  for (const EpisodeRecord& e : r.episodes) {
    std::snprintf(line, sizeof line, "%d,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,", e.episode,
                  e.hour, e.reward, e.violation_fraction, e.final_violation_fraction, e.v_min_pu,
                  e.v_max_pu, e.p_over_penv, e.q_over_s, e.failed ? 1 : 0);
    out << line;
    if (!std::isnan(e.loop_spectral_radius)) {
      std::snprintf(line, sizeof line, "%.6f", e.loop_spectral_radius);
      out << line;
    }
    out << "\n";
  }
  write_file_atomic(path, out.str());
}

void write_bus_csv(const EvaluationResult& r, const std::string& path) {
  std::ostringstream out;
  out << "load,s_kva,v_mean_pu,v_min_pu,v_max_pu,v_final_mean_pu,p_over_penv,q_over_s,"
         "violation_fraction\n";
  char line[320];
  for (const BusRecord& b : r.buses) {
    std::snprintf(line, sizeof line, "%s,%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n",
                  b.load_name.c_str(), b.s_kva, b.v_mean, b.v_min, b.v_max, b.v_final_mean,
                  b.p_over_penv, b.q_over_s, b.violation_fraction);
    out << line;
  }
  write_file_atomic(path, out.str());
}

void write_final_state_csv(const EvaluationResult& r, const env::PvEnv& env,
                           const std::string& path) {
  std::ostringstream out;
  out << "episode,load,v_pu,p_over_penv,q_over_s\n";
  char line[256];
  for (const FinalState& f : r.finals) {
    std::snprintf(line, sizeof line, "%d,%s,%.6f,%.6f,%.6f\n", f.episode,
                  env.agents()[static_cast<size_t>(f.agent)].load_name.c_str(), f.v_pu,
                  f.p_over_penv, f.q_over_s);
    out << line;
  }
  write_file_atomic(path, out.str());
}

}  // namespace gridrl::control
