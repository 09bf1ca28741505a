// What training reports per iteration: the metrics, their metrics.csv row and the progress
// line on stderr (docs/learning.md lists the columns).
#pragma once

#include <string>

namespace gridrl::rl {

struct RolloutSummary;
struct UpdateStats;

extern const char* const kMetricsHeader;

struct IterationMetrics {
  int iteration = 0;
  long long env_steps = 0;         // total so far
  double mean_episode_reward = 0;  // completed episodes (see episodes_completed)
  int episodes_completed = 0;      // 0: reward is partial returns scaled to an episode
  double violation_fraction = 0;   // agent-steps with |1 - V| > delta
  double mean_p_over_penv = 0;     // over agent-steps with p_env > 0
  double mean_q_over_s = 0;
  long long powerflow_failures = 0;                     // in this iteration
  double policy_loss = 0, value_loss = 0, entropy = 0;  // means over minibatches
  double approx_kl = 0, clip_fraction = 0;
  double rollout_s = 0, update_s = 0;
  double steps_per_s = 0;  // env steps / (rollout + update) time
  double wall_s = 0;       // total training time so far (continues on resume)
};

// Where an iteration stands once done, and how long its two parts took.
struct IterationTiming {
  int iteration = 0;
  long long env_steps = 0;  // total so far, this iteration's included
  long long samples = 0;    // this iteration's env steps
  double rollout_s = 0, update_s = 0;
  double wall_s = 0;  // total training time so far
};

// The iteration's metrics from what its rollout and its update reported.
IterationMetrics iteration_metrics(const IterationTiming& timing, const RolloutSummary& rollout,
                                   const UpdateStats& update);
// One metrics.csv row (kMetricsHeader's columns), newline-terminated.
std::string metrics_csv_row(const IterationMetrics& m);
// The progress line on stderr: `m` of `target` iterations, s_per_iteration the mean time of
// this run's iterations so far (the time left is estimated from it).
void print_progress(const IterationMetrics& m, int target, double s_per_iteration);

}  // namespace gridrl::rl
