// checkpoint.pt: everything a run needs to continue exactly where it stopped (the networks,
// both Adam states, the progress and the metrics rows so far), as a torch::serialize
// archive written atomically.
#pragma once

#include <cstdint>
#include <string>

#include "rl/networks.h"

namespace gridrl::rl {

// Where a run stands at an iteration boundary.
struct TrainingProgress {
  int iteration = 0;
  long long env_steps = 0;
  double wall_s = 0;         // training time so far
  std::string metrics_rows;  // metrics.csv without its header
};

// What a checkpoint must have been made for to be loaded.
struct CheckpointIdentity {
  PolicyKind policy = PolicyKind::kDecentralized;
  int agents = 0;
  std::uint64_t seed = 0;
};

// The networks and optimizers a checkpoint holds.
struct LearnerState {
  ParameterBlock* actor;
  ParameterBlock* critic;
  FlatAdam* actor_adam;
  FlatAdam* critic_adam;
};

void write_checkpoint(const std::string& path, const CheckpointIdentity& id,
                      const TrainingProgress& progress, const LearnerState& learner);
// Loads the networks and optimizer states into `learner`; returns the progress. Throws Error
// naming the file when it is missing or unreadable or was made for another policy kind or
// agent count.
TrainingProgress read_checkpoint(const std::string& path, const CheckpointIdentity& id,
                                 const LearnerState& learner);
// Loads only the actor's parameters (what a trained policy acts with). Throws Error naming the
// file when it is missing or unreadable or its actor is not of the actor's size.
void read_checkpoint_actor(const std::string& path, ParameterBlock* actor);

}  // namespace gridrl::rl
