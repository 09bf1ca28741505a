#include "rl/training_log.h"

#include <cstdio>

#include "rl/ppo_update.h"
#include "rl/rollout_collector.h"

namespace gridrl::rl {

const char* const kMetricsHeader =
    "iteration,env_steps,mean_episode_reward,episodes_completed,violation_fraction,"
    "mean_p_over_penv,mean_q_over_s,powerflow_failures,policy_loss,value_loss,entropy,"
    "approx_kl,clip_fraction,steps_per_s,wall_s";

IterationMetrics iteration_metrics(const IterationTiming& timing, const RolloutSummary& r,
                                   const UpdateStats& u) {
  IterationMetrics m;
  m.iteration = timing.iteration;
  m.env_steps = timing.env_steps;
  m.episodes_completed = r.completed;
  m.mean_episode_reward = r.completed > 0 ? r.reward_sum / r.completed
                                          : (r.partial > 0 ? r.partial_scaled_sum / r.partial : 0);
  m.violation_fraction = r.state.violation_fraction();
  m.mean_p_over_penv = r.state.mean_p_over_penv();
  m.mean_q_over_s = r.state.mean_q_over_s();
  m.powerflow_failures = r.failures;
  m.policy_loss = u.policy_loss;
  m.value_loss = u.value_loss;
  m.entropy = u.entropy;
  m.approx_kl = u.approx_kl;
  m.clip_fraction = u.clip_fraction;
  m.rollout_s = timing.rollout_s;
  m.update_s = timing.update_s;
  m.steps_per_s = timing.samples / (timing.rollout_s + timing.update_s);
  m.wall_s = timing.wall_s;
  return m;
}

std::string metrics_csv_row(const IterationMetrics& m) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%d,%lld,%.10g,%d,%.10g,%.10g,%.10g,%lld,%.10g,%.10g,%.10g,%.10g,%.10g,%.6g,%.6g\n",
                m.iteration, m.env_steps, m.mean_episode_reward, m.episodes_completed,
                m.violation_fraction, m.mean_p_over_penv, m.mean_q_over_s, m.powerflow_failures,
                m.policy_loss, m.value_loss, m.entropy, m.approx_kl, m.clip_fraction, m.steps_per_s,
                m.wall_s);
  return buf;
}

void print_progress(const IterationMetrics& m, int target, double s_per_iteration) {
  std::fprintf(stderr,
               "iter %d/%d  reward %8.3f%s  violations %5.2f%%  P/p_env %.3f  Q/S %+.3f  "
               "%6.0f steps/s  %.2f s/iter (rollout %.2f, update %.2f)  left %.0f s\n",
               m.iteration, target, m.mean_episode_reward, m.episodes_completed > 0 ? "" : "*",
               100 * m.violation_fraction, m.mean_p_over_penv, m.mean_q_over_s, m.steps_per_s,
               s_per_iteration, m.rollout_s, m.update_s, s_per_iteration * (target - m.iteration));
}

}  // namespace gridrl::rl
