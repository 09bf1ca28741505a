// The stability certificate (control/stability.h) on hand-made loops whose spectral radius is
// known in closed form, voltvar-stable's gains, and the certificate's verdict on real feeders
// next to what the controllers then do.
#include "control/stability.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "builtin_data.h"
#include "common/error.h"
#include "control/baselines.h"
#include "control/evaluate.h"
#include "data/load_data.h"
#include "env/pv_env.h"
#include "problem/problem.h"
#include "test_support.h"

namespace gridrl::control {
namespace {

// Two agents whose voltages respond to Q as [[a, b], [b, a]] (pu per pu of S): the
// eigenvalues of X are a + b and a - b.
env::VoltageSensitivities two_bus_loop(double a, double b) {
  env::VoltageSensitivities x;
  x.n = 2;
  x.dv_dq = {a, b, b, a};
  x.dv_dp = {0, 0, 0, 0};
  return x;
}

TEST(Stability, ALoopThatReadsNoVoltageNeedsNoSensitivities) {
  // MPPT (no slopes at all) and an agent whose P remembers itself with no voltage slope: the
  // radius without X is the one with it; a voltage slope without X is an error.
  const env::VoltageSensitivities x = two_bus_loop(0.3, 0.1);
  LoopSlopes none(2), memory_only(2), integral(2);
  memory_only.memory[0] = 0.5;  // agent 0: dP/dP_prev
  integral.set_integral_q(1, 2.0);
  for (const LoopSlopes* s : {&none, &memory_only}) {
    EXPECT_FALSE(s->reads_voltage());
    EXPECT_EQ(loop_spectral_radius(*s, env::VoltageSensitivities{}), loop_spectral_radius(*s, x));
  }
  EXPECT_EQ(loop_spectral_radius(memory_only, x), 0.5);
  EXPECT_TRUE(integral.reads_voltage());
  EXPECT_THROW(loop_spectral_radius(integral, env::VoltageSensitivities{}), Error);
}

TEST(Stability, IntegralLoopRadiusIsOneMinusGainTimesEachEigenvalue) {
  const env::VoltageSensitivities x = two_bus_loop(0.3, 0.1);  // eigenvalues 0.4, 0.2
  for (double gain : {1.0, 2.5, 4.0, 6.0}) {
    LoopSlopes s(2);
    s.set_integral_q(0, gain);
    s.set_integral_q(1, gain);
    const double expected = std::max(std::fabs(1 - gain * 0.4), std::fabs(1 - gain * 0.2));
    EXPECT_NEAR(loop_spectral_radius(s, x), expected, 1e-12) << "gain " << gain;
  }
  // 2 / 0.4 = 5 is the edge: the rule's default gain of 5 sits exactly on it here.
  LoopSlopes stable(2), unstable(2);
  for (int i = 0; i < 2; ++i) {
    stable.set_integral_q(i, 4.0);
    unstable.set_integral_q(i, 6.0);
  }
  EXPECT_LT(loop_spectral_radius(stable, x), 1.0);
  EXPECT_GT(loop_spectral_radius(unstable, x), 1.0);
}

TEST(Stability, TwoInvertersOnOneBusHaveANeutralModeNotAnUnstableOne) {
  // Both see the same voltage: X = [[a, a], [a, a]], eigenvalues 2a and 0. The mode of 0 (one
  // raises Q as the other lowers it) leaves the eigenvalue 1 of I - X G: neutral, left out.
  const env::VoltageSensitivities x = two_bus_loop(0.2, 0.2);
  LoopSlopes s(2);
  s.set_integral_q(0, 2.0);
  s.set_integral_q(1, 2.0);
  EXPECT_NEAR(loop_spectral_radius(s, x), std::fabs(1 - 2.0 * 0.4), 1e-12);
  // The same loop with the general Jacobian (a tiny cross term forces it) agrees.
  s.memory[1] = 1e-300;
  EXPECT_NEAR(loop_spectral_radius(s, x), std::fabs(1 - 2.0 * 0.4), 1e-9);
}

TEST(Stability, ProportionalLoopRadiusIsSlopeTimesEigenvalue) {
  // Q = h(V) with slope -k: M = -k X, rho = k max|eig(X)|.
  const env::VoltageSensitivities x = two_bus_loop(0.3, 0.1);
  LoopSlopes s(2);
  s.per_v = {0, -2.0, 0, -2.0};
  EXPECT_NEAR(loop_spectral_radius(s, x), 0.8, 1e-12);
  s.per_v = {0, -3.0, 0, -3.0};
  EXPECT_NEAR(loop_spectral_radius(s, x), 1.2, 1e-12);
}

TEST(Stability, MixedMemoryUsesTheFullJacobian) {
  // One agent, P and Q channels: P proportional (memory 0, slope -1 through X_P = 0.5), Q
  // integral (memory 1, slope -2 through X_Q = 0.25). M = [[-0.5, -0.25], [-1, 0.5]]:
  // eigenvalues +-sqrt(0.25 + 0.25) = +-0.7071.
  env::VoltageSensitivities x;
  x.n = 1;
  x.dv_dp = {0.5};
  x.dv_dq = {0.25};
  LoopSlopes s(1);
  s.memory = {0, 0, 0, 1};
  s.per_v = {-1.0, -2.0};
  EXPECT_NEAR(loop_spectral_radius(s, x), std::sqrt(0.5), 1e-12);
}

TEST(Stability, ConstantSetpointsHaveRadiusZero) {
  EXPECT_EQ(loop_spectral_radius(LoopSlopes(2), two_bus_loop(0.3, 0.1)), 0.0);
}

TEST(Stability, SizesMustAgree) {
  EXPECT_THROW(loop_spectral_radius(LoopSlopes(3), two_bus_loop(0.3, 0.1)), Error);
}

TEST(Stability, StableGainsAreTheBudgetOverEachColumnSumCappedAtTheRule) {
  env::VoltageSensitivities x;
  x.n = 2;
  x.dv_dq = {0.3, 0.1, -0.1, 0.05};  // column sums 0.4 and 0.15
  x.dv_dp = {0, 0, 0, 0};
  const std::vector<double> g = stable_integral_gains(x, 5.0, 1.0);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_DOUBLE_EQ(g[0], 2.5);
  EXPECT_DOUBLE_EQ(g[1], 5.0);  // 1 / 0.15 = 6.7 is more than the rule's 5
}

TEST(Stability, StableGainsShrinkWhereTheBoundLeavesAComplexModeUnstable) {
  // Q at one bus lifts the other's voltage and lowers it the other way round (as phases do on
  // an unbalanced feeder): X G has the modes 0.2 +- 0.8i at the bound's gains of 2, and
  // |1 - mu| = 1.13. Half the edge 2 Re(mu) / |mu|^2 = 0.588 of the mode scales them to 0.588.
  env::VoltageSensitivities x;
  x.n = 2;
  x.dv_dq = {0.1, 0.4, -0.4, 0.1};
  x.dv_dp = {0, 0, 0, 0};
  LoopSlopes bound(2);
  bound.set_integral_q(0, 2.0);
  bound.set_integral_q(1, 2.0);
  EXPECT_NEAR(loop_spectral_radius(bound, x), std::hypot(0.8, 0.8), 1e-12);
  const std::vector<double> g = stable_integral_gains(x, 5.0, 1.0);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_NEAR(g[0], 2.0 * 0.5 * 0.4 / 0.68, 1e-12);
  EXPECT_NEAR(g[1], g[0], 1e-12);
  LoopSlopes designed(2);
  designed.set_integral_q(0, g[0]);
  designed.set_integral_q(1, g[1]);
  EXPECT_LT(loop_spectral_radius(designed, x), 1.0);
}

TEST(Stability, SummaryTakesWorstAndMedian) {
  const CertificateSummary c = summarize_certificate({0.5, 1.2, 0.7, 0.6});
  EXPECT_EQ(c.episodes, 4);
  EXPECT_DOUBLE_EQ(c.worst, 1.2);
  EXPECT_DOUBLE_EQ(c.median, 0.65);
  EXPECT_FALSE(c.stable());
  EXPECT_TRUE(summarize_certificate({0.2}).stable());
  EXPECT_FALSE(summarize_certificate({}).stable());
}

// A controller the certificate passes settles: on the built-in feeder at a high PV level,
// voltvar-stable's setpoints stop moving within an episode.
TEST(Stability, ACertifiedControllerSettles) {
  env::EnvConfig c;
  c.pv_scale = 4;
  c.episode_steps = 100;
  env::PvEnv env(env::FeederSpec{}, testing::builtin_load_data(), c);
  std::unique_ptr<Controller> rule = make_baseline("voltvar-stable", BaselineOptions{});
  EvaluationOptions o;
  o.episodes = 3;
  const EvaluationResult r = evaluate(&env, rule.get(), o);
  ASSERT_EQ(r.certificate.episodes, 3);
  EXPECT_TRUE(r.certificate.stable()) << describe(r.certificate);
  // After the last episode: one more step leaves every voltage where it was.
  std::vector<double> v(static_cast<size_t>(env.num_agents()));
  for (int i = 0; i < env.num_agents(); ++i) v[static_cast<size_t>(i)] = env.v_pu(i);
  std::vector<double> p(v.size()), q(v.size());
  rule->act(env, p.data(), q.data());
  env.step_setpoints(p.data(), q.data());
  for (int i = 0; i < env.num_agents(); ++i) {
    EXPECT_NEAR(env.v_pu(i), v[static_cast<size_t>(i)], 2e-4) << "agent " << i;
  }
}

// The certificate's verdict where the answer is known from what the rule does: integral
// Volt-VAR oscillates on the European LV case at k 4 (its voltages swing from 0.84 to 1.27 pu,
// worse than no control) and settles on Iowa 240.
EvaluationResult evaluate_rule(const problem::ProblemSettings& p, const std::string& rule,
                               int episodes) {
  env::PvEnv env(p.feeder, problem::load_problem_data(p), p.config);
  std::unique_ptr<Controller> c = make_baseline(rule, BaselineOptions{});
  EvaluationOptions o;
  o.episodes = episodes;
  return evaluate(&env, c.get(), o);
}

TEST(Stability, FlagsIntegralVoltVarOnTheLvCaseAndNotTheStableRule) {
  if (test_support::shared_path("feeders/LVTestCase/Master.dss").empty()) {
    GRIDRL_SKIP_DATA_TEST("../shared/feeders/LVTestCase/Master.dss not found");
  }
  problem::ProblemSettings p;
  p.feeder.script_path = std::string(GRIDRL_SOURCE_DIR) + "/experiments/lv_vsource_1pu.dss";
  p.loads = data::parse_load_source("shapes");
  p.config.scenario = env::ScenarioMode::kSolar;
  p.config.pv_scale = 4;
  p.config.hours = env::HourSet::kTest;
  const EvaluationResult integral = evaluate_rule(p, "voltvar-integral", 3);
  EXPECT_FALSE(integral.certificate.stable()) << describe(integral.certificate);
  EXPECT_GT(integral.certificate.median, 1.5);
  const EvaluationResult stable = evaluate_rule(p, "voltvar-stable", 3);
  EXPECT_TRUE(stable.certificate.stable()) << describe(stable.certificate);
  EXPECT_LT(stable.violation_fraction, integral.violation_fraction);
}

TEST(Stability, PassesIntegralVoltVarOnIowa) {
  problem::ProblemSettings p;
  p.feeder.script_path = test_support::shared_path("data/iowa240/opendss/Master.dss");
  p.loads =
      data::parse_load_source(test_support::shared_path("data/iowa240/loads/csv/load_index.csv"));
  if (p.feeder.script_path.empty() || !p.loads.given()) {
    GRIDRL_SKIP_DATA_TEST("../shared/data/iowa240 is absent");
  }
  p.config.pv_scale = 4;
  const EvaluationResult r = evaluate_rule(p, "voltvar-integral", 3);
  EXPECT_TRUE(r.certificate.stable()) << describe(r.certificate);
}

}  // namespace
}  // namespace gridrl::control
