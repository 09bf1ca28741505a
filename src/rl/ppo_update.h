// One PPO update on a filled rollout buffer: GAE and the update's rows, then epochs x
// shuffled minibatches, each an optimizer step (the gradient, closed-form or autograd; the
// joint gradient-norm clip of actor and critic; Adam on each). With --update-shards S > 1 each
// step is sharded_step.h's: the gradient in S parts, the work shared out over the processes.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "common/communicator.h"
#include "rl/networks.h"
#include "rl/ppo_gradient.h"
#include "rl/rollout_buffer.h"
#include "rl/settings.h"
#include "rl/sharded_step.h"

namespace gridrl::rl {

// Means over the update's minibatches (the entropy: of the policy after the update).
struct UpdateStats {
  double policy_loss = 0, value_loss = 0, entropy = 0, approx_kl = 0, clip_fraction = 0;
};

class PpoUpdate {
 public:
  // Updates `actor` and `critic` (kept by pointer; they outlive this) with Adam at the
  // options' learning rates. With options.update_shards > 1 the processes of `comm` (kept by
  // reference) share each step's work (sharded_step.h) and call run() together.
  PpoUpdate(const PpoOptions& options, Actor* actor, Critic* critic,
            const Communicator& comm = single_process());

  // Packs the buffer's rows, then runs the epochs; the minibatch order is drawn from a
  // generator seeded from seed_iter (a stream of its own, not the action noise's).
  UpdateStats run(RolloutBuffer* buffer, std::uint64_t seed_iter);
  // The optimizer step on `batch` consecutive rows starting at `rows`.
  MinibatchLosses minibatch_step(const float* rows, int64_t batch, const RowLayout& layout);

  // Adam states, for checkpoints.
  FlatAdam& actor_adam() { return *actor_adam_; }
  FlatAdam& critic_adam() { return *critic_adam_; }
  const FlatAdam& actor_adam() const { return *actor_adam_; }
  const FlatAdam& critic_adam() const { return *critic_adam_; }

 private:
  // One pass over the buffer's `samples` rows in minibatches, row order[i] as the i-th; adds
  // their losses to `sum`.
  int epoch(const float* rows, const int64_t* order, int64_t samples, const RowLayout& layout,
            UpdateStats* sum);

  PpoOptions options_;
  Actor* actor_;
  Critic* critic_;
  std::unique_ptr<FlatAdam> actor_adam_, critic_adam_;
  PpoGradient gradient_;
  std::unique_ptr<ShardedStep> sharded_;  // update_shards > 1 only
  // The minibatch's rows, gathered from the buffer in the epoch's order just before its step,
  // kept between steps. A shuffled copy of the whole buffer per epoch (77 MB on 8500-Node) went
  // out to memory and was read back minibatch by minibatch; these few rows stay in cache.
  std::vector<float> minibatch_rows_;
};

}  // namespace gridrl::rl
