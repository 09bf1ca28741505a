// PPO's pieces as pure functions (Schulman et al. 2017, with CleanRL's names and details):
// generalized advantage estimation, the clipped surrogate, the value loss, the Gaussian
// log-probability and entropy, and the diagnostics approx_kl and clip_fraction.
#pragma once

#include <torch/torch.h>

#include <string>

#include "rl/ppo_options.h"

namespace gridrl::rl {

struct Gae {
  torch::Tensor advantages;  // [T, K]
  torch::Tensor returns;     // advantages + values
};

// rewards, values, dones: [T, K] (K environments, dones[t] = 1 when the episode ended at step
// t, so s_{t+1} belongs to a new episode); next_value [K] = V(s_T), the critic's bootstrap for
// episodes cut by the end of the rollout. Vectorized over the environments.
Gae compute_gae(const torch::Tensor& rewards, const torch::Tensor& values,
                const torch::Tensor& dones, const torch::Tensor& next_value, double gamma,
                double lambda);
// The same, as the textbook double loop (the test's reference).
Gae compute_gae_reference(const torch::Tensor& rewards, const torch::Tensor& values,
                          const torch::Tensor& dones, const torch::Tensor& next_value, double gamma,
                          double lambda);

// Diagonal Gaussian log pi(a | s) summed over the action dimensions: [B, D] -> [B].
torch::Tensor gaussian_log_prob(const torch::Tensor& actions, const torch::Tensor& mean,
                                const torch::Tensor& log_std);
// The same per head: the D dimensions in `heads` equal consecutive groups, [B, D] -> [B, heads]
// (gaussian_log_prob is its one-head case).
torch::Tensor gaussian_log_prob_per_head(const torch::Tensor& actions, const torch::Tensor& mean,
                                         const torch::Tensor& log_std, int heads);
// Entropy of that Gaussian (state independent): scalar.
torch::Tensor gaussian_entropy(const torch::Tensor& log_std);

// max(-A r, -A clip(r, 1 - c, 1 + c)), averaged: the loss to minimize.
torch::Tensor clipped_surrogate_loss(const torch::Tensor& ratio, const torch::Tensor& advantages,
                                     double clip_coef);
// 0.5 (V - R)^2 averaged; with clip_coef > 0 the clipped version (max of clipped/unclipped).
torch::Tensor value_loss(const torch::Tensor& new_value, const torch::Tensor& returns,
                         const torch::Tensor& old_value, double clip_coef);
// CleanRL's low-variance KL estimate: mean((r - 1) - log r).
torch::Tensor approx_kl(const torch::Tensor& logratio, const torch::Tensor& ratio);
// Share of samples whose ratio left [1 - c, 1 + c].
torch::Tensor clip_fraction(const torch::Tensor& ratio, double clip_coef);
// (A - mean) / (std + 1e-8).
torch::Tensor normalize_advantages(const torch::Tensor& advantages);

}  // namespace gridrl::rl
