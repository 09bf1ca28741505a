#include "control/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/atomic_file.h"

namespace gridrl::control {
namespace {

struct Accumulator {  // running sums over agent-steps
  long long steps = 0, violations = 0, p_steps = 0;
  double p_ratio = 0, q_ratio = 0, p_sum = 0, p_env_sum = 0, v_sum = 0;
  double v_min = 1e9, v_max = -1e9;

  void add(const env::PvEnv& e, int i) {
    ++steps;
    const double v = e.v_pu(i);
    if (e.violates(i)) ++violations;
    v_sum += v;
    v_min = std::min(v_min, v);
    v_max = std::max(v_max, v);
    q_ratio += e.q_kvar(i) / e.s_kva(i);
    p_sum += e.p_kw(i);
    p_env_sum += e.p_env_kw(i);
    if (e.p_env_kw(i) > 1e-9) {
      ++p_steps;
      p_ratio += e.p_kw(i) / e.p_env_kw(i);
    }
  }
};

double ratio(double num, long long den) { return den > 0 ? num / static_cast<double>(den) : 0.0; }

}  // namespace

EvaluationResult evaluate(env::PvEnv* env, Controller* controller, const EvaluationOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  EvaluationResult result;
  result.controller = controller->name();
  const int n = env->num_agents();
  result.agents = n;
  result.buses.resize(static_cast<size_t>(n));
  std::vector<Accumulator> per_bus(static_cast<size_t>(n));
  std::vector<double> final_v_sum(static_cast<size_t>(n), 0.0);
  Accumulator all;
  long long final_steps = 0, final_violations = 0;
  std::vector<double> a(static_cast<size_t>(2 * n)), p(static_cast<size_t>(n)),
      q(static_cast<size_t>(n));
  const long long failures_before = env->powerflow_failures();
  double reward_sum = 0;
  for (int e = 0; e < o.episodes; ++e) {
    env->reset(o.seed + static_cast<std::uint64_t>(e));
    controller->reset(*env);
    EpisodeRecord rec;
    rec.episode = e;
    rec.hour = env->hour();
    Accumulator ep;
    bool done = false;
    while (!done) {
      env::StepResult r;
      if (controller->incremental()) {
        controller->act_incremental(*env, a.data());
        r = env->step(a.data());
      } else {
        controller->act(*env, p.data(), q.data());
        r = env->step_setpoints(p.data(), q.data());
      }
      ++result.env_steps;
      rec.reward += r.reward;
      done = r.done;
      if (r.powerflow_failed) {
        rec.failed = true;
        break;
      }
      for (int i = 0; i < n; ++i) {
        ep.add(*env, i);
        all.add(*env, i);
        per_bus[static_cast<size_t>(i)].add(*env, i);
      }
    }
    int final_viol = 0;
    for (int i = 0; i < n; ++i) {
      final_viol += env->violates(i) ? 1 : 0;
      final_v_sum[static_cast<size_t>(i)] += env->v_pu(i);
      result.finals.push_back(FinalState{
          e, i, env->v_pu(i), env->p_env_kw(i) > 1e-9 ? env->p_kw(i) / env->p_env_kw(i) : 1.0,
          env->q_kvar(i) / env->s_kva(i)});
    }
    final_steps += n;
    final_violations += final_viol;
    rec.violation_fraction = ratio(static_cast<double>(ep.violations), ep.steps);
    rec.final_violation_fraction = ratio(final_viol, n);
    rec.v_min_pu = ep.v_min;
    rec.v_max_pu = ep.v_max;
    rec.p_over_penv = ratio(ep.p_ratio, ep.p_steps);
    rec.q_over_s = ratio(ep.q_ratio, ep.steps);
    reward_sum += rec.reward;
    result.episodes.push_back(rec);
  }
  result.mean_episode_reward = o.episodes > 0 ? reward_sum / o.episodes : 0.0;
  result.violation_fraction = ratio(static_cast<double>(all.violations), all.steps);
  result.final_violation_fraction = ratio(static_cast<double>(final_violations), final_steps);
  result.v_min_pu = all.steps > 0 ? all.v_min : 0.0;
  result.v_max_pu = all.steps > 0 ? all.v_max : 0.0;
  result.mean_p_over_penv = ratio(all.p_ratio, all.p_steps);
  result.mean_q_over_s = ratio(all.q_ratio, all.steps);
  result.curtailment_fraction = all.p_env_sum > 0 ? 1.0 - all.p_sum / all.p_env_sum : 0.0;
  result.powerflow_failures = env->powerflow_failures() - failures_before;
  for (int i = 0; i < n; ++i) {
    const Accumulator& b = per_bus[static_cast<size_t>(i)];
    BusRecord& out = result.buses[static_cast<size_t>(i)];
    out.load_name = env->agents()[static_cast<size_t>(i)].load_name;
    out.s_kva = env->s_kva(i);
    out.v_mean = ratio(b.v_sum, b.steps);
    out.v_min = b.v_min;
    out.v_max = b.v_max;
    out.v_final_mean = o.episodes > 0 ? final_v_sum[static_cast<size_t>(i)] / o.episodes : 0.0;
    out.p_over_penv = ratio(b.p_ratio, b.p_steps);
    out.q_over_s = ratio(b.q_ratio, b.steps);
    out.violation_fraction = ratio(static_cast<double>(b.violations), b.steps);
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void write_episode_csv(const EvaluationResult& r, const std::string& path) {
  std::ostringstream out;
  out << "episode,hour,reward,violation_fraction,final_violation_fraction,v_min_pu,v_max_pu,"
         "p_over_penv,q_over_s,powerflow_failed\n";
  char line[256];
  for (const EpisodeRecord& e : r.episodes) {
    std::snprintf(line, sizeof line, "%d,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d\n", e.episode,
                  e.hour, e.reward, e.violation_fraction, e.final_violation_fraction, e.v_min_pu,
                  e.v_max_pu, e.p_over_penv, e.q_over_s, e.failed ? 1 : 0);
    out << line;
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
