// The drift-free actor: exactly zero Q increment inside its dead band and non-increasing
// increments in the voltage for any parameters (a property test over a grid of voltages),
// no dependence on another agent's state, the hand-written forward and backward against
// autograd, and the initial curve equal to integral Volt-VAR's.
#include "rl/deadband_actor.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <vector>

#include "control/stability.h"

namespace gridrl::rl {
namespace {

// Observations whose agent i sees voltage v[i] (s_V = (1 - V) / 0.05); s_P random.
torch::Tensor observations(const std::vector<float>& v, int n) {
  const int64_t batch = static_cast<int64_t>(v.size());
  torch::Tensor obs = torch::randn({batch, 2 * n});
  for (int64_t b = 0; b < batch; ++b) {
    for (int i = 0; i < n; ++i) obs[b][2 * i + 1] = (1.0f - v[static_cast<size_t>(b)]) / 0.05f;
  }
  return obs;
}

std::vector<float> voltage_grid() {
  std::vector<float> v;
  for (int k = 0; k <= 400; ++k) v.push_back(0.90f + 0.0005f * static_cast<float>(k));
  return v;
}

void randomize(DeadbandActor& actor) {
  torch::NoGradGuard g;
  actor.block().param(0).normal_(0.0, 1.0);
}

TEST(DeadbandActor, ZeroQInsideTheBandAndMonotoneEverywhere) {
  torch::manual_seed(5);
  const int n = 8;
  for (int trial = 0; trial < 20; ++trial) {
    DeadbandActor actor(n, -1.0);
    if (trial > 0) randomize(actor);
    const std::vector<float> v = voltage_grid();
    torch::NoGradGuard g;
    const torch::Tensor mean = actor.mean(observations(v, n));
    const float* theta = actor.block().data(0);
    for (int i = 0; i < n; ++i) {
      const float* t = theta + i * DeadbandActor::kThetas;
      const double hi = 1 + 0.05 * std::exp(t[DeadbandActor::kBandHigh]);
      const double lo = 1 - 0.05 * std::exp(t[DeadbandActor::kBandLow]);
      const double p_threshold = 1 + 0.05 * std::exp(t[DeadbandActor::kPThreshold]);
      for (size_t b = 0; b < v.size(); ++b) {
        // Float rounding decides a point within 1e-5 pu of a threshold: no claim there.
        auto near = [&](double threshold) { return std::fabs(v[b] - threshold) < 1e-5; };
        if (near(hi) || near(lo) || near(p_threshold)) continue;
        const float a_p = mean[static_cast<int64_t>(b)][2 * i].item<float>();
        const float a_q = mean[static_cast<int64_t>(b)][2 * i + 1].item<float>();
        if (v[b] >= lo && v[b] <= hi) {
          EXPECT_EQ(a_q, 0.0f) << "V " << v[b] << " agent " << i;
        }
        if (v[b] > hi) {
          EXPECT_LT(a_q, 0.0f);  // absorbs above the band
        }
        if (v[b] < lo) {
          EXPECT_GT(a_q, 0.0f);  // injects below it
        }
        if (v[b] > p_threshold) {
          EXPECT_LT(a_p, 0.0f);
        }
        if (v[b] < p_threshold) {
          EXPECT_GT(a_p, 0.0f);
        }
        if (b == 0) continue;
        const float prev_p = mean[static_cast<int64_t>(b - 1)][2 * i].item<float>();
        const float prev_q = mean[static_cast<int64_t>(b - 1)][2 * i + 1].item<float>();
        EXPECT_LE(a_q, prev_q + 1e-6f) << "Q increment rises with V at " << v[b];
        EXPECT_LE(a_p, prev_p + 1e-6f) << "P increment rises with V at " << v[b];
      }
    }
  }
}

TEST(DeadbandActor, InitialCurveIsIntegralVoltVar) {
  // Integral Volt-VAR: Q/S changes by 5 (1.02 - V) per step above 1.02 pu (dead band
  // 0.98..1.02); the environment moves Q/S by 0.2 per unit of action.
  const DeadbandInit init = deadband_init_for(0.2, 0.03);
  DeadbandActor actor(1, 0.0, init);
  torch::NoGradGuard g;
  const std::vector<float> v = {0.95f, 0.97f, 0.99f, 1.0f, 1.015f, 1.025f, 1.04f};
  const torch::Tensor mean = actor.mean(observations(v, 1));
  for (size_t b = 0; b < v.size(); ++b) {
    const double error = v[b] < 0.98 ? 0.98 - v[b] : (v[b] > 1.02 ? 1.02 - v[b] : 0.0);
    EXPECT_NEAR(0.2 * mean[static_cast<int64_t>(b)][1].item<double>(), 5 * error, 1e-5)
        << "V " << v[b];
  }
  // P: curtailed only above 1 + delta.
  EXPECT_GT(mean[5][0].item<float>(), 0.0f);  // 1.025
  EXPECT_LT(mean[6][0].item<float>(), 0.0f);  // 1.04
}

// Under a band narrower than the rule's dead band allows (delta 0.01 against the dead band's
// +-0.02), the dead band narrows to two thirds of the band: Q absorbs at 1.008 pu, inside the
// band, and curtailment still waits for 1 + delta.
TEST(DeadbandActor, ANarrowBandNarrowsTheDeadBand) {
  DeadbandActor actor(1, 0.0, deadband_init_for(0.2, 0.01));
  torch::NoGradGuard g;
  const std::vector<float> v = {0.992f, 0.994f, 1.0f, 1.006f, 1.008f, 1.012f};
  const torch::Tensor mean = actor.mean(observations(v, 1));
  const double edge = 0.01 * 2.0 / 3.0;
  for (size_t b = 0; b < v.size(); ++b) {
    const double error =
        v[b] < 1 - edge ? 1 - edge - v[b] : (v[b] > 1 + edge ? 1 + edge - v[b] : 0.0);
    EXPECT_NEAR(0.2 * mean[static_cast<int64_t>(b)][1].item<double>(), 5 * error, 1e-5)
        << "V " << v[b];
  }
  EXPECT_LT(mean[4][1].item<float>(), 0.0f);  // 1.008: Q absorbs inside the band
  EXPECT_GE(mean[4][0].item<float>(), 0.0f);  // ... and P is not curtailed there
  EXPECT_LT(mean[5][0].item<float>(), 0.0f);  // 1.012: curtailed above 1 + delta
  EXPECT_EQ(deadband_init_for(0.2, 0.05).q_high, DeadbandInit{}.q_high) << "wide bands: the rule's";
}

TEST(DeadbandActor, HandWrittenPassesEqualAutograd) {
  torch::manual_seed(9);
  const int n = 6, batch = 32;
  DeadbandActor actor(n, 0.0);
  randomize(actor);
  const torch::Tensor obs = torch::randn({batch, 2 * n});
  const torch::Tensor weights = torch::randn({batch, 2 * n});
  std::vector<float> out(static_cast<size_t>(batch * 2 * n));
  std::vector<float> e(static_cast<size_t>(n * DeadbandActor::kThetas));
  deadband::exp_of(actor.block().data(0), n * DeadbandActor::kThetas, e.data());
  deadband::forward(obs.data_ptr<float>(), 2 * n, batch, n, e.data(), out.data());
  const torch::Tensor fast = torch::from_blob(out.data(), {batch, 2 * n}, torch::kFloat32);
  EXPECT_TRUE(torch::allclose(fast, actor.mean(obs), 1e-5, 1e-6));

  actor.block().zero_grad();
  (actor.mean(obs) * weights).sum().backward();
  const torch::Tensor ref = actor.block().flat_grad().narrow(0, 0, n * DeadbandActor::kThetas);
  std::vector<float> dtheta(static_cast<size_t>(n * DeadbandActor::kThetas), 0.0f);
  deadband::backward(obs.data_ptr<float>(), 2 * n, batch, n, e.data(), weights.data_ptr<float>(),
                     dtheta.data());
  const torch::Tensor got =
      torch::from_blob(dtheta.data(), {n * DeadbandActor::kThetas}, torch::kFloat32);
  EXPECT_TRUE(torch::allclose(got, ref, 1e-4, 1e-5));
  EXPECT_GT(ref.abs().sum().item<float>(), 0.0f);
}

// The actor keeps exp(theta) in the caller's scratch; a step that changes theta (Adam's, the
// projection's) must be seen by the next pass through the same scratch, bitwise as a fresh one.
TEST(DeadbandActor, KeptExponentialsFollowEveryChangeOfTheParameters) {
  torch::manual_seed(4);
  const int n = 5, batch = 3;
  DeadbandActor actor(n, 0.0);
  randomize(actor);
  const torch::Tensor obs = torch::randn({batch, 2 * n});
  const float* x = obs.data_ptr<float>();
  KernelScratch kept;
  auto mean_with = [&](KernelScratch* scratch) {
    std::vector<float> mean(static_cast<size_t>(batch * 2 * n));
    actor.forward_rows(x, 2 * n, batch, mean.data(), scratch);
    return mean;
  };
  const std::vector<float> before = mean_with(&kept);
  float* theta = actor.block().data(0);
  theta[DeadbandActor::kGainHigh] += 0.5f;         // agent 0's Q gain
  theta[n * DeadbandActor::kThetas - 1] -= 0.25f;  // the last agent's return gain
  KernelScratch fresh;
  const std::vector<float> after = mean_with(&kept);
  EXPECT_EQ(after, mean_with(&fresh));
  EXPECT_NE(after, before);
  // And the backward pass through the kept scratch gives the fresh scratch's gradient.
  const torch::Tensor g = torch::randn({batch, 2 * n});
  auto gradient_with = [&](KernelScratch* scratch) {
    actor.block().zero_grad();
    actor.backward_rows(x, 2 * n, batch, g.data_ptr<float>(), scratch);
    return actor.block().flat_grad().clone();
  };
  EXPECT_TRUE(torch::equal(gradient_with(&kept), gradient_with(&fresh)));
}

TEST(DeadbandActor, EachAgentSeesOnlyItsOwnVoltage) {
  torch::manual_seed(2);
  const int n = 4;
  DeadbandActor actor(n, 0.0);
  randomize(actor);
  const torch::Tensor obs = torch::randn({3, 2 * n}).requires_grad_(true);
  const torch::Tensor mean = actor.mean(obs);
  for (int j = 0; j < n; ++j) {
    const torch::Tensor grad =
        torch::autograd::grad({mean.narrow(1, 2 * j, 2).sum()}, {obs}, {}, true)[0];
    for (int i = 0; i < n; ++i) {
      // Nothing of another agent's state, nor of the own s_P (the curve is of V alone).
      EXPECT_EQ(grad.narrow(1, 2 * i, 1).abs().max().item<float>(), 0.0f);
      if (i != j) {
        EXPECT_EQ(grad.narrow(1, 2 * i + 1, 1).abs().max().item<float>(), 0.0f);
      }
    }
  }
}

// Steepest Q slope of agent i's mean action over the voltage grid, in Q/S per pu per step
// (the environment moves Q/S by dq_max_frac per unit of action).
double steepest_q_slope(const DeadbandActor& actor, int n, int i, double dq_max_frac) {
  torch::NoGradGuard g;
  const std::vector<float> v = voltage_grid();
  const torch::Tensor mean = actor.mean(observations(v, n));
  double steepest = 0;
  for (size_t b = 1; b < v.size(); ++b) {
    const double da = mean[static_cast<int64_t>(b)][2 * i + 1].item<double>() -
                      mean[static_cast<int64_t>(b - 1)][2 * i + 1].item<double>();
    steepest = std::max(steepest, std::fabs(da) * dq_max_frac / (v[b] - v[b - 1]));
  }
  return steepest;
}

TEST(DeadbandActor, StabilityCapsScaleTheRuleToAFractionOfTheEdge) {
  // Two agents, X_Q = [[0.3, 0.1], [0.1, 0.3]]: the rule's gain 5 makes the modes 5 x 0.4 and
  // 5 x 0.2, so its edge is 2 / 2 = 1 (the rule sits on it) and 0.7 of it caps the gains at
  // 0.7 x the rule's (Q only: the P channel is left out).
  env::VoltageSensitivities x;
  x.n = 2;
  x.dv_dq = {0.3, 0.1, 0.1, 0.3};
  x.dv_dp = {0, 0, 0, 0};
  const DeadbandInit init = deadband_init_for(0.2, 0.03);
  for (GainCapShape shape : {GainCapShape::kUniform, GainCapShape::kPerAgent}) {
    // Equal column sums: per-agent caps are the uniform ones.
    const GainCaps caps = stable_gain_caps(x, init, 0.7, 0.2, 0.09, /*q_only=*/true, shape);
    EXPECT_NEAR(caps.scale, 0.7, 1e-9);
    ASSERT_EQ(caps.q.size(), 2u);
    EXPECT_NEAR(caps.q[0], 0.7 * init.q_gain, 1e-9);
    EXPECT_NEAR(caps.q[1], 0.7 * init.q_gain, 1e-9);
    EXPECT_TRUE(caps.p.empty());
  }
  // A stiff feeder (modes 10x smaller): the rule is well inside, the caps above it.
  for (double& d : x.dv_dq) d *= 0.1;
  EXPECT_NEAR(stable_gain_caps(x, init, 0.7, 0.2, 0.09, true, GainCapShape::kUniform).scale, 7.0,
              1e-9);
}

TEST(DeadbandActor, PerAgentCapsFollowEachAgentsCouplingAndSitAtTheSameEdge) {
  // Agent 0 near the source (its Q moves the voltages little), agent 1 at the feeder's end:
  // X_Q = [[0.1, 0.1], [0.1, 0.5]], column sums 0.2 and 0.6. Per agent, agent 0 may act 3x as
  // strongly as agent 1, and the pair still sits at 0.7 of the edge of the loop it makes.
  env::VoltageSensitivities x;
  x.n = 2;
  x.dv_dq = {0.1, 0.1, 0.1, 0.5};
  x.dv_dp = {0.2, 0.1, 0.1, 0.3};  // column sums 0.3 and 0.4
  const DeadbandInit init = deadband_init_for(0.2, 0.03);
  const GainCaps uniform = stable_gain_caps(x, init, 0.7, 0.2, 0.09, false, GainCapShape::kUniform);
  const GainCaps own = stable_gain_caps(x, init, 0.7, 0.2, 0.09, false, GainCapShape::kPerAgent);
  ASSERT_EQ(own.q.size(), 2u);
  ASSERT_EQ(own.p.size(), 2u);
  EXPECT_NEAR(own.q[0] / own.q[1], 3.0, 1e-9);
  EXPECT_NEAR(own.p[0] / own.p[1], 4.0 / 3.0, 1e-9);
  EXPECT_NEAR(uniform.q[0], uniform.q[1], 1e-12);
  // The agent at the end is held lower than under uniform caps, the one near the source higher.
  EXPECT_LT(own.q[1], uniform.q[1]);
  EXPECT_GT(own.q[0], uniform.q[0]);
  // Both sets of caps (in the certificate's units) put the loop at 0.7 of its edge.
  for (const GainCaps* caps : {&uniform, &own}) {
    std::vector<double> q_pu, p_pu;
    for (size_t j = 0; j < 2; ++j) {
      q_pu.push_back(caps->q[j] * 0.2 / 0.05);
      p_pu.push_back(caps->p[j] * 0.09 / 0.05);
    }
    EXPECT_NEAR(control::stability_edge(x, q_pu, p_pu), 1 / 0.7, 1e-9);
  }
  // A stiff feeder, where the rule is inside the margin: nothing to lower, per-agent caps are
  // the uniform ones (every agent free above the rule).
  for (double& d : x.dv_dq) d *= 0.01;
  for (double& d : x.dv_dp) d *= 0.01;
  const GainCaps stiff = stable_gain_caps(x, init, 0.7, 0.2, 0.09, false, GainCapShape::kPerAgent);
  EXPECT_GT(stiff.scale, 1.0);
  EXPECT_DOUBLE_EQ(stiff.q[0], stiff.q[1]);
  EXPECT_DOUBLE_EQ(stiff.p[0], stiff.p[1]);
}

TEST(DeadbandActor, GainCapsHoldAtTheStartAndAfterEveryProjection) {
  const int n = 3;
  DeadbandActor actor(n, 0.0, deadband_init_for(0.2, 0.03));
  ASSERT_NEAR(steepest_q_slope(actor, n, 0, 0.2), 5.0, 1e-3);  // integral Volt-VAR
  // Agent 0 capped below the rule, the others above it: only agent 0 is lowered.
  const double cap = 0.5 * 1.25;  // half the rule's gain, in action units
  EXPECT_EQ(actor.set_gain_caps({cap, 10.0, 1000.0}, {}), 1);
  EXPECT_NEAR(steepest_q_slope(actor, n, 0, 0.2), 2.5, 1e-3);
  EXPECT_NEAR(steepest_q_slope(actor, n, 1, 0.2), 5.0, 1e-3);
  // An update that raises every gain is pulled back onto the caps, and only there.
  {
    torch::NoGradGuard g;
    for (int k : {DeadbandActor::kGainHigh, DeadbandActor::kGainLow}) {
      actor.block().param(0).select(1, k).add_(3.0);
    }
  }
  actor.project();
  EXPECT_NEAR(steepest_q_slope(actor, n, 0, 0.2), 2.5, 1e-3);
  EXPECT_NEAR(steepest_q_slope(actor, n, 1, 0.2), 10.0 * 0.2 / 0.05, 1e-2);  // its cap
  const double raised = 5.0 * std::exp(3.0);                                 // below its cap
  EXPECT_NEAR(steepest_q_slope(actor, n, 2, 0.2), raised, raised * 1e-3);
}

TEST(DeadbandActor, ParameterCountAndBadInit) {
  EXPECT_EQ(DeadbandActor(16, 0).num_parameters(), 16 * 7);
  DeadbandInit bad;
  bad.q_gain = 0;
  EXPECT_ANY_THROW(DeadbandActor(2, 0, bad));
}

}  // namespace
}  // namespace gridrl::rl
