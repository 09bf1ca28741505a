// The hand-derived PPO minibatch gradient (ppo_gradient.h) against autograd on the same
// networks and samples: every policy, with and without advantage normalization, value
// clipping and an entropy bonus, with ratios inside and outside the clip range.
#include "rl/ppo_gradient.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "rl/ppo_minibatch.h"
#include "rl/ppo_update.h"
#include "rl/rollout_buffer.h"

namespace gridrl::rl {
namespace {

using testing::every_loss_option;
using testing::expect_close;
using testing::random_rows;

void check(PolicyKind kind, const PpoOptions& o, const std::string& label, int heads = 1) {
  SCOPED_TRACE(label);
  torch::manual_seed(21);
  const int n = 5;
  auto actor = make_actor(kind, n, -0.3);
  Critic critic(n, heads);
  const torch::Tensor rows = random_rows(*actor, 16, heads);
  ASSERT_EQ(rows.size(1), RowLayout(n, heads).width);

  const MinibatchLosses ref = ppo_gradient_autograd(rows, *actor, critic, o);
  const torch::Tensor actor_ref = actor->block().flat_grad().clone();
  const torch::Tensor critic_ref = critic.block().flat_grad().clone();

  PpoGradient gradient(n, heads);
  actor->block().flat_grad().fill_(123.0f);  // must be overwritten, not accumulated into
  const MinibatchLosses got =
      gradient.compute(rows.data_ptr<float>(), rows.size(0), *actor, critic, o);
  EXPECT_NEAR(got.policy_loss, ref.policy_loss, 1e-5);
  EXPECT_NEAR(got.value_loss, ref.value_loss, 1e-5);
  EXPECT_NEAR(got.approx_kl, ref.approx_kl, 1e-5);
  EXPECT_NEAR(got.clip_fraction, ref.clip_fraction, 1e-6);  // autograd averages in float
  EXPECT_GT(ref.clip_fraction, 0.1);                        // the clipped branch is exercised
  EXPECT_LT(ref.clip_fraction, 1.0);
  expect_close(actor->block().flat_grad(), actor_ref, "actor gradient");
  expect_close(critic.block().flat_grad(), critic_ref, "critic gradient");
  EXPECT_GT(actor_ref.abs().sum().item<double>(), 0.0);
}

TEST(PpoGradient, EqualsAutogradForEveryPolicy) {
  PpoOptions o;
  check(PolicyKind::kDecentralized, o, "decentralized, defaults");
  check(PolicyKind::kCentralized, o, "centralized, defaults");
  check(PolicyKind::kDeadband, o, "deadband, defaults");
}

TEST(PpoGradient, EqualsAutogradWithEveryLossOption) {
  const PpoOptions o = every_loss_option();
  check(PolicyKind::kDecentralized, o, "decentralized, all options");
  check(PolicyKind::kCentralized, o, "centralized, all options");
  check(PolicyKind::kDeadband, o, "deadband, all options");
}

TEST(PpoGradient, PerAgentHeadsEqualAutograd) {
  // Per-agent rewards: one critic head, advantage and ratio per agent.
  PpoOptions o;
  check(PolicyKind::kDecentralized, o, "decentralized, per-agent heads", 5);
  check(PolicyKind::kDeadband, o, "deadband, per-agent heads", 5);
  check(PolicyKind::kCentralized, o, "centralized, per-agent heads", 5);
  o.norm_adv = false;
  o.clip_vloss = true;
  o.ent_coef = 0.01;
  check(PolicyKind::kDeadband, o, "deadband, per-agent heads, all options", 5);
}

TEST(PpoGradient, PerAgentRatioIsThatOfTheAgentsOwnActions) {
  // With n heads the loss of head i depends on agent i's actions only: moving agent 0's
  // action changes no other head's ratio (checked through the policy loss of a batch whose
  // advantages are zero except on head 1).
  torch::manual_seed(4);
  const int n = 3;
  auto actor = make_actor(PolicyKind::kDecentralized, n, 0.0);
  Critic critic(n, n);
  torch::Tensor rows = random_rows(*actor, 4, n);
  const RowLayout at(n, n);
  rows.narrow(1, at.adv, n).zero_();
  rows.narrow(1, at.adv + 1, 1).fill_(1.0f);
  PpoOptions o;
  o.norm_adv = false;
  PpoGradient gradient(n, n);
  const double before = gradient.compute(rows.data_ptr<float>(), 4, *actor, critic, o).policy_loss;
  rows.narrow(1, at.action, 2).add_(0.3f);  // agent 0's actions
  const double after = gradient.compute(rows.data_ptr<float>(), 4, *actor, critic, o).policy_loss;
  EXPECT_EQ(before, after);
  rows.narrow(1, at.action + 2, 2).add_(0.3f);  // agent 1's actions
  const double moved = gradient.compute(rows.data_ptr<float>(), 4, *actor, critic, o).policy_loss;
  EXPECT_NE(before, moved);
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

// PPO's clipped surrogate mean(min(r A, clip(r, 1 - c, 1 + c) A)) of `rows` under the actor's
// present policy, the Gaussian density written out here (not ppo.h's), and the critic's mean
// squared error against the returns.
struct Objective {
  double surrogate = 0, value_error = 0;
};
Objective objective(const torch::Tensor& rows, const Actor& actor, const Critic& critic, int n,
                    double clip_coef) {
  torch::NoGradGuard no_grad;
  const RowLayout at(n, 1);
  const torch::Tensor obs = rows.narrow(1, at.obs, 2 * n), act = rows.narrow(1, at.action, 2 * n);
  const torch::Tensor mean = actor.mean(obs).to(torch::kDouble);
  const torch::Tensor log_std = actor.log_std().to(torch::kDouble);
  const torch::Tensor z = (act.to(torch::kDouble) - mean) / torch::exp(log_std);
  const torch::Tensor logp = (-0.5 * z.square() - log_std - 0.5 * std::log(2 * M_PI)).sum(1);
  const torch::Tensor ratio =
      torch::exp(logp - rows.narrow(1, at.logprob, 1).squeeze(1).to(torch::kDouble));
  const torch::Tensor adv = rows.narrow(1, at.adv, 1).squeeze(1).to(torch::kDouble);
  const torch::Tensor clipped = torch::clamp(ratio, 1 - clip_coef, 1 + clip_coef);
  Objective o;
  o.surrogate = torch::min(ratio * adv, clipped * adv).mean().item<double>();
  const torch::Tensor v = critic.values(obs).to(torch::kDouble).reshape({-1});
  const torch::Tensor ret = rows.narrow(1, at.ret, 1).squeeze(1).to(torch::kDouble);
  o.value_error = (v - ret).square().mean().item<double>();
  return o;
}

TEST(PpoUpdate, StepsOnAFixedBatchRaiseTheSurrogateAndLowerTheValueError) {
  torch::manual_seed(8);
  const int n = 4;
  const int64_t batch = 64;
  auto actor = make_actor(PolicyKind::kDecentralized, n, -0.5);
  Critic critic(n);
  torch::Tensor rows = random_rows(*actor, batch);
  const RowLayout at(n, 1);
  {  // the batch as just collected: old log-probabilities are the present ones (ratio 1)
    torch::NoGradGuard no_grad;
    const torch::Tensor mean = actor->mean(rows.narrow(1, at.obs, 2 * n));
    rows.narrow(1, at.logprob, 1)
        .copy_(gaussian_log_prob_per_head(rows.narrow(1, at.action, 2 * n), mean, actor->log_std(),
                                          1));
  }
  PpoOptions o;
  o.norm_adv = false;  // the surrogate above uses the advantages as they are
  const Objective before = objective(rows, *actor, critic, n, o.clip_coef);
  EXPECT_NEAR(before.surrogate, rows.narrow(1, at.adv, 1).mean().item<double>(), 1e-5)
      << "ratio 1 at the start";
  PpoUpdate update(o, actor.get(), &critic);
  for (int k = 0; k < 10; ++k) update.minibatch_step(rows.data_ptr<float>(), batch, at);
  const Objective after = objective(rows, *actor, critic, n, o.clip_coef);
  EXPECT_GT(after.surrogate, before.surrogate + 1e-3)
      << "before " << before.surrogate << ", after " << after.surrogate;
  EXPECT_LT(after.value_error, before.value_error)
      << "before " << before.value_error << ", after " << after.value_error;
}

// PpoUpdate::run gathers each minibatch's rows just before its step. Held to the plain
// algorithm: per epoch one randperm from the shuffling stream (seed_iter ^ the salt of
// docs/learning.md), the whole buffer copied in that order, consecutive minibatches of it.
// A short last minibatch (20 samples in 6s) and its skip at one sample are both exercised.
TEST(PpoUpdate, EachEpochStepsThroughTheBufferInItsShuffledOrder) {
  const int n = 3, heads = n;
  auto make_networks = [&] {
    torch::manual_seed(5);
    auto actor = make_actor(PolicyKind::kDeadband, n, -1.0);
    auto critic = std::make_unique<Critic>(n, heads);
    return std::make_pair(std::move(actor), std::move(critic));
  };
  auto [actor, critic] = make_networks();
  auto [ref_actor, ref_critic] = make_networks();
  ASSERT_TRUE(torch::equal(actor->block().flat(), ref_actor->block().flat()));

  for (const int minibatch : {6, 19}) {  // 20 = 6 + 6 + 6 + 2; 20 = 19 + 1 (the 1 is skipped)
    SCOPED_TRACE("minibatch " + std::to_string(minibatch));
    RolloutBuffer buffer(10, 2, n, heads);
    torch::manual_seed(11 + minibatch);
    for (torch::Tensor* t : {&buffer.obs, &buffer.actions, &buffer.logprobs, &buffer.values,
                             &buffer.rewards, &buffer.next_value}) {
      t->copy_(torch::randn(t->sizes()) * 0.3);
    }
    buffer.dones.narrow(0, 4, 1).fill_(1.0f);
    PpoOptions o;
    o.minibatch_size = minibatch;
    o.epochs = 3;
    const std::uint64_t seed_iter = 77;

    PpoUpdate update(o, actor.get(), critic.get());
    update.run(&buffer, seed_iter);  // packs buffer.rows, then the epochs

    PpoUpdate reference(o, ref_actor.get(), ref_critic.get());
    at::Generator shuffle =
        at::make_generator<at::CPUGeneratorImpl>(seed_iter ^ 0x9E3779B97F4A7C15ULL);
    const int64_t samples = buffer.samples(), width = buffer.layout.width;
    for (int e = 0; e < o.epochs; ++e) {
      const torch::Tensor perm =
          torch::randperm(samples, shuffle, torch::TensorOptions().dtype(torch::kLong));
      const torch::Tensor shuffled = buffer.rows.index_select(0, perm).contiguous();
      for (int64_t start = 0; start < samples; start += minibatch) {
        const int64_t size = std::min<int64_t>(minibatch, samples - start);
        if (size < 2) continue;
        reference.minibatch_step(shuffled.data_ptr<float>() + start * width, size, buffer.layout);
      }
    }
    EXPECT_TRUE(torch::equal(actor->block().flat(), ref_actor->block().flat()));
    EXPECT_TRUE(torch::equal(critic->block().flat(), ref_critic->block().flat()));
    EXPECT_FALSE(torch::equal(actor->block().flat(), make_networks().first->block().flat()))
        << "the update moved the actor";
  }
}

}  // namespace
}  // namespace gridrl::rl
