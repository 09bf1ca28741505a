// Rollout collection: steps the K environments for steps_per_update / K steps with actions
// sampled from the actor, and stores what the update needs (observations, actions, their
// log-probabilities, the critic's values, rewards, episode ends) in a RolloutBuffer.
//
// The environments are built once. Every collection resets them from its seed; a PvEnv's
// reset depends only on that seed, so an environment with a history steps exactly as a new
// one (docs/learning.md, "Determinism and resume").
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "data/load_data.h"
#include "env/vector_env.h"
#include "rl/networks.h"
#include "rl/rollout_buffer.h"
#include "rl/settings.h"

namespace gridrl::rl {

// What one collection reports besides the buffer.
struct RolloutSummary {
  double reward_sum = 0;          // returns of the episodes completed in the rollout
  int completed = 0;              // their count
  double partial_scaled_sum = 0;  // returns of the episodes the rollout's end cut, each
  int partial = 0;                // scaled to a whole episode, and their count
  long long failures = 0;         // failed power flows
  env::AgentStepTally state;      // the states the actions produced (env/step_metrics.h)
};

class RolloutCollector {
 public:
  // Builds settings.ppo.num_envs environments (num_threads threads step them; results do not
  // depend on it) and, with a neighbour reward weight, the agents' coupling.
  RolloutCollector(const TrainSettings& settings, std::shared_ptr<const data::LoadData> data,
                   const env::FeederSpec& feeder, int num_threads);

  // Resets the environments from seed_iter (environment k: seed_iter + k), then fills
  // `buffer` with steps_per_env steps; the action noise is drawn from a generator seeded
  // seed_iter.
  RolloutSummary collect(std::uint64_t seed_iter, const Actor& actor, const Critic& critic,
                         RolloutBuffer* buffer);

  int num_agents() const { return n_; }
  int steps_per_env() const { return steps_per_env_; }
  int num_envs() const { return envs_; }
  // Value heads the rewards are stored for: 1 (global reward) or n (per-agent rewards).
  int heads() const { return heads_; }
  // The environments' agents (all environments have the same).
  const std::vector<env::Agent>& agents() { return venv_->env(0).agents(); }

 private:
  // Samples step t's actions (stored unclipped, and scored) and the critic's values.
  void choose_actions(int t, const Actor& actor, const Critic& critic, const torch::Tensor& std,
                      at::Generator& noise, RolloutBuffer* buffer);
  // Steps the environments with them and stores step t's rewards and episode ends.
  void step_environments(int t, RolloutBuffer* buffer, RolloutSummary* summary);
  // The critic's bootstrap values of the last observations; the cut episodes' returns.
  void finish(const Critic& critic, RolloutBuffer* buffer, RolloutSummary* summary);

  std::unique_ptr<env::VectorEnv> venv_;
  int n_ = 0, envs_ = 0, steps_per_env_ = 0, heads_ = 1;
  double episode_steps_ = 0, neighbor_weight_ = 0;
  std::vector<double> coupling_;  // neighbour_coupling, n x n (empty: no neighbour term)
  // The environments' inputs and outputs, [K, ...], allocated once; obs_view_ and act_view_
  // are tensors over obs_d_ and act_d_.
  std::vector<double> obs_d_, act_d_, rew_d_, agent_rew_d_, agent_v_d_;
  std::unique_ptr<bool[]> done_b_, failed_b_;
  torch::Tensor obs_view_, act_view_, noise_;
  std::vector<double> episode_return_;  // per environment, of its running episode
  std::vector<int> episode_length_;
  std::vector<env::AgentStepTally> tallies_;  // per environment, of this collection
};

}  // namespace gridrl::rl
