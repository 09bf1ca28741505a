// The hand-derived PPO minibatch gradient (ppo_gradient.h) against autograd on the same
// networks and samples: both policies, with and without advantage normalization, value
// clipping and an entropy bonus, with ratios inside and outside the clip range.
#include "rl/ppo_gradient.h"

#include <gtest/gtest.h>

#include <string>

namespace gridrl::rl {
namespace {

// A minibatch whose old log-probabilities are the current ones plus noise, so that the ratios
// spread over [0.5, 2] and both branches of the clipped objective are taken.
torch::Tensor random_rows(Actor& actor, int64_t batch) {
  const int64_t n = actor.num_agents(), d = 2 * n;
  torch::NoGradGuard no_grad;
  const torch::Tensor obs = torch::randn({batch, d});
  const torch::Tensor mean = actor.mean(obs);
  const torch::Tensor act = mean + torch::randn({batch, d}) * torch::exp(actor.log_std());
  const torch::Tensor logp = gaussian_log_prob(act, mean, actor.log_std());
  const torch::Tensor old_logp = logp + 0.4 * torch::randn({batch});
  const torch::Tensor adv = torch::randn({batch});
  const torch::Tensor ret = torch::randn({batch});
  const torch::Tensor old_value = ret + 0.5 * torch::randn({batch});
  return torch::cat({obs, act, old_logp.unsqueeze(1), adv.unsqueeze(1), ret.unsqueeze(1),
                     old_value.unsqueeze(1)},
                    1)
      .contiguous();
}

void expect_close(const torch::Tensor& a, const torch::Tensor& b, const std::string& what) {
  const double scale = b.abs().max().item<double>();
  const double diff = (a - b).abs().max().item<double>();
  EXPECT_LE(diff, 1e-5 * scale + 1e-7) << what << ": max |diff| " << diff << " of " << scale;
}

void check(PolicyKind kind, const PpoOptions& o, const std::string& label) {
  SCOPED_TRACE(label);
  torch::manual_seed(21);
  const int n = 5;
  auto actor = make_actor(kind, n, -0.3);
  Critic critic(n);
  const torch::Tensor rows = random_rows(*actor, 16);
  ASSERT_EQ(rows.size(1), update_row_width(n));

  const MinibatchLosses ref = ppo_gradient_autograd(rows, *actor, critic, o);
  const torch::Tensor actor_ref = actor->block().flat_grad().clone();
  const torch::Tensor critic_ref = critic.block().flat_grad().clone();

  PpoGradient gradient(n);
  actor->block().flat_grad().fill_(123.0f);  // must be overwritten, not accumulated into
  const MinibatchLosses got =
      gradient.compute(rows.data_ptr<float>(), rows.size(0), *actor, critic, o);
  EXPECT_NEAR(got.policy_loss, ref.policy_loss, 1e-5);
  EXPECT_NEAR(got.value_loss, ref.value_loss, 1e-5);
  EXPECT_NEAR(got.approx_kl, ref.approx_kl, 1e-5);
  EXPECT_NEAR(got.clip_fraction, ref.clip_fraction, 1e-9);
  EXPECT_GT(ref.clip_fraction, 0.1);  // the clipped branch is exercised
  EXPECT_LT(ref.clip_fraction, 0.9);
  expect_close(actor->block().flat_grad(), actor_ref, "actor gradient");
  expect_close(critic.block().flat_grad(), critic_ref, "critic gradient");
  EXPECT_GT(actor_ref.abs().sum().item<double>(), 0.0);
}

TEST(PpoGradient, EqualsAutogradForBothPolicies) {
  PpoOptions o;
  check(PolicyKind::kDecentralized, o, "decentralized, defaults");
  check(PolicyKind::kCentralized, o, "centralized, defaults");
}

TEST(PpoGradient, EqualsAutogradWithEveryLossOption) {
  PpoOptions o;
  o.norm_adv = false;
  o.clip_vloss = true;
  o.ent_coef = 0.01;
  o.vf_coef = 0.7;
  o.clip_coef = 0.1;
  check(PolicyKind::kDecentralized, o, "decentralized, all options");
  check(PolicyKind::kCentralized, o, "centralized, all options");
}

TEST(PpoGradient, RowsWiderThanABatchOfOne) {
  // A batch of 2 (the smallest with an advantage spread) and rows read with their stride.
  torch::manual_seed(3);
  auto actor = make_actor(PolicyKind::kDecentralized, 3, 0.0);
  Critic critic(3);
  const torch::Tensor rows = random_rows(*actor, 2);
  PpoOptions o;
  ppo_gradient_autograd(rows, *actor, critic, o);
  const torch::Tensor ref = actor->block().flat_grad().clone();
  PpoGradient gradient(3);
  gradient.compute(rows.data_ptr<float>(), 2, *actor, critic, o);
  expect_close(actor->block().flat_grad(), ref, "actor gradient, batch 2");
}

}  // namespace
}  // namespace gridrl::rl
