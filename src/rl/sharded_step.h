// PPO's optimizer step with each minibatch's gradient in S fixed parts (`--update-shards S`),
// split over the P processes of a distributed run (P dividing S; docs/distributed.md):
//   1. process r computes parts [r S / P, (r + 1) S / P) of the gradient (ppo_gradient.h's
//      GradientShard);
//   2. the joint parameter vector (the actor's, then the critic's) is cut into P slices of
//      whole 4,096-float blocks; an alltoall gives process r every part's gradient on slice r,
//      which it sums in part order 0, 1, ..., S - 1;
//   3. the joint norm for the gradient clip is the sum, in block order, of each block's sum of
//      squares (an allgather of one double per block);
//   4. process r runs Adam on slice r only, and an allgather of the slices gives every process
//      the new parameters (then the actor's projection, on the whole actor, in every process).
// Every step is the same arithmetic in the same order whatever P, so one process with S parts
// gives bitwise what P processes give; each process does 1 / P of the gradient, of Adam and of
// the clip. S = 1 is PpoUpdate's own path (ppo_update.h), not this one: it sums the norm in
// another order.
#pragma once

#include <cstdint>
#include <vector>

#include "common/communicator.h"
#include "rl/networks.h"
#include "rl/ppo_gradient.h"
#include "rl/settings.h"

namespace gridrl::rl {

class ShardedStep {
 public:
  // Everything is kept by pointer or reference and outlives this. Throws Error when
  // options.update_shards is not a multiple of comm.size().
  ShardedStep(const PpoOptions& options, Actor* actor, Critic* critic, FlatAdam* actor_adam,
              FlatAdam* critic_adam, const Communicator& comm);

  // The minibatch's gradient (the parts' sum, before the clip) on this process's slice, and its
  // losses (the parts' sum). Collective.
  MinibatchLosses gradient(const float* rows, int64_t batch);
  // This process's slice of the joint vector: [slice_begin(), slice_end()), and its gradient
  // after gradient() (slice_end() - slice_begin() floats).
  int64_t slice_begin() const { return slice_begin_; }
  int64_t slice_end() const { return slice_end_; }
  const float* slice_gradient() const { return slice_grad_.data(); }

  // One optimizer step: gradient(), the joint clip, Adam on the slice, the parameters shared,
  // the actor projected. Collective.
  MinibatchLosses step(const float* rows, int64_t batch);
  // Each process's Adam moments are current on its slice only: this gives every process the
  // whole state (for checkpoints and a resume with another P). Collective; after the update.
  void share_optimizer_state();

 private:
  // Copies the joint vector's [begin, end) of (actor part, critic part) into `out`.
  void read_joint(const float* actor, const float* critic, int64_t begin, int64_t end,
                  float* out) const;
  void write_joint(const float* in, int64_t begin, int64_t end, float* actor, float* critic) const;
  // Every process's slice of the joint vector (actor, critic) -> the whole vector, in place.
  void share_joint(float* actor, float* critic);
  void sum_parts();     // received_ -> slice_grad_ and block_squares_
  double joint_norm();  // from every process's block_squares_
  void adam_on_slice(float clip);

  PpoOptions options_;
  Actor* actor_;
  Critic* critic_;
  FlatAdam *actor_adam_, *critic_adam_;
  const Communicator& comm_;
  PpoGradient gradient_;
  int mine_ = 1;  // parts this process computes
  int64_t actor_size_ = 0, joint_size_ = 0;
  int64_t slice_size_ = 0;  // floats per slice (whole blocks; the last slice padded)
  int64_t slice_begin_ = 0, slice_end_ = 0;
  std::vector<float> send_, received_, slice_grad_, all_slices_;
  std::vector<double> block_squares_, all_block_squares_, losses_mine_, losses_all_;
};

}  // namespace gridrl::rl
