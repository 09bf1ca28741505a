#include "rl/ppo.h"

#include <cmath>

#include "common/error.h"

namespace gridrl::rl {

RewardMode parse_reward_mode(const std::string& text) {
  if (text == "global") return RewardMode::kGlobal;
  if (text == "local") return RewardMode::kLocal;
  throw Error("unknown reward '" + text + "' (use global or local)");
}

const char* reward_mode_name(RewardMode mode) {
  return mode == RewardMode::kGlobal ? "global" : "local";
}

GainCapShape parse_gain_cap_shape(const std::string& text) {
  if (text == "uniform") return GainCapShape::kUniform;
  if (text == "per-agent") return GainCapShape::kPerAgent;
  throw Error("unknown gain caps '" + text + "' (use per-agent or uniform)");
}

const char* gain_cap_shape_name(GainCapShape shape) {
  return shape == GainCapShape::kUniform ? "uniform" : "per-agent";
}

bool PpoOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  const std::string range = first_range_error(
      *this, [](const PpoOptions& o, auto field) { visit_ppo_options(o, field); });
  if (!range.empty()) return fail(range);
  if (steps_per_update % num_envs != 0) {
    return fail("steps_per_update (" + std::to_string(steps_per_update) +
                ") must be divisible by num_envs (" + std::to_string(num_envs) + ")");
  }
  if (minibatch_size > steps_per_update) {
    return fail("minibatch_size (" + std::to_string(minibatch_size) +
                ") must be at most steps_per_update (" + std::to_string(steps_per_update) + ")");
  }
  if (update_shards > minibatch_size) {
    return fail("update_shards (" + std::to_string(update_shards) +
                ") must be at most minibatch_size (" + std::to_string(minibatch_size) +
                "): each part of a minibatch's gradient needs a sample");
  }
  if (update_shards > 1 && autograd_update) {
    return fail("update_shards > 1 needs the closed-form gradient (not --autograd-update)");
  }
  if (neighbor_weight > 0 && reward != RewardMode::kLocal) {
    return fail("neighbor_weight needs the local reward (--reward local)");
  }
  return true;
}

Gae compute_gae(const torch::Tensor& rewards, const torch::Tensor& values,
                const torch::Tensor& dones, const torch::Tensor& next_value, double gamma,
                double lambda) {
  torch::NoGradGuard no_grad;
  const int64_t steps = rewards.size(0);
  const torch::Tensor nonterminal = 1 - dones;
  // V(s_{t+1}) for every t at once; the recursion below is the only sequential part.
  const torch::Tensor next_values =
      torch::cat({values.narrow(0, 1, steps - 1), next_value.unsqueeze(0)});
  const torch::Tensor deltas = rewards + gamma * next_values * nonterminal - values;
  const torch::Tensor decay = (gamma * lambda) * nonterminal;
  torch::Tensor advantages = torch::empty_like(rewards);
  torch::Tensor lastgaelam = torch::zeros_like(next_value);
  for (int64_t t = steps - 1; t >= 0; --t) {
    lastgaelam = deltas[t] + decay[t] * lastgaelam;
    advantages[t].copy_(lastgaelam);
  }
  return {advantages, advantages + values};
}

Gae compute_gae_reference(const torch::Tensor& rewards, const torch::Tensor& values,
                          const torch::Tensor& dones, const torch::Tensor& next_value, double gamma,
                          double lambda) {
  const torch::Tensor r = rewards.to(torch::kFloat64).contiguous();
  const torch::Tensor v = values.to(torch::kFloat64).contiguous();
  const torch::Tensor d = dones.to(torch::kFloat64).contiguous();
  const torch::Tensor nv = next_value.to(torch::kFloat64).contiguous();
  const int64_t steps = r.size(0), envs = r.size(1);
  torch::Tensor adv = torch::zeros({steps, envs}, torch::kFloat64);
  auto ra = r.accessor<double, 2>(), va = v.accessor<double, 2>(), da = d.accessor<double, 2>();
  auto nva = nv.accessor<double, 1>();
  auto aa = adv.accessor<double, 2>();
  for (int64_t k = 0; k < envs; ++k) {
    double gae = 0;
    for (int64_t t = steps - 1; t >= 0; --t) {
      const double next = t + 1 < steps ? va[t + 1][k] : nva[k];
      const double keep = 1 - da[t][k];
      const double delta = ra[t][k] + gamma * next * keep - va[t][k];
      gae = delta + gamma * lambda * keep * gae;
      aa[t][k] = gae;
    }
  }
  return {adv, adv + v};
}

torch::Tensor gaussian_log_prob(const torch::Tensor& actions, const torch::Tensor& mean,
                                const torch::Tensor& log_std) {
  return gaussian_log_prob_per_head(actions, mean, log_std, 1).squeeze(1);
}

torch::Tensor gaussian_log_prob_per_head(const torch::Tensor& actions, const torch::Tensor& mean,
                                         const torch::Tensor& log_std, int heads) {
  static const double kHalfLog2Pi = 0.5 * std::log(2 * M_PI);
  const torch::Tensor z = (actions - mean) * torch::exp(-log_std);
  const int64_t batch = actions.size(0), per_head = log_std.numel() / heads;
  // sum(log_std) + dims log(2 pi) / 2 per head, in the order the closed-form gradient sums it.
  const torch::Tensor norm =
      log_std.view({heads, per_head}).sum(1) + static_cast<double>(per_head) * kHalfLog2Pi;
  return -0.5 * z.square().view({batch, heads, per_head}).sum(2) - norm;
}

torch::Tensor gaussian_entropy(const torch::Tensor& log_std) {
  static const double kHalfLog2PiE = 0.5 * (1 + std::log(2 * M_PI));
  return log_std.sum() + static_cast<double>(log_std.numel()) * kHalfLog2PiE;
}

torch::Tensor clipped_surrogate_loss(const torch::Tensor& ratio, const torch::Tensor& advantages,
                                     double clip_coef) {
  const torch::Tensor pg_loss1 = -advantages * ratio;
  const torch::Tensor pg_loss2 = -advantages * torch::clamp(ratio, 1 - clip_coef, 1 + clip_coef);
  return torch::max(pg_loss1, pg_loss2).mean();
}

torch::Tensor value_loss(const torch::Tensor& new_value, const torch::Tensor& returns,
                         const torch::Tensor& old_value, double clip_coef) {
  const torch::Tensor v_loss_unclipped = (new_value - returns).square();
  if (clip_coef <= 0) return 0.5 * v_loss_unclipped.mean();
  const torch::Tensor v_clipped =
      old_value + torch::clamp(new_value - old_value, -clip_coef, clip_coef);
  const torch::Tensor v_loss_clipped = (v_clipped - returns).square();
  return 0.5 * torch::max(v_loss_unclipped, v_loss_clipped).mean();
}

torch::Tensor approx_kl(const torch::Tensor& logratio, const torch::Tensor& ratio) {
  return ((ratio - 1) - logratio).mean();
}

torch::Tensor clip_fraction(const torch::Tensor& ratio, double clip_coef) {
  return ((ratio - 1).abs() > clip_coef).to(torch::kFloat32).mean();
}

torch::Tensor normalize_advantages(const torch::Tensor& advantages) {
  return (advantages - advantages.mean()) / (advantages.std() + 1e-8);
}

}  // namespace gridrl::rl
