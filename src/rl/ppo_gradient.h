// The gradient of PPO's minibatch loss
//   pg_loss + vf_coef * value_loss - ent_coef * entropy
// with respect to the actor and the critic, derived by hand (no autograd): the Gaussian
// log-probability, the clipped surrogate, the (optionally clipped) value loss and the
// entropy have closed-form derivatives, and each network has its own closed-form forward
// and backward pass (Actor::forward_rows and backward_rows, likewise the Critic's). One
// minibatch of 16 then costs microseconds of arithmetic instead of an autograd graph of ~60
// ops (the update's speed goal, docs/benchmarks.md).
//
// ppo_gradient_autograd computes the same with torch's autograd from ppo.h's functions: the
// reference the tests hold the hand-written one to.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "rl/networks.h"
#include "rl/ppo.h"
#include "rl/rollout_buffer.h"

namespace gridrl::rl {

struct MinibatchLosses {
  double policy_loss = 0, value_loss = 0, approx_kl = 0, clip_fraction = 0;
};

// Part `index` of `count` of a minibatch of B rows: rows [index B / count, (index + 1) B / count).
// Its loss and gradient are those terms of the minibatch's (advantages normalized over the
// whole minibatch, means over all of it, the entropy bonus in part 0 only), so the parts' sum
// is the minibatch's to float rounding.
struct GradientShard {
  int index = 0, count = 1;
};

class PpoGradient {
 public:
  explicit PpoGradient(int n, int heads = 1) : n_(n), heads_(heads), at_(n, heads) {}
  // Overwrites the actor's and the critic's flat gradients with those of the loss on `batch`
  // consecutive rows starting at `rows` (RowLayout(n, heads)); returns the losses (means over
  // samples and heads). With a shard: that part's terms only.
  MinibatchLosses compute(const float* rows, int64_t batch, Actor& actor, Critic& critic,
                          const PpoOptions& options, GradientShard shard = {});

 private:
  // The steps of compute, in order; each leaves its results in the scratch below.
  void forward(const float* rows, int64_t batch, const Actor& actor, const Critic& critic);
  void gaussian_constants(const Actor& actor);
  void advantages(const float* rows, int64_t batch, bool norm_adv);
  void policy_loss(const float* rows, int64_t batch, const double* adv, double clip_coef,
                   double inv_count, MinibatchLosses* out);
  void policy_gradient(int64_t batch, double ent_coef, Actor& actor);
  void value_loss(const float* rows, int64_t batch, const PpoOptions& o, double inv_count,
                  MinibatchLosses* out);

  int n_, heads_;
  RowLayout at_;
  // Scratch, grown on demand and reused.
  KernelScratch actor_scratch_, critic_scratch_;
  std::vector<float> mean_, dmean_, value_, dvalue_, inv_std_;
  std::vector<double> adv_, glogp_, dls_, log_norm_;
};

// The same losses and gradients through autograd (rows: [batch, RowLayout(n, H).width], H the
// critic's heads).
MinibatchLosses ppo_gradient_autograd(const torch::Tensor& rows, Actor& actor, Critic& critic,
                                      const PpoOptions& options);

}  // namespace gridrl::rl
