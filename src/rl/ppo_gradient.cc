#include "rl/ppo_gradient.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "rl/deadband_actor.h"
#include "rl/mlp_kernels.h"

namespace gridrl::rl {
namespace {

// Parameter order of the MLP blocks: w1, b1, w2, b2, w3, b3 (then the actor's log-std); the
// dead-band actor's: theta, log-std. The log-std is always the last.
size_t log_std_index(const Actor& actor) { return actor.block().size() - 1; }

MlpParams params_of(const ParameterBlock& b) {
  return {b.data(0), b.data(1), b.data(2), b.data(3), b.data(4), b.data(5)};
}
MlpGrads grads_of(ParameterBlock& b) {
  return {b.grad_data(0), b.grad_data(1), b.grad_data(2),
          b.grad_data(3), b.grad_data(4), b.grad_data(5)};
}
void zero_grads(ParameterBlock& b) {
  std::memset(b.flat_grad().data_ptr<float>(), 0, sizeof(float) * b.numel());
}

dense::Shape critic_shape(int n, int heads) { return {2 * int64_t{n}, Critic::kHidden, heads}; }
dense::Shape centralized_shape(int n) {
  return {2 * int64_t{n}, CentralizedActor::kHidden, 2 * int64_t{n}};
}

void grow(std::vector<float>& v, int64_t size) {
  if (static_cast<int64_t>(v.size()) < size) v.resize(size);
}

// (A - mean) / (std + 1e-8) with the unbiased std, as normalize_advantages.
void normalize(std::vector<double>& a, int64_t batch) {
  double mean = 0;
  for (int64_t b = 0; b < batch; ++b) mean += a[b];
  mean /= static_cast<double>(batch);
  double ss = 0;
  for (int64_t b = 0; b < batch; ++b) ss += (a[b] - mean) * (a[b] - mean);
  const double std = batch > 1 ? std::sqrt(ss / static_cast<double>(batch - 1)) : NAN;
  for (int64_t b = 0; b < batch; ++b) a[b] = (a[b] - mean) / (std + 1e-8);
}

// d max(x, y) / d(x, y) as torch's maximum: the larger one takes the gradient, a tie splits it.
void max_weights(double x, double y, double* wx, double* wy) {
  *wx = x > y ? 1.0 : (x < y ? 0.0 : 0.5);
  *wy = 1.0 - *wx;
}

}  // namespace

void PpoGradient::actor_forward(const float* obs, int64_t stride, int64_t batch,
                                const Actor& actor) {
  const int64_t d = 2 * int64_t{n_};
  grow(mean_, batch * d);
  if (actor.kind() == PolicyKind::kDeadband) {
    deadband::forward(obs, stride, batch, n_, actor.block().data(0), mean_.data());
  } else if (actor.kind() == PolicyKind::kDecentralized) {
    grow(a1_, batch * n_ * decentralized::kHidden);
    grow(a2_, batch * n_ * decentralized::kHidden);
    decentralized::forward(obs, stride, batch, n_, params_of(actor.block()), a1_.data(), a2_.data(),
                           mean_.data());
  } else {
    grow(a1_, batch * CentralizedActor::kHidden);
    grow(a2_, batch * CentralizedActor::kHidden);
    dense::forward(obs, stride, batch, centralized_shape(n_), params_of(actor.block()), a1_.data(),
                   a2_.data(), mean_.data());
  }
}

void PpoGradient::actor_backward(const float* obs, int64_t stride, int64_t batch, Actor& actor) {
  if (actor.kind() == PolicyKind::kDeadband) {
    deadband::backward(obs, stride, batch, n_, actor.block().data(0), dmean_.data(),
                       actor.block().grad_data(0));
    return;
  }
  const MlpParams p = params_of(actor.block());
  const MlpGrads g = grads_of(actor.block());
  if (actor.kind() == PolicyKind::kDecentralized) {
    decentralized::backward(obs, stride, batch, n_, p, a1_.data(), a2_.data(), dmean_.data(), g,
                            nullptr);
  } else {
    grow(scratch_, 2 * batch * CentralizedActor::kHidden);
    dense::backward(obs, stride, batch, centralized_shape(n_), p, a1_.data(), a2_.data(),
                    dmean_.data(), g, scratch_.data());
  }
}

MinibatchLosses PpoGradient::compute(const float* rows, int64_t batch, Actor& actor, Critic& critic,
                                     const PpoOptions& o) {
  const int64_t d = 2 * int64_t{n_}, h_count = heads_, stride = update_row_width(n_, heads_);
  const int64_t per_head = d / h_count;  // action dimensions scored by one head
  const RowLayout at(n_, heads_);
  const double inv_count = 1.0 / static_cast<double>(batch * h_count);
  zero_grads(actor.block());
  zero_grads(critic.block());

  actor_forward(rows, stride, batch, actor);
  grow(value_, batch * h_count);
  grow(c1_, batch * Critic::kHidden);
  grow(c2_, batch * Critic::kHidden);
  dense::forward(rows, stride, batch, critic_shape(n_, heads_), params_of(critic.block()),
                 c1_.data(), c2_.data(), value_.data());

  const float* log_std = actor.block().data(log_std_index(actor));
  std::vector<float>& inv_std = inv_std_;
  inv_std.resize(d);
  log_norm_.assign(h_count, 0.0);
  for (int64_t j = 0; j < d; ++j) {
    inv_std[j] = std::exp(-log_std[j]);
    log_norm_[j / per_head] += log_std[j];
  }
  for (double& v : log_norm_) v += static_cast<double>(per_head) * 0.5 * std::log(2 * M_PI);

  adv_.resize(batch * h_count);
  for (int64_t b = 0; b < batch; ++b) {
    for (int64_t h = 0; h < h_count; ++h) adv_[b * h_count + h] = rows[b * stride + at.adv + h];
  }
  if (o.norm_adv) normalize(adv_, batch * h_count);

  // Policy, per head h (the joint action with one head, agent h's two actions with n):
  // loss = max(-A r, -A clip(r)), r = exp(logp_h - old_logp_h); dloss/dlogp_h = dloss/dr r.
  MinibatchLosses out;
  glogp_.resize(batch * h_count);
  grow(dmean_, batch * d);  // holds z = (a - mean) / std until the second pass scales it
  const double lo = 1 - o.clip_coef, hi = 1 + o.clip_coef;
  for (int64_t b = 0; b < batch; ++b) {
    const float* row = rows + b * stride;
    for (int64_t h = 0; h < h_count; ++h) {
      double sumsq = 0;
      for (int64_t j = h * per_head; j < (h + 1) * per_head; ++j) {
        const float z = (row[d + j] - mean_[b * d + j]) * inv_std[j];
        dmean_[b * d + j] = z;
        sumsq += static_cast<double>(z) * z;
      }
      const double logratio = -0.5 * sumsq - log_norm_[h] - row[at.logprob + h];
      const double r = std::exp(logratio);
      const double a = adv_[b * h_count + h], clipped = std::clamp(r, lo, hi);
      const double l1 = -a * r, l2 = -a * clipped;
      double w1, w2;
      max_weights(l1, l2, &w1, &w2);
      const double in_range = (r >= lo && r <= hi) ? 1.0 : 0.0;
      glogp_[b * h_count + h] = (w1 * -a + w2 * -a * in_range) * r * inv_count;
      out.policy_loss += std::max(l1, l2) * inv_count;
      out.approx_kl += ((r - 1) - logratio) * inv_count;
      out.clip_fraction += (std::abs(r - 1) > o.clip_coef ? 1.0 : 0.0) * inv_count;
    }
  }
  // dlogp/dmean_j = z_j / std_j; dlogp/dlog_std_j = z_j^2 - 1.
  float* dlog_std = actor.block().grad_data(log_std_index(actor));
  std::vector<double>& dls = dls_;
  dls.assign(d, 0.0);
  for (int64_t b = 0; b < batch; ++b) {
    for (int64_t j = 0; j < d; ++j) {
      const double z = dmean_[b * d + j], g = glogp_[b * h_count + j / per_head];
      dmean_[b * d + j] = static_cast<float>(g * z * inv_std[j]);
      dls[j] += g * (z * z - 1);
    }
  }
  for (int64_t j = 0; j < d; ++j) dlog_std[j] = static_cast<float>(dls[j] - o.ent_coef);

  // Value: 0.5 mean((V - R)^2), or with clip_vloss 0.5 mean(max((V - R)^2, (Vc - R)^2)).
  grow(dvalue_, batch * h_count);
  const double vclip = o.clip_vloss ? o.clip_coef : 0.0;
  for (int64_t b = 0; b < batch; ++b) {
    const float* row = rows + b * stride;
    for (int64_t h = 0; h < h_count; ++h) {
      const double v = value_[b * h_count + h], ret = row[at.ret + h], old = row[at.value + h];
      const double lu = (v - ret) * (v - ret);
      double grad = 2 * (v - ret), loss = lu;
      if (vclip > 0) {
        const double dv = v - old, vc = old + std::clamp(dv, -vclip, vclip);
        const double lc = (vc - ret) * (vc - ret);
        double wu, wc;
        max_weights(lu, lc, &wu, &wc);
        const double in_range = (dv >= -vclip && dv <= vclip) ? 1.0 : 0.0;
        grad = wu * 2 * (v - ret) + wc * 2 * (vc - ret) * in_range;
        loss = std::max(lu, lc);
      }
      out.value_loss += 0.5 * loss * inv_count;
      dvalue_[b * h_count + h] = static_cast<float>(o.vf_coef * 0.5 * grad * inv_count);
    }
  }

  grow(scratch_, 2 * batch * std::max<int64_t>(Critic::kHidden, CentralizedActor::kHidden));
  dense::backward(rows, stride, batch, critic_shape(n_, heads_), params_of(critic.block()),
                  c1_.data(), c2_.data(), dvalue_.data(), grads_of(critic.block()),
                  scratch_.data());
  actor_backward(rows, stride, batch, actor);
  return out;
}

MinibatchLosses ppo_gradient_autograd(const torch::Tensor& rows, Actor& actor, Critic& critic,
                                      const PpoOptions& o) {
  const int n = actor.num_agents(), h_count = critic.heads();
  const RowLayout at(n, h_count);
  const int64_t d = 2 * int64_t{n};
  const torch::Tensor obs = rows.narrow(1, 0, d);
  const torch::Tensor act = rows.narrow(1, d, d);
  const torch::Tensor old_logprob = rows.narrow(1, at.logprob, h_count);
  torch::Tensor adv = rows.narrow(1, at.adv, h_count);
  const torch::Tensor returns = rows.narrow(1, at.ret, h_count);
  const torch::Tensor old_value = rows.narrow(1, at.value, h_count);

  const torch::Tensor newlogprob =
      gaussian_log_prob_per_head(act, actor.mean(obs), actor.log_std(), h_count);
  const torch::Tensor logratio = newlogprob - old_logprob;
  const torch::Tensor ratio = logratio.exp();
  if (o.norm_adv) adv = normalize_advantages(adv);
  const torch::Tensor pg_loss = clipped_surrogate_loss(ratio, adv, o.clip_coef);
  const torch::Tensor v_loss =
      value_loss(critic.values(obs), returns, old_value, o.clip_vloss ? o.clip_coef : 0.0);
  torch::Tensor loss = pg_loss + o.vf_coef * v_loss;
  if (o.ent_coef > 0) loss = loss - o.ent_coef * gaussian_entropy(actor.log_std());

  actor.block().zero_grad();
  critic.block().zero_grad();
  loss.backward();

  torch::NoGradGuard no_grad;
  MinibatchLosses s;
  s.policy_loss = pg_loss.item<double>();
  s.value_loss = v_loss.item<double>();
  s.approx_kl = approx_kl(logratio, ratio).item<double>();
  s.clip_fraction = clip_fraction(ratio, o.clip_coef).item<double>();
  return s;
}

}  // namespace gridrl::rl
