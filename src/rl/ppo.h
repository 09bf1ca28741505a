// PPO's pieces as pure functions (Schulman et al. 2017, with CleanRL's names and details):
// generalized advantage estimation, the clipped surrogate, the value loss, the Gaussian
// log-probability and entropy, and the diagnostics approx_kl and clip_fraction.
#pragma once

#include <torch/torch.h>

#include <string>

namespace gridrl::rl {

// Whose reward an agent's advantage is computed from.
//   global  the paper's: every agent is credited with the system-wide reward R (one critic
//           head, one ratio for the joint action)
//   local   agent i with its own terms r_i = R_V,i + mu_i R_P,i (R is their mean): a critic
//           head, GAE, advantage and PPO ratio per agent (MAPPO-style per-agent credit)
enum class RewardMode { kGlobal, kLocal };
RewardMode parse_reward_mode(const std::string& text);  // throws Error
const char* reward_mode_name(RewardMode mode);

// Every PPO setting with its default: the paper's appendix for the batch sizes, standard PPO
// (CleanRL's ppo_continuous_action) for the rest.
struct PpoOptions {
  int steps_per_update = 2048;  // paper: 512-2048 env steps per update; about 20 episodes
  int num_envs = 4;             // parallel environments sharing those steps (must divide them)
  int minibatch_size = 16;      // paper's appendix: minibatches of 16 samples
  int epochs = 10;              // paper's appendix: 10 passes over the buffer per update
  double clip_coef = 0.2;       // PPO's ratio clip epsilon
  double gamma = 0.99;          // discount; 100-step episodes, horizon ~100 steps
  double gae_lambda = 0.95;     // GAE bias/variance trade-off
  double actor_lr = 3e-4;       // Adam step size of the policy
  double critic_lr = 3e-4;      // Adam step size of the value network
  double adam_eps = 1e-5;       // CleanRL's Adam epsilon (PyTorch's 1e-8 is less stable)
  double vf_coef = 0.5;         // weight of the value loss in the joint loss
  double ent_coef = 0.0;        // entropy bonus; 0 as in CleanRL's continuous PPO
  double max_grad_norm = 0.5;   // joint gradient-norm clip over actor and critic
  bool norm_adv = true;         // normalize advantages per minibatch
  bool clip_vloss = false;      // clip the value update like the policy (off: plain MSE)
  double init_log_std = 0.0;    // initial log-std of every action (std 1)
  // The minibatch gradient through LibTorch's autograd instead of its closed form
  // (ppo_gradient.h): the same numbers to float rounding, ~5x slower at n = 16.
  bool autograd_update = false;
  RewardMode reward = RewardMode::kGlobal;  // credit assignment (above)
  // local only: agent i's reward also gets this weight times the electrically weighted mean
  // of the other agents' voltage terms (neighbour_reward.h); 0: its own alone.
  double neighbor_weight = 0.0;
  // deadband only: the fraction of the stability edge its gains may reach (deadband_actor.h,
  // stable_gain_caps; control/stability.h), in [0, 1); 0: no caps.
  double gain_budget = 0.0;

  bool IsValid(std::string* error) const;
};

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
