// Decentralized (or centralized) PPO with a centralized critic on the PV control problem
// (the paper's Algorithm 2): per iteration, steps_per_update environment steps on K parallel
// environments, GAE, then epochs x shuffled minibatches of Adam on the clipped objective.
// The Trainer runs the parts in order: rollout_collector.h (the environments and the
// sampling), rollout_buffer.h (what a rollout stores, the update's rows), ppo_update.h (the
// epochs and each optimizer step), checkpoint.h and training_log.h (the metrics).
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
// Distributed (docs/distributed.md): with a communicator of P processes, each steps K / P of
// the K environments, every rollout is gathered to all, and all run the same update; only
// process 0 writes DIR's files. Environment k's reset seed and action noise do not depend on
// P, so the metrics and networks are bitwise those of one process with the same K.
//
// Output in DIR, all written atomically after every iteration:
//   checkpoint.pt  networks, Adam states, iteration, env steps, the metrics so far
//   policy.json    the settings trained with (problem, policy, PPO, seed), parameter counts
//   metrics.csv    one row per iteration (columns: kMetricsHeader)
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/communicator.h"
#include "data/load_data.h"
#include "env/vector_env.h"
#include "rl/checkpoint.h"
#include "rl/neighbour_reward.h"
#include "rl/networks.h"
#include "rl/ppo_update.h"
#include "rl/rollout_buffer.h"
#include "rl/rollout_collector.h"
#include "rl/settings.h"
#include "rl/training_log.h"

namespace gridrl::rl {

class DeadbandActor;

class Trainer {
 public:
  // Builds this process's environments (num_threads threads step them; results do not depend
  // on it) and the networks (initialized from torch::manual_seed(seed)). `comm` (kept by
  // reference; it outlives this) is the run's processes. Writes nothing yet.
  // `instance` is settings.problem made ready (problem::build_instance).
  Trainer(const TrainSettings& settings, const std::shared_ptr<const env::Instance>& instance,
          int num_threads, const Communicator& comm = single_process());

  // Restores networks, optimizers, iteration and metrics from DIR/checkpoint.pt. Throws Error
  // naming the file when it is unreadable or was made for other settings.
  void load_checkpoint(const std::string& path);
  void save_checkpoint(const std::string& path) const;
  // One iteration: rollout, GAE, update; returns its metrics (and keeps them).
  IterationMetrics run_iteration();
  // Runs until `iterations` are done, process 0 writing DIR/policy.json first and DIR's files
  // after each iteration and, unless quiet, progress on stderr; `saved(iteration)` runs on
  // process 0 once DIR holds it (the first time before any iteration).
  void train(int iterations, const std::string& out_dir, bool quiet,
             const std::function<void(int)>& saved = {});

  // The parts, for `bench train`; a distributed run's collection ends with the gather.
  void collect_rollout(std::uint64_t seed_iter);
  UpdateStats update(std::uint64_t seed_iter);

  int iteration() const { return progress_.iteration; }
  long long env_steps() const { return progress_.env_steps; }
  const Actor& actor() const { return *actor_; }
  const Critic& critic() const { return *critic_; }
  const TrainSettings& settings() const { return settings_; }
  PolicyFacts facts() const;
  // What the stability caps did at the start ("" without them), for the run's first lines.
  const std::string& gain_cap_note() const { return gain_cap_note_; }
  const std::vector<IterationMetrics>& history() const { return history_; }
  std::string metrics_csv() const;
  int num_agents() const { return n_; }

 private:
  void cap_gains(DeadbandActor* actor);
  std::string gain_cap_note_;
  std::uint64_t iteration_seed(int iteration) const;
  CheckpointIdentity checkpoint_identity() const;
  LearnerState learner() const;
  void write_settings(const std::string& out_dir) const;  // DIR/policy.json
  void write_outputs(const std::string& out_dir) const;

  TrainSettings settings_;
  const Communicator& comm_;
  std::unique_ptr<RolloutCollector> collector_;
  int n_ = 0;
  int heads_ = 1;  // critic heads: 1 (global reward) or n (per-agent rewards)
  std::vector<std::string> load_names_;
  std::unique_ptr<Actor> actor_;
  std::unique_ptr<Critic> critic_;
  std::unique_ptr<PpoUpdate> update_;
  std::unique_ptr<RolloutBuffer> buffer_;       // the whole rollout, every process's copy
  std::unique_ptr<RolloutBuffer> part_buffer_;  // this process's share (distributed runs only)
  RolloutSummary last_rollout_;
  TrainingProgress progress_;  // iteration, env steps, wall time, metrics rows: checkpointed
  std::vector<IterationMetrics> history_;  // this process's iterations
};

}  // namespace gridrl::rl
