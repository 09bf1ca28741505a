// The networks: the paper's parameter counts, the decentralized actor's structure (agent j's
// action depends on agent j's parameters and state only), the batched forward against a
// per-agent loop, every kind's closed-form row passes against torch, and the flat Adam
// against torch::optim::Adam.
#include "rl/networks.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <cstring>

namespace gridrl::rl {
namespace {

TEST(Networks, ParameterCountsAreThePapers) {
  // n = 16: 16 x (2*4+4 + 4*4+4 + 4*2+2) = 16 x 42 = 672;
  // 32*64+64 + 64*64+64 + 64*32+32 = 8352. Log-std (32) excluded as in the paper.
  EXPECT_EQ(DecentralizedActor(16, 0).num_parameters(), 672);
  EXPECT_EQ(CentralizedActor(16, 0).num_parameters(), 8352);
  EXPECT_EQ(Critic(16).num_parameters(), 32 * 64 + 64 + 64 * 64 + 64 + 64 + 1);
}

TEST(Networks, DecentralizedForwardEqualsOneSmallNetworkPerAgent) {
  torch::manual_seed(3);
  const int n = 5;
  DecentralizedActor actor(n, 0);
  {
    torch::NoGradGuard g;  // non-zero biases so they are exercised too
    for (int p : {1, 3, 5}) actor.block().param(static_cast<size_t>(p)).normal_();
  }
  const torch::Tensor obs = torch::randn({7, 2 * n});
  const torch::Tensor mean = actor.mean(obs);
  const auto& b = actor.block();
  for (int i = 0; i < n; ++i) {
    torch::Tensor x = obs.narrow(1, 2 * i, 2);
    x = torch::tanh(torch::matmul(x, b.param(0)[i].t()) + b.param(1)[i]);
    x = torch::tanh(torch::matmul(x, b.param(2)[i].t()) + b.param(3)[i]);
    x = torch::matmul(x, b.param(4)[i].t()) + b.param(5)[i];
    EXPECT_TRUE(torch::allclose(mean.narrow(1, 2 * i, 2), x, 1e-6, 1e-6)) << "agent " << i;
  }
}

TEST(Networks, HandWrittenBackwardEqualsAutograd) {
  torch::manual_seed(8);
  const int n = 6;
  DecentralizedActor actor(n, 0);
  {
    torch::NoGradGuard g;
    for (size_t p = 0; p < 6; ++p) actor.block().param(p).normal_();
  }
  const torch::Tensor obs = torch::randn({5, 2 * n});
  const torch::Tensor weights = torch::randn({5, 2 * n});
  EXPECT_TRUE(torch::allclose(actor.mean(obs), actor.mean_reference(obs), 1e-5, 1e-5));
  actor.block().zero_grad();
  (actor.mean(obs) * weights).sum().backward();
  const torch::Tensor fast = actor.block().flat_grad().clone();
  actor.block().zero_grad();
  (actor.mean_reference(obs) * weights).sum().backward();
  EXPECT_TRUE(torch::allclose(fast, actor.block().flat_grad(), 1e-4, 1e-5));
}

TEST(Networks, DecentralizedCrossAgentGradientsAreExactlyZero) {
  torch::manual_seed(4);
  const int n = 4;
  DecentralizedActor actor(n, 0);
  const torch::Tensor obs = torch::randn({3, 2 * n}).requires_grad_(true);
  const torch::Tensor mean = actor.mean(obs);
  for (int j = 0; j < n; ++j) {
    for (int out = 0; out < 2; ++out) {
      const torch::Tensor y = mean.select(1, 2 * j + out).sum();
      std::vector<torch::Tensor> inputs{obs};
      for (size_t p = 0; p < 6; ++p) inputs.push_back(actor.block().param(p));
      const auto grads = torch::autograd::grad({y}, inputs, {}, /*retain_graph=*/true,
                                               /*create_graph=*/false, /*allow_unused=*/true);
      // d mean_j / d obs_i and d mean_j / d theta_i vanish exactly for i != j.
      for (int i = 0; i < n; ++i) {
        const bool own = i == j;
        const torch::Tensor d_obs = grads[0].narrow(1, 2 * i, 2);
        EXPECT_EQ(d_obs.abs().max().item<float>() == 0.0f, !own) << "obs " << i << " j " << j;
        for (size_t p = 1; p <= 6; ++p) {
          const float m = grads[p][i].abs().max().item<float>();
          if (!own) {
            EXPECT_EQ(m, 0.0f) << "param " << p << " agent " << i << " mean " << j;
          }
        }
      }
    }
  }
}

TEST(Networks, InitializationFollowsCleanRl) {
  torch::manual_seed(5);
  DecentralizedActor actor(3, -0.5);
  const auto& b = actor.block();
  // Orthogonal per agent: W W^T = gain^2 I on the short side.
  const torch::Tensor w1 = b.param(0)[1];  // [4, 2]: columns orthonormal x sqrt(2)
  EXPECT_TRUE(torch::allclose(torch::matmul(w1.t(), w1), 2 * torch::eye(2), 1e-5, 1e-5));
  const torch::Tensor w3 = b.param(4)[2];  // [2, 4]: rows orthonormal x 0.01
  EXPECT_TRUE(torch::allclose(torch::matmul(w3, w3.t()), 1e-4 * torch::eye(2), 1e-7, 1e-7));
  EXPECT_EQ(b.param(1).abs().sum().item<float>(), 0.0f);
  EXPECT_TRUE(torch::allclose(actor.log_std(), torch::full({6}, -0.5)));
}

TEST(Networks, FlatGradientsAndAdamMatchTorchAdam) {
  torch::manual_seed(6);
  Critic critic(3);
  // A reference copy of the parameters, trained with torch's own Adam.
  std::vector<torch::Tensor> ref;
  for (size_t p = 0; p < critic.block().size(); ++p) {
    ref.push_back(critic.block().param(p).detach().clone().requires_grad_(true));
  }
  torch::optim::Adam adam(ref, torch::optim::AdamOptions(1e-2).eps(1e-5));
  FlatAdam flat(&critic.block(), 1e-2, 1e-5);
  for (int step = 0; step < 5; ++step) {
    const torch::Tensor obs = torch::randn({8, 6});
    critic.block().zero_grad();
    critic.values(obs).square().mean().backward();
    flat.step();
    adam.zero_grad();
    torch::Tensor x = torch::tanh(torch::addmm(ref[1], obs, ref[0].t()));
    x = torch::tanh(torch::addmm(ref[3], x, ref[2].t()));
    torch::addmm(ref[5], x, ref[4].t()).squeeze(1).square().mean().backward();
    adam.step();
  }
  for (size_t p = 0; p < ref.size(); ++p) {
    EXPECT_TRUE(torch::allclose(critic.block().param(p), ref[p], 1e-6, 1e-6))
        << "param " << p << ": max |diff| "
        << (critic.block().param(p) - ref[p]).abs().max().item<double>();
  }
}

// FlatAdam's SSE loop does each element's arithmetic as the scalar formula does, so the
// parameters are bitwise those of torch::optim::Adam's update written out element by element,
// on a block whose size is not a multiple of the vector width (the scalar tail).
TEST(Networks, FlatAdamIsBitwiseTheScalarUpdate) {
  using Shapes = std::vector<std::vector<int64_t>>;
  torch::manual_seed(11);
  ParameterBlock block(Shapes{{1003}});
  block.flat().copy_(torch::randn({1003}));
  const double lr = 3e-4, eps = 1e-5, beta1 = 0.9, beta2 = 0.999;
  FlatAdam adam(&block, lr, eps, beta1, beta2);
  std::vector<float> p(block.flat().data_ptr<float>(), block.flat().data_ptr<float>() + 1003);
  std::vector<float> m(1003, 0.0f), v(1003, 0.0f);
  for (int step = 1; step <= 4; ++step) {
    block.flat_grad().copy_(torch::randn({1003}) * (step == 2 ? 1e-20 : 1.0));
    const float* g = block.flat_grad().data_ptr<float>();
    adam.step();
    const double bc1 = 1 - std::pow(beta1, step), bc2 = 1 - std::pow(beta2, step);
    const float b1 = float(beta1), b2 = float(beta2), c1 = float(1 - beta1), c2 = float(1 - beta2);
    const float sqrt_bc2 = float(std::sqrt(bc2)), e = float(eps), step_size = float(lr / bc1);
    for (size_t i = 0; i < p.size(); ++i) {
      m[i] = b1 * m[i] + c1 * g[i];
      v[i] = b2 * v[i] + c2 * g[i] * g[i];
      p[i] -= step_size * m[i] / (std::sqrt(v[i]) / sqrt_bc2 + e);
    }
    const float* got = block.flat().data_ptr<float>();
    for (size_t i = 0; i < p.size(); ++i) {
      ASSERT_EQ(std::memcmp(&got[i], &p[i], sizeof(float)), 0)
          << "step " << step << ", element " << i << ": " << got[i] << " vs " << p[i];
    }
  }
}

// The norm of a large gradient (summed in four partial sums) against a long-double sum.
TEST(Networks, GradientNormOfManyElementsIsTheL2Norm) {
  using Shapes = std::vector<std::vector<int64_t>>;
  torch::manual_seed(12);
  ParameterBlock a(Shapes{{100001}}), b(Shapes{{7}});
  a.flat_grad().copy_(torch::randn({100001}));
  b.flat_grad().copy_(torch::randn({7}) * 100);
  long double sum = 0;
  for (ParameterBlock* block : {&a, &b}) {
    const float* g = block->flat_grad().data_ptr<float>();
    for (int64_t i = 0; i < block->numel(); ++i) sum += static_cast<long double>(g[i]) * g[i];
  }
  const double expected = std::sqrt(static_cast<double>(sum));
  EXPECT_NEAR(grad_norm({&a, &b}), expected, 1e-13 * expected);
}

TEST(Networks, GradientClippingScalesAllBlocksJointly) {
  using Shapes = std::vector<std::vector<int64_t>>;
  ParameterBlock a(Shapes{{2}}), b(Shapes{{1}});
  a.flat_grad().copy_(torch::tensor({3.0f, 0.0f}));
  b.flat_grad().copy_(torch::tensor({4.0f}));
  const double norm = grad_norm({&a, &b});
  EXPECT_NEAR(norm, 5.0, 1e-9);
  EXPECT_EQ(clip_scale(norm, 1.0), static_cast<float>(1.0 / (5.0 + 1e-6)));
  EXPECT_EQ(clip_scale(norm, 10.0), 1.0f);  // within the bound: unscaled
}

TEST(Networks, FlatAdamWithAScaleIsTheStepOnScaledGradients) {
  // The clip applied inside Adam gives bitwise the parameters of Adam on clipped gradients.
  using Shapes = std::vector<std::vector<int64_t>>;
  torch::manual_seed(8);
  ParameterBlock a(Shapes{{1027}}), b(Shapes{{1027}});
  a.flat().copy_(torch::randn({1027}));
  b.flat().copy_(a.flat());
  FlatAdam adam_a(&a, 1e-3, 1e-5), adam_b(&b, 1e-3, 1e-5);
  const float scale = 0.37f;
  for (int step = 0; step < 5; ++step) {
    a.flat_grad().copy_(torch::randn({1027}));
    b.flat_grad().copy_(a.flat_grad());
    float* g = b.flat_grad().data_ptr<float>();
    for (int64_t i = 0; i < b.numel(); ++i) g[i] *= scale;
    adam_a.step(scale);
    adam_b.step();
    EXPECT_TRUE(torch::equal(a.flat(), b.flat())) << "step " << step;
  }
}

// The closed-form passes every network kind implements for the PPO update (forward_rows,
// backward_rows) against its torch forward and autograd, on rows wider than an observation
// (the update's stride).
TEST(Networks, ClosedFormRowPassesEqualTorchForEveryKind) {
  torch::manual_seed(5);
  const int n = 4, batch = 3;
  const int64_t d = 2 * n, stride = d + 3;
  const torch::Tensor rows = torch::randn({batch, stride});
  const torch::Tensor obs = rows.narrow(1, 0, d).contiguous();
  const torch::Tensor g = torch::randn({batch, d});
  for (PolicyKind kind :
       {PolicyKind::kDecentralized, PolicyKind::kCentralized, PolicyKind::kDeadband}) {
    SCOPED_TRACE(policy_kind_name(kind));
    auto actor = make_actor(kind, n, -0.5);
    KernelScratch scratch;
    torch::Tensor mean = torch::zeros({batch, d});
    actor->forward_rows(rows.data_ptr<float>(), stride, batch, mean.data_ptr<float>(), &scratch);
    const torch::Tensor ref = actor->mean(obs);
    EXPECT_LE((mean - ref).abs().max().item<double>(), 1e-6);
    actor->block().zero_grad();
    (ref * g).sum().backward();
    const torch::Tensor autograd_grad = actor->block().flat_grad().clone();
    actor->block().zero_grad();
    actor->backward_rows(rows.data_ptr<float>(), stride, batch, g.data_ptr<float>(), &scratch);
    EXPECT_LE((actor->block().flat_grad() - autograd_grad).abs().max().item<double>(), 1e-5);
  }
  Critic critic(n, 2);
  KernelScratch scratch;
  torch::Tensor values = torch::zeros({batch, 2});
  critic.forward_rows(rows.data_ptr<float>(), stride, batch, values.data_ptr<float>(), &scratch);
  const torch::Tensor ref = critic.values(obs);
  EXPECT_LE((values - ref).abs().max().item<double>(), 1e-6);
  const torch::Tensor gv = torch::randn({batch, 2});
  critic.block().zero_grad();
  (ref * gv).sum().backward();
  const torch::Tensor autograd_grad = critic.block().flat_grad().clone();
  critic.block().zero_grad();
  critic.backward_rows(rows.data_ptr<float>(), stride, batch, gv.data_ptr<float>(), &scratch);
  EXPECT_LE((critic.block().flat_grad() - autograd_grad).abs().max().item<double>(), 1e-5);
}

}  // namespace
}  // namespace gridrl::rl
