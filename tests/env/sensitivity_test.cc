// The environment's exact voltage sensitivities (PvEnv::sensitivities_now, from the power
// flow's linearization) against central differences of probe() — independent solves of the
// full power flow — on the built-in feeder (three-phase and split-phase agents), a
// single-phase delta load measured line to line, and Iowa 240 when ../shared has it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "builtin_data.h"
#include "data/load_data.h"
#include "dss/script_dir.h"
#include "env/feeder_probe.h"
#include "env/pv_env.h"
#include "test_support.h"

namespace gridrl::env {
namespace {

// Central differences of probe() in P_j and Q_j (steps of 1e-4 S_j) for the columns `cols`,
// compared with the exact sensitivities at the same state.
void expect_matches_finite_differences(PvEnv* env, const std::vector<int>& cols) {
  const int n = env->num_agents();
  FeederProbe probe(env);
  const VoltageSensitivities x = probe.sensitivities_now();
  ASSERT_EQ(x.n, n);
  std::vector<double> p(static_cast<size_t>(n)), q(p.size()), up(p.size()), down(p.size());
  for (int i = 0; i < n; ++i)
    p[static_cast<size_t>(i)] = env->p_kw(i), q[static_cast<size_t>(i)] = env->q_kvar(i);
  double largest = 0;
  for (double d : x.dv_dq) largest = std::max(largest, std::fabs(d));
  ASSERT_GT(largest, 1e-4) << "the sensitivities are not all zero";
  for (int j : cols) {
    for (int axis = 0; axis < 2; ++axis) {
      const double h = 1e-4;
      std::vector<double> pp = p, qq = q;
      std::vector<double>& moved = axis == 0 ? pp : qq;
      double r = 0;
      moved[static_cast<size_t>(j)] += h * env->s_kva(j);
      ASSERT_TRUE(probe.probe(pp.data(), qq.data(), 1e-12, up.data(), &r));
      moved[static_cast<size_t>(j)] -= 2 * h * env->s_kva(j);
      ASSERT_TRUE(probe.probe(pp.data(), qq.data(), 1e-12, down.data(), &r));
      const std::vector<double>& exact = axis == 0 ? x.dv_dp : x.dv_dq;
      for (int i = 0; i < n; ++i) {
        const double fd = (up[static_cast<size_t>(i)] - down[static_cast<size_t>(i)]) / (2 * h);
        EXPECT_NEAR(exact[static_cast<size_t>(i * n + j)], fd, 1e-6 * largest + 1e-9)
            << (axis == 0 ? "dV/dP" : "dV/dQ") << " agent " << i << ", input " << j;
      }
    }
  }
}

TEST(Sensitivity, ExactMatchesFiniteDifferencesOnTheBuiltinFeeder) {
  EnvConfig c;
  c.pv_scale = 3;
  PvEnv env(FeederSpec{}, testing::builtin_load_data(), c);
  env.reset(2);
  // A state off MPPT and unity power factor, so Q and P both sit somewhere general.
  std::vector<double> a(static_cast<size_t>(2 * env.num_agents()));
  for (size_t k = 0; k < a.size(); ++k) a[k] = (k % 2 == 0) ? -0.3 : (k % 4 == 1 ? 0.5 : -0.4);
  env.step(a.data());
  const int n = env.num_agents();
  bool split_phase = false, three_phase = false;
  for (const Agent& ag : env.agents()) {
    split_phase = split_phase || ag.measure == VoltageMeasure::kMeanPhase;
    three_phase = three_phase || ag.measure == VoltageMeasure::kPositiveSequence;
  }
  EXPECT_TRUE(split_phase && three_phase) << "both measures are covered";
  expect_matches_finite_differences(&env, {0, n / 3, n / 2, n - 1});
}

TEST(Sensitivity, ExactMatchesFiniteDifferencesForALineToLineAgent) {
  testing::ScriptDir d;
  const std::string script = d.write(
      "delta.dss",
      "Clear\nNew Circuit.d basekV=12.47 pu=1.0 phases=3 bus1=src MVAsc3=200000 MVAsc1=200000\n"
      "New Line.l bus1=src bus2=b phases=3 R1=2 X1=3 R0=4 X0=6 length=1 units=none\n"
      "New Load.ab bus1=b.1.2 phases=1 conn=delta kV=12.47 kW=300 kvar=60 model=1\n"
      "New Load.c bus1=b.3 phases=1 kV=7.2 kW=200 kvar=40 model=1\n"
      "Set VoltageBases=[12.47]\nCalcVoltageBases\nSolve\n");
  auto data = testing::constant_load_data({{"ab", 300, 60}, {"c", 200, 40}});
  EnvConfig c;
  c.pv_scale = 3;
  PvEnv env(FeederSpec{script}, data, c);
  ASSERT_EQ(env.num_agents(), 2);
  EXPECT_EQ(env.agents()[0].measure, VoltageMeasure::kLineToLine);
  env.reset(1);
  expect_matches_finite_differences(&env, {0, 1});
}

TEST(Sensitivity, ExactMatchesFiniteDifferencesOnIowa) {
  const std::string model = test_support::shared_path("data/iowa240/opendss/Master.dss");
  const std::string index = test_support::shared_path("data/iowa240/loads/csv/load_index.csv");
  if (model.empty() || index.empty()) GRIDRL_SKIP_DATA_TEST("../shared/data/iowa240 is absent");
  EnvConfig c;
  c.pv_scale = 4;
  PvEnv env(FeederSpec{model}, std::make_shared<data::LoadData>(data::read_load_index(index)), c);
  env.reset(7);
  expect_matches_finite_differences(&env, {0, env.num_agents() / 2, env.num_agents() - 1});
}

}  // namespace
}  // namespace gridrl::env
