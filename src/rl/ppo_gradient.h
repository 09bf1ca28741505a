// The gradient of PPO's minibatch loss
//   pg_loss + vf_coef * value_loss - ent_coef * entropy
// with respect to the actor and the critic, derived by hand (no autograd): the Gaussian
// log-probability, the clipped surrogate, the (optionally clipped) value loss and the
// entropy have closed-form derivatives, and the networks' backward passes are
// mlp_kernels.h. One minibatch of 16 then costs microseconds of arithmetic instead of an
// autograd graph of ~60 ops (the update's speed goal, docs/benchmarks.md).
//
// ppo_gradient_autograd computes the same with torch's autograd from ppo.h's functions: the
// reference the tests hold the hand-written one to.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "rl/networks.h"
#include "rl/ppo.h"

namespace gridrl::rl {

struct MinibatchLosses {
  double policy_loss = 0, value_loss = 0, approx_kl = 0, clip_fraction = 0;
};

// Row layout of the update buffer, one row per sample, d = 2n, H value heads (1 with the
// global reward: the joint action is scored as one; n with per-agent rewards: head i scores
// agent i's two actions):
//   [obs (d) | action (d) | old logprob (H) | advantage (H) | return (H) | old value (H)]
inline int64_t update_row_width(int n, int heads = 1) {
  return 4 * static_cast<int64_t>(n) + 4 * static_cast<int64_t>(heads);
}
// Where each field of a row starts.
struct RowLayout {
  RowLayout(int n, int heads)
      : logprob(4 * int64_t{n}),
        adv(logprob + heads),
        ret(adv + heads),
        value(ret + heads),
        width(value + heads) {}
  int64_t logprob, adv, ret, value, width;
};

class PpoGradient {
 public:
  explicit PpoGradient(int n, int heads = 1) : n_(n), heads_(heads) {}
  // Overwrites the actor's and the critic's flat gradients with those of the loss on `batch`
  // consecutive rows starting at `rows` (row stride update_row_width(n, heads)); returns the
  // losses (means over samples and heads).
  MinibatchLosses compute(const float* rows, int64_t batch, Actor& actor, Critic& critic,
                          const PpoOptions& options);

 private:
  void actor_forward(const float* obs, int64_t stride, int64_t batch, const Actor& actor);
  void actor_backward(const float* obs, int64_t stride, int64_t batch, Actor& actor);
  int n_, heads_;
  // Scratch, grown on demand and reused.
  std::vector<float> mean_, dmean_, a1_, a2_, value_, dvalue_, c1_, c2_, scratch_, inv_std_;
  std::vector<double> adv_, glogp_, dls_, log_norm_;
};

// The same losses and gradients through autograd (rows: [batch, update_row_width(n, H)], H
// the critic's heads).
MinibatchLosses ppo_gradient_autograd(const torch::Tensor& rows, Actor& actor, Critic& critic,
                                      const PpoOptions& options);

}  // namespace gridrl::rl
