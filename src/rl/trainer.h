// Decentralized (or centralized) PPO with a centralized critic on the PV control problem
// (the paper's Algorithm 2): per iteration, steps_per_update environment steps on K parallel
// environments, GAE, then epochs x shuffled minibatches of Adam on the clipped objective.
//
// Determinism (docs/learning.md): every iteration resets all environments with
//   seed_iter = seed * 1000003 + iteration * 7919
// and seeds its two torch generators (action noise, minibatch shuffling) from seed_iter. A
// PvEnv's reset depends only on its seed (its hour's regulator states, the power flow started
// from the sources-only voltages), so the environments are built once and an environment with
// a history steps exactly as a new one (tested); an iteration then depends only on the
// networks and optimizer state it starts from, and a checkpoint at an iteration boundary
// makes --resume reproduce the uninterrupted run exactly.
//
// Output in DIR, all written atomically after every iteration:
//   checkpoint.pt  networks, Adam states, iteration, env steps, the metrics so far
//   policy.json    the settings trained with (problem, policy, PPO, seed), parameter counts
//   metrics.csv    one row per iteration (columns: kMetricsHeader)
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "data/load_data.h"
#include "env/vector_env.h"
#include "rl/networks.h"
#include "rl/ppo_gradient.h"
#include "rl/settings.h"

namespace gridrl::rl {

extern const char* const kMetricsHeader;

// The spatial discount of the neighbour reward term: from a voltage sensitivity matrix
// m[i * n + j] = dV_j / dQ_i (PvEnv::voltage_sensitivity), w[i * n + j] = max(0, m_ij / m_ii)
// for j != i, 0 on the diagonal, each row scaled to sum 1 (a row of zeros stays zero). In a
// radial feeder m_ij / m_ii is the share of i's path reactance that j's path shares: 1 for an
// agent on the same service, falling with electrical distance.
std::vector<double> neighbour_coupling(const std::vector<double>& m, int n);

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

struct UpdateStats {
  double policy_loss = 0, value_loss = 0, entropy = 0, approx_kl = 0, clip_fraction = 0;
};

class Trainer {
 public:
  // Builds the environments (num_threads threads step them; results do not depend on it) and
  // the networks (initialized from torch::manual_seed(seed)). Writes nothing yet.
  Trainer(const TrainSettings& settings, std::shared_ptr<const data::LoadData> data,
          const env::FeederSpec& feeder, int num_threads);

  // Restores networks, optimizers, iteration and metrics from DIR/checkpoint.pt. Throws Error
  // naming the file when it is unreadable or was made for other settings.
  void load_checkpoint(const std::string& path);
  void save_checkpoint(const std::string& path) const;
  // One iteration: rollout, GAE, update; returns its metrics (and keeps them).
  IterationMetrics run_iteration();
  // Runs until `iterations` are done, writing DIR's files after each; progress on stderr
  // unless quiet.
  void train(int iterations, const std::string& out_dir, bool quiet);

  // The parts, for `bench train`.
  void collect_rollout(std::uint64_t seed_iter);
  UpdateStats update(std::uint64_t seed_iter);

  int iteration() const { return iteration_; }
  long long env_steps() const { return env_steps_; }
  const Actor& actor() const { return *actor_; }
  const Critic& critic() const { return *critic_; }
  const TrainSettings& settings() const { return settings_; }
  PolicyFacts facts() const;
  const std::vector<IterationMetrics>& history() const { return history_; }
  std::string metrics_csv() const;
  int num_agents() const { return n_; }

 private:
  struct RolloutSummary {
    double reward_sum = 0, partial_scaled_sum = 0;
    int completed = 0, partial = 0;
    long long agent_steps = 0, violations = 0, penv_steps = 0, failures = 0;
    double p_over_penv_sum = 0, q_over_s_sum = 0;
  };
  std::uint64_t iteration_seed(int iteration) const;
  void record_state_metrics();
  void write_outputs(const std::string& out_dir) const;
  // Gradient (by hand, ppo_gradient.h), joint clip and Adam on `batch` rows of the buffer.
  UpdateStats minibatch_step(const float* rows, int64_t batch);
  // agent_rew_d_ += neighbor_weight x coupling_ x agent_v_d_, per environment.
  void add_neighbour_terms();

  TrainSettings settings_;
  std::shared_ptr<const data::LoadData> data_;
  env::FeederSpec feeder_;
  int num_threads_ = 1;
  std::unique_ptr<env::VectorEnv> venv_;
  int n_ = 0, envs_ = 0, steps_per_env_ = 0;
  int heads_ = 1;  // critic heads: 1 (global reward) or n (per-agent rewards)
  std::unique_ptr<Actor> actor_;
  std::unique_ptr<Critic> critic_;
  std::unique_ptr<FlatAdam> actor_adam_, critic_adam_;
  std::unique_ptr<PpoGradient> gradient_;
  std::vector<std::string> load_names_;
  int iteration_ = 0;
  long long env_steps_ = 0;
  double wall_s_ = 0;
  std::vector<IterationMetrics> history_;
  std::string metrics_rows_;  // metrics.csv without the header

  // Rollout buffers, allocated once: [T, K, ...]; logprobs, values and rewards [T, K, heads].
  torch::Tensor obs_, actions_, logprobs_, values_, rewards_, dones_, next_value_, noise_;
  // Update input: one row per sample, ppo_gradient.h's RowLayout.
  torch::Tensor rows_;
  std::vector<double> obs_d_, act_d_, rew_d_, agent_rew_d_, agent_v_d_;
  std::vector<double> coupling_;  // neighbour_coupling, n x n (empty: no neighbour term)
  std::unique_ptr<bool[]> done_b_, failed_b_;
  RolloutSummary last_rollout_;
};

}  // namespace gridrl::rl
