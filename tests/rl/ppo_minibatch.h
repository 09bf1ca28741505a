// Test minibatches for the PPO gradient tests (ppo_gradient_test.cc, sharded_step_test.cc).
#pragma once

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <string>

#include "rl/networks.h"
#include "rl/ppo.h"

namespace gridrl::rl::testing {

// A minibatch whose old log-probabilities are the current ones plus noise, so that the ratios
// spread over [0.5, 2] and both branches of the clipped objective are taken.
// `heads` columns of log-probabilities, advantages, returns and values (ppo_gradient.h).
inline torch::Tensor random_rows(Actor& actor, int64_t batch, int heads = 1) {
  const int64_t n = actor.num_agents(), d = 2 * n;
  torch::NoGradGuard no_grad;
  const torch::Tensor obs = torch::randn({batch, d});
  const torch::Tensor mean = actor.mean(obs);
  const torch::Tensor act = mean + torch::randn({batch, d}) * torch::exp(actor.log_std());
  const torch::Tensor logp = gaussian_log_prob_per_head(act, mean, actor.log_std(), heads);
  const torch::Tensor old_logp = logp + 0.4 * torch::randn({batch, heads});
  const torch::Tensor adv = torch::randn({batch, heads});
  const torch::Tensor ret = torch::randn({batch, heads});
  const torch::Tensor old_value = ret + 0.5 * torch::randn({batch, heads});
  return torch::cat({obs, act, old_logp, adv, ret, old_value}, 1).contiguous();
}

// Every loss option away from its default: no advantage normalization, the clipped value
// loss, an entropy bonus, other value weight and ratio clip.
inline PpoOptions every_loss_option() {
  PpoOptions o;
  o.norm_adv = false;
  o.clip_vloss = true;
  o.ent_coef = 0.01;
  o.vf_coef = 0.7;
  o.clip_coef = 0.1;
  return o;
}

inline void expect_close(const torch::Tensor& a, const torch::Tensor& b, const std::string& what) {
  const double scale = b.abs().max().item<double>();
  const double diff = (a - b).abs().max().item<double>();
  EXPECT_LE(diff, 1e-5 * scale + 1e-7) << what << ": max |diff| " << diff << " of " << scale;
}

}  // namespace gridrl::rl::testing
