// PPO's pure pieces: GAE against the plain loop, the clipped surrogate on a hand example,
// value loss, Gaussian log-probability, approx_kl and clip_fraction.
#include "rl/ppo.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

namespace gridrl::rl {
namespace {

TEST(Ppo, VectorizedGaeEqualsThePlainLoop) {
  torch::manual_seed(1);
  const int64_t t = 37, k = 5;
  const torch::Tensor rewards = torch::randn({t, k});
  const torch::Tensor values = torch::randn({t, k});
  const torch::Tensor dones = (torch::rand({t, k}) < 0.1).to(torch::kFloat32);
  const torch::Tensor next_value = torch::randn({k});
  const Gae fast = compute_gae(rewards, values, dones, next_value, 0.99, 0.95);
  const Gae ref = compute_gae_reference(rewards, values, dones, next_value, 0.99, 0.95);
  EXPECT_TRUE(torch::allclose(fast.advantages.to(torch::kFloat64), ref.advantages, 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(fast.returns.to(torch::kFloat64), ref.returns, 1e-5, 1e-5));
}

TEST(Ppo, PerAgentGaeEqualsThePlainLoopPerAgent) {
  // [T, K, H] rewards and values, dones [T, K] shared by the agents of an environment.
  torch::manual_seed(6);
  const int64_t t = 30, k = 3, h = 4;
  const torch::Tensor rewards = torch::randn({t, k, h});
  const torch::Tensor values = torch::randn({t, k, h});
  const torch::Tensor dones = (torch::rand({t, k}) < 0.15).to(torch::kFloat32);
  const torch::Tensor next_value = torch::randn({k, h});
  const Gae fast = compute_gae(rewards, values, dones.unsqueeze(2), next_value, 0.99, 0.95);
  for (int64_t i = 0; i < h; ++i) {
    const Gae ref = compute_gae_reference(rewards.select(2, i), values.select(2, i), dones,
                                          next_value.select(1, i), 0.99, 0.95);
    EXPECT_TRUE(torch::allclose(fast.advantages.select(2, i).to(torch::kFloat64), ref.advantages,
                                1e-5, 1e-5))
        << "agent " << i;
    EXPECT_TRUE(
        torch::allclose(fast.returns.select(2, i).to(torch::kFloat64), ref.returns, 1e-5, 1e-5));
  }
}

TEST(Ppo, LogProbPerHeadSumsToTheJointOne) {
  torch::manual_seed(2);
  const torch::Tensor mean = torch::randn({5, 6}), act = torch::randn({5, 6});
  const torch::Tensor log_std = torch::randn({6}) * 0.3;
  const torch::Tensor joint = gaussian_log_prob(act, mean, log_std);
  const torch::Tensor per = gaussian_log_prob_per_head(act, mean, log_std, 3);
  ASSERT_EQ(per.size(1), 3);
  EXPECT_TRUE(torch::allclose(per.sum(1), joint, 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(gaussian_log_prob_per_head(act, mean, log_std, 1).squeeze(1), joint,
                              1e-6, 1e-6));
}

TEST(Ppo, GaeByHand) {
  // One env, three steps, the episode ends after step 1: A_2 bootstraps on next_value, the
  // episode boundary stops the sum from leaking into A_1.
  const torch::Tensor r = torch::tensor({1.0f, 2.0f, 3.0f}).view({3, 1});
  const torch::Tensor v = torch::tensor({0.5f, 0.25f, 1.0f}).view({3, 1});
  const torch::Tensor d = torch::tensor({0.0f, 1.0f, 0.0f}).view({3, 1});
  const torch::Tensor nv = torch::tensor({2.0f});
  const double g = 0.9, l = 0.5;
  const double a2 = 3 + g * 2 - 1.0;
  const double a1 = 2 - 0.25;
  const double a0 = (1 + g * 0.25 - 0.5) + g * l * a1;
  const Gae gae = compute_gae(r, v, d, nv, g, l);
  EXPECT_NEAR(gae.advantages[2][0].item<float>(), a2, 1e-6);
  EXPECT_NEAR(gae.advantages[1][0].item<float>(), a1, 1e-6);
  EXPECT_NEAR(gae.advantages[0][0].item<float>(), a0, 1e-6);
  EXPECT_NEAR(gae.returns[0][0].item<float>(), a0 + 0.5, 1e-6);
}

TEST(Ppo, ClippedSurrogateByHand) {
  // ratio 1.5, A = +1: clipped to 1.2 -> -1.2. ratio 0.5, A = +1: min(0.5, 0.8) = 0.5 -> -0.5.
  // ratio 0.5, A = -2: -A r = 1.0, -A clip = 1.6 -> 1.6. ratio 1.1, A = -1: 1.1 either way.
  const torch::Tensor ratio = torch::tensor({1.5f, 0.5f, 0.5f, 1.1f});
  const torch::Tensor adv = torch::tensor({1.0f, 1.0f, -2.0f, -1.0f});
  const double expected = (-1.2 - 0.5 + 1.6 + 1.1) / 4;
  EXPECT_NEAR(clipped_surrogate_loss(ratio, adv, 0.2).item<float>(), expected, 1e-6);
  EXPECT_NEAR(clip_fraction(ratio, 0.2).item<float>(), 0.75, 1e-6);
  const torch::Tensor logratio = ratio.log();
  const double kl =
      ((0.5 - std::log(1.5)) + 2 * (-0.5 - std::log(0.5)) + (0.1 - std::log(1.1))) / 4;
  EXPECT_NEAR(approx_kl(logratio, ratio).item<float>(), kl, 1e-6);
}

TEST(Ppo, ValueLossPlainAndClipped) {
  // By hand: V 1.5, return 2, old value 1. Plain: 0.5 (1.5 - 2)^2 = 0.125. Clipped at 0.2:
  // V moves at most 0.2 from the old value, 1.2, and the larger of (1.5 - 2)^2 = 0.25 and
  // (1.2 - 2)^2 = 0.64 is taken: 0.5 x 0.64 = 0.32, the clipped term winning.
  const torch::Tensor v = torch::tensor({1.5f}), ret = torch::tensor({2.0f});
  const torch::Tensor old = torch::tensor({1.0f});
  EXPECT_NEAR(value_loss(v, ret, old, 0).item<float>(), 0.125, 1e-6);
  EXPECT_NEAR(value_loss(v, ret, old, 0.2).item<float>(), 0.32, 1e-6);
  // Where the unclipped term is the larger (V 0.7, old 1, return 2: (0.7 - 2)^2 = 1.69 against
  // the clipped (0.8 - 2)^2 = 1.44) it is kept, 0.845; the mean with the first sample follows.
  const torch::Tensor v2 = torch::tensor({1.5f, 0.7f}), ret2 = torch::tensor({2.0f, 2.0f});
  const torch::Tensor old2 = torch::tensor({1.0f, 1.0f});
  EXPECT_NEAR(value_loss(v2, ret2, old2, 0.2).item<float>(), (0.32 + 0.845) / 2, 1e-6);
}

TEST(Ppo, GaussianLogProbMatchesTheDensity) {
  const torch::Tensor a = torch::tensor({{0.3f, -1.0f}});
  const torch::Tensor mean = torch::tensor({{0.0f, 0.5f}});
  const torch::Tensor log_std = torch::tensor({0.0f, std::log(2.0f)});
  auto logpdf = [](double x, double m, double s) {
    return -0.5 * std::pow((x - m) / s, 2) - std::log(s) - 0.5 * std::log(2 * M_PI);
  };
  EXPECT_NEAR(gaussian_log_prob(a, mean, log_std)[0].item<float>(),
              logpdf(0.3, 0, 1) + logpdf(-1, 0.5, 2), 1e-5);
  EXPECT_NEAR(gaussian_entropy(log_std).item<float>(),
              std::log(2.0) + 2 * 0.5 * (1 + std::log(2 * M_PI)), 1e-5);
}

TEST(Ppo, OptionsValidation) {
  PpoOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.num_envs = 3;  // 2048 % 3 != 0
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("divisible"), std::string::npos);
}

}  // namespace
}  // namespace gridrl::rl
