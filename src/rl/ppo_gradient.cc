#include "rl/ppo_gradient.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace gridrl::rl {
namespace {

// The log-std is the last parameter of every actor's block.
size_t log_std_index(const Actor& actor) { return actor.block().size() - 1; }

void zero_grads(ParameterBlock& b) {
  std::memset(b.flat_grad().data_ptr<float>(), 0, sizeof(float) * b.numel());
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

MinibatchLosses PpoGradient::compute(const float* rows, int64_t batch, Actor& actor, Critic& critic,
                                     const PpoOptions& o, GradientShard shard) {
  const double inv_count = 1.0 / static_cast<double>(batch * heads_);
  zero_grads(actor.block());
  zero_grads(critic.block());
  advantages(rows, batch, o.norm_adv);  // normalized over the whole minibatch
  const int64_t begin = batch * shard.index / shard.count;
  const int64_t size = batch * (shard.index + 1) / shard.count - begin;
  const float* part = rows + begin * at_.width;
  MinibatchLosses out;
  if (size > 0) forward(part, size, actor, critic);
  gaussian_constants(actor);
  policy_loss(part, size, adv_.data() + begin * heads_, o.clip_coef, inv_count, &out);
  policy_gradient(size, shard.index == 0 ? o.ent_coef : 0.0, actor);
  value_loss(part, size, o, inv_count, &out);
  if (size > 0) {
    critic.backward_rows(part + at_.obs, at_.width, size, dvalue_.data(), &critic_scratch_);
    actor.backward_rows(part + at_.obs, at_.width, size, dmean_.data(), &actor_scratch_);
  }
  return out;
}

// mean_ [batch, 2n] and value_ [batch, heads] of the rows' observations.
void PpoGradient::forward(const float* rows, int64_t batch, const Actor& actor,
                          const Critic& critic) {
  grow(mean_, batch * 2 * n_);
  actor.forward_rows(rows + at_.obs, at_.width, batch, mean_.data(), &actor_scratch_);
  grow(value_, batch * heads_);
  critic.forward_rows(rows + at_.obs, at_.width, batch, value_.data(), &critic_scratch_);
}

// 1 / std per action, and per head the log-density's constant: sum of its actions' log-std
// + (actions per head) log(2 pi) / 2.
void PpoGradient::gaussian_constants(const Actor& actor) {
  const int64_t d = 2 * int64_t{n_}, per_head = d / heads_;
  const float* log_std = actor.block().data(log_std_index(actor));
  inv_std_.resize(d);
  log_norm_.assign(heads_, 0.0);
  for (int64_t j = 0; j < d; ++j) {
    inv_std_[j] = std::exp(-log_std[j]);
    log_norm_[j / per_head] += log_std[j];
  }
  for (double& v : log_norm_) v += static_cast<double>(per_head) * 0.5 * std::log(2 * M_PI);
}

// adv_ [batch, heads]: the rows' advantages, normalized over the minibatch and heads.
void PpoGradient::advantages(const float* rows, int64_t batch, bool norm_adv) {
  const int64_t h_count = heads_;
  adv_.resize(batch * h_count);
  for (int64_t b = 0; b < batch; ++b) {
    for (int64_t h = 0; h < h_count; ++h) adv_[b * h_count + h] = rows[b * at_.width + at_.adv + h];
  }
  if (norm_adv) normalize(adv_, batch * h_count);
}

// Policy, per head h (the joint action with one head, agent h's two actions with n):
// loss = max(-A r, -A clip(r)), r = exp(logp_h - old_logp_h); dloss/dlogp_h = dloss/dr r.
// Leaves dloss/dlogp in glogp_ and z = (a - mean) / std in dmean_ (policy_gradient scales it).
void PpoGradient::policy_loss(const float* rows, int64_t batch, const double* adv, double clip_coef,
                              double inv_count, MinibatchLosses* out) {
  const int64_t d = 2 * int64_t{n_}, h_count = heads_, per_head = d / h_count;
  glogp_.resize(batch * h_count);
  grow(dmean_, batch * d);
  const double lo = 1 - clip_coef, hi = 1 + clip_coef;
  for (int64_t b = 0; b < batch; ++b) {
    const float* row = rows + b * at_.width;
    for (int64_t h = 0; h < h_count; ++h) {
      double sumsq = 0;
      for (int64_t j = h * per_head; j < (h + 1) * per_head; ++j) {
        const float z = (row[at_.action + j] - mean_[b * d + j]) * inv_std_[j];
        dmean_[b * d + j] = z;
        sumsq += static_cast<double>(z) * z;
      }
      const double logratio = -0.5 * sumsq - log_norm_[h] - row[at_.logprob + h];
      const double r = std::exp(logratio);
      const double a = adv[b * h_count + h], clipped = std::clamp(r, lo, hi);
      const double l1 = -a * r, l2 = -a * clipped;
      double w1, w2;
      max_weights(l1, l2, &w1, &w2);
      const double in_range = (r >= lo && r <= hi) ? 1.0 : 0.0;
      glogp_[b * h_count + h] = (w1 * -a + w2 * -a * in_range) * r * inv_count;
      out->policy_loss += std::max(l1, l2) * inv_count;
      out->approx_kl += ((r - 1) - logratio) * inv_count;
      out->clip_fraction += (std::abs(r - 1) > clip_coef ? 1.0 : 0.0) * inv_count;
    }
  }
}

// dlogp/dmean_j = z_j / std_j into dmean_; dlogp/dlog_std_j = z_j^2 - 1 (less the entropy
// bonus's ent_coef) into the actor's log-std gradient.
void PpoGradient::policy_gradient(int64_t batch, double ent_coef, Actor& actor) {
  const int64_t d = 2 * int64_t{n_}, h_count = heads_, per_head = d / h_count;
  float* dlog_std = actor.block().grad_data(log_std_index(actor));
  dls_.assign(d, 0.0);
  // Head by head, not j / per_head per action: a 64-bit division per action was most of this
  // loop's time at 1,177 heads. The same operations on each action in the same order.
  for (int64_t b = 0; b < batch; ++b) {
    for (int64_t h = 0; h < h_count; ++h) {
      const double g = glogp_[b * h_count + h];
      for (int64_t j = h * per_head; j < (h + 1) * per_head; ++j) {
        const double z = dmean_[b * d + j];
        dmean_[b * d + j] = static_cast<float>(g * z * inv_std_[j]);
        dls_[j] += g * (z * z - 1);
      }
    }
  }
  for (int64_t j = 0; j < d; ++j) dlog_std[j] = static_cast<float>(dls_[j] - ent_coef);
}

// Value: 0.5 mean((V - R)^2), or with clip_vloss 0.5 mean(max((V - R)^2, (Vc - R)^2)); its
// gradient times vf_coef into dvalue_.
void PpoGradient::value_loss(const float* rows, int64_t batch, const PpoOptions& o,
                             double inv_count, MinibatchLosses* out) {
  const int64_t h_count = heads_;
  grow(dvalue_, batch * h_count);
  const double vclip = o.clip_vloss ? o.clip_coef : 0.0;
  for (int64_t b = 0; b < batch; ++b) {
    const float* row = rows + b * at_.width;
    for (int64_t h = 0; h < h_count; ++h) {
      const double v = value_[b * h_count + h], ret = row[at_.ret + h], old = row[at_.value + h];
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
      out->value_loss += 0.5 * loss * inv_count;
      dvalue_[b * h_count + h] = static_cast<float>(o.vf_coef * 0.5 * grad * inv_count);
    }
  }
}

MinibatchLosses ppo_gradient_autograd(const torch::Tensor& rows, Actor& actor, Critic& critic,
                                      const PpoOptions& o) {
  const int n = actor.num_agents(), h_count = critic.heads();
  const RowLayout at(n, h_count);
  const int64_t d = 2 * int64_t{n};
  const torch::Tensor obs = rows.narrow(1, at.obs, d);
  const torch::Tensor act = rows.narrow(1, at.action, d);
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
