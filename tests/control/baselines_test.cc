// The rules utilities run, against hand values of IEEE 1547-2018 Category B (Volt-VAR: full
// injection 0.44 S below 0.92 pu, none in 0.98-1.02, full absorption -0.44 S above 1.08, linear
// between, slope 0.44 / 0.06 per pu; Volt-Watt: full P to 1.06 pu, 0.2 of rated at 1.10),
// written out here rather than taken from control/curves.h, and the integral Volt-VAR law step by
// step: Q_next = clamp(Q / S + clamp(gain x error, -0.2, 0.2), -0.44, 0.44) S with the error to the
// dead band's nearer edge.
#include "control/baselines.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "builtin_data.h"
#include "common/error.h"
#include "env/pv_env.h"

namespace gridrl::control {
namespace {

double category_b_q_pu(double v) {
  if (v <= 0.92) return 0.44;
  if (v < 0.98) return 0.44 * (0.98 - v) / 0.06;
  if (v <= 1.02) return 0.0;
  if (v < 1.08) return -0.44 * (v - 1.02) / 0.06;
  return -0.44;
}

double category_b_p_pu(double v) {
  if (v <= 1.06) return 1.0;
  if (v >= 1.10) return 0.2;
  return 1.0 - 0.8 * (v - 1.06) / 0.04;
}

// The built-in feeder with a lot of sun: voltages above the dead band at many agents.
std::unique_ptr<env::PvEnv> high_voltage_env() {
  env::EnvConfig c;
  c.pv_scale = 4;
  c.episode_steps = 20;
  return std::make_unique<env::PvEnv>(env::FeederSpec{}, testing::builtin_load_data(28), c);
}

TEST(Baselines, VoltVarIsCategoryBAndAbsorbsAtHighVoltage) {
  std::unique_ptr<env::PvEnv> owned = high_voltage_env();
  env::PvEnv& env = *owned;
  env.reset(2);
  auto vv = make_baseline("voltvar", BaselineOptions{});
  const int n = env.num_agents();
  std::vector<double> p(static_cast<size_t>(n)), q(p.size());
  vv->act(env, p.data(), q.data());
  int absorbing = 0;
  for (int i = 0; i < n; ++i) {
    const double s = env.s_kva(i), v = env.v_pu(i);
    EXPECT_NEAR(q[i], category_b_q_pu(v) * s, 1e-9 * s) << "agent " << i << " at " << v << " pu";
    if (v > 1.02) {
      EXPECT_LT(q[i], 0.0) << "agent " << i << " at " << v << " pu absorbs";
      ++absorbing;
    }
    // Reactive priority: P yields to make room for Q, never beyond what the sun gives.
    EXPECT_NEAR(p[i], std::min(env.p_env_kw(i), std::sqrt(s * s - q[i] * q[i])), 1e-9 * s);
  }
  EXPECT_GT(absorbing, n / 4) << "the case has voltages above the dead band";
  EXPECT_THROW(make_baseline("nonsense", BaselineOptions{}), Error);
}

TEST(Baselines, VoltWattIsCategoryB) {
  std::unique_ptr<env::PvEnv> owned = high_voltage_env();
  env::PvEnv& env = *owned;
  env.reset(2);
  auto vw = make_baseline("voltwatt", BaselineOptions{});
  const int n = env.num_agents();
  std::vector<double> p(static_cast<size_t>(n)), q(p.size());
  vw->act(env, p.data(), q.data());
  for (int i = 0; i < n; ++i) {
    const double cap = category_b_p_pu(env.v_pu(i)) * env.p_rated_kw(i);
    EXPECT_NEAR(p[i], std::min(env.p_env_kw(i), cap), 1e-9 * env.s_kva(i)) << "agent " << i;
    EXPECT_EQ(q[i], 0.0);
  }
}

TEST(Baselines, IntegralVoltVarStepsTowardTheDeadBandAtItsGain) {
  std::unique_ptr<env::PvEnv> owned = high_voltage_env();
  env::PvEnv& env = *owned;
  env.reset(4);
  BaselineOptions o;  // gain 5 pu of S per pu of voltage error, at most 0.2 S per step
  auto rule = make_baseline("voltvar-integral", o);
  rule->design(&env);
  rule->reset(env);
  const int n = env.num_agents();
  std::vector<double> p(static_cast<size_t>(n)), q(p.size());
  int moved = 0;
  for (int t = 0; t < 6; ++t) {
    rule->act(env, p.data(), q.data());
    for (int i = 0; i < n; ++i) {
      const double s = env.s_kva(i), v = env.v_pu(i);
      const double error = v < 0.98 ? 0.98 - v : (v > 1.02 ? 1.02 - v : 0.0);
      const double step = std::clamp(5.0 * error, -0.2, 0.2);
      const double expected = std::clamp(env.q_kvar(i) / s + step, -0.44, 0.44) * s;
      EXPECT_NEAR(q[i], expected, 1e-9 * s) << "step " << t << ", agent " << i << " at " << v;
      if (error != 0) ++moved;
    }
    ASSERT_FALSE(env.step_setpoints(p.data(), q.data()).powerflow_failed);
  }
  EXPECT_GT(moved, n) << "voltages outside the dead band move Q";
}

}  // namespace
}  // namespace gridrl::control
