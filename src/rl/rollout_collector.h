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

// One environment's share of a collection. A run split over processes gathers these and sums
// them in environment order (summarize), so its summary is bitwise the one-process run's.
struct EnvRolloutStats {
  double completed_return_sum = 0;  // returns of its episodes completed in the rollout
  int completed = 0;
  double cut_return = 0;  // of the episode the rollout's end cut after cut_length steps
  int cut_length = 0;     // (0: the rollout ended with an episode)
  long long failures = 0;
  env::AgentStepTally state;

  static constexpr int kPackedSize = 5 + env::AgentStepTally::kPackedSize;
  void pack(double* out) const;
  static EnvRolloutStats unpack(const double* in);
};

// The rollout's summary from its environments' stats; an episode cut after L of its
// episode_steps steps counts as its return x episode_steps / L.
RolloutSummary summarize(const std::vector<EnvRolloutStats>& envs, double episode_steps);

// Which of a run's environments a collector steps: `count` of them from global index `first`
// (a process's share in a distributed run; all of them in one process).
struct EnvShare {
  int first = 0;
  int count = 0;  // 0: all
};

class RolloutCollector {
 public:
  // Builds the share's environments of the run's settings.ppo.num_envs (num_threads threads
  // step them; results do not depend on it) and, with a neighbour reward weight, the agents'
  // coupling.
  RolloutCollector(const TrainSettings& settings,
                   const std::shared_ptr<const env::Instance>& instance, int num_threads,
                   EnvShare share = {});

  // Resets the environments from seed_iter (the run's environment k: seed_iter + k), then
  // fills `buffer` ([steps_per_env, share's count, ...]) with steps_per_env steps. The action
  // noise is drawn from a generator seeded seed_iter for all the run's environments, this
  // share's rows used, so an environment's noise does not depend on how the run is split.
  // Returns the share's environments' stats.
  std::vector<EnvRolloutStats> collect(std::uint64_t seed_iter, const Actor& actor,
                                       const Critic& critic, RolloutBuffer* buffer);

  int num_agents() const { return n_; }
  int steps_per_env() const { return steps_per_env_; }
  int num_envs() const { return envs_; }  // this collector's (the share's count)
  // The first environment, for design-time probes before the first collection (which resets
  // every environment from its seed).
  env::PvEnv& design_env() { return venv_->env(0); }
  // Value heads the rewards are stored for: 1 (global reward) or n (per-agent rewards).
  int heads() const { return heads_; }
  // The environments' agents (all environments have the same).
  const std::vector<env::Agent>& agents() { return venv_->env(0).agents(); }

 private:
  // Samples step t's actions (stored unclipped, and scored) and the critic's values, one
  // environment's row at a time: its numbers then do not depend on how many environments
  // are evaluated together, so a run split over processes samples what one process does.
  void choose_actions(int t, const Actor& actor, const Critic& critic, at::Generator& noise,
                      RolloutBuffer* buffer);
  // The policy's std, 1 / std and per-head log-normalizer for this collection.
  void prepare_policy_noise(const Actor& actor);
  // Steps the environments with them and stores step t's rewards and episode ends (with
  // bootstrap_truncated, a truncated episode's last reward gets gamma x its last state's value).
  void step_environments(int t, const Critic& critic, RolloutBuffer* buffer);
  // gamma x the critic's values of environment k's final observation, added to its rewards.
  void bootstrap_truncated(int t, int64_t k, const Critic& critic, RolloutBuffer* buffer);
  // The critic's bootstrap values of the last observations; the cut episodes' returns.
  void finish(const Critic& critic, RolloutBuffer* buffer);

  std::unique_ptr<env::VectorEnv> venv_;
  int n_ = 0, envs_ = 0, run_envs_ = 0, first_env_ = 0, steps_per_env_ = 0, heads_ = 1;
  double neighbor_weight_ = 0;
  double gamma_ = 0;
  bool bootstrap_truncated_ = false;
  std::vector<double> final_obs_d_;  // [K, 2n]: truncated episodes' last observations
  std::vector<float> final_values_;  // one environment's heads' values of it
  std::vector<double> coupling_;     // neighbour_coupling, n x n (empty: no neighbour term)
  // The environments' inputs and outputs, [K, ...], allocated once; obs_view_ and act_view_
  // are tensors over obs_d_ and act_d_.
  std::vector<double> obs_d_, act_d_, rew_d_, agent_rew_d_, agent_v_d_;
  std::unique_ptr<bool[]> done_b_, failed_b_;
  torch::Tensor obs_view_, act_view_;
  // The policy's std and 1 / std per action, and log-normalizer per head, for a collection.
  std::vector<float> std_, inv_std_;
  std::vector<double> log_norm_;
  std::vector<float> mean_row_, obs_row_;  // one environment's mean action, observation
  KernelScratch scratch_;
  torch::Tensor noise_;                 // [run's environments, 2n]
  torch::Tensor share_noise_;           // this share's rows of it
  std::vector<double> episode_return_;  // per environment, of its running episode
  std::vector<int> episode_length_;
  std::vector<env::AgentStepTally> tallies_;  // per environment, of this collection
  std::vector<EnvRolloutStats> stats_;        // per environment, of this collection
};

}  // namespace gridrl::rl
