// The regulator states of every hour (hourly_controls.h) on the built-in feeder: each hour is
// the previous hour's state settled on its own load without PV, the environments of one
// instance share its states, and a reset puts its hour's state in place.
#include "env/hourly_controls.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "builtin_data.h"
#include "common/error.h"
#include "data/load_data.h"
#include "env/instance.h"
#include "env/pv_env.h"
#include "feeders/builtin_feeder.h"
#include "powerflow/controls.h"
#include "problem/problem.h"
#include "test_support.h"

namespace gridrl::env {
namespace {

std::shared_ptr<const data::LoadData> week_of_data() { return testing::builtin_load_data(7); }

// The built-in feeder with line-drop compensation on its regulators, so that the taps follow
// the daily load (its own regulators, sensing at the substation, stay within their band).
FeederSpec compensated_feeder() {
  static const std::string path = [] {
    // One file per process: ctest runs these tests side by side, and a file one test is
    // reading must not be rewritten by another.
    const std::string p = std::string(GRIDRL_BINARY_DIR) + "/test-hourly-controls-" +
                          std::to_string(::getpid()) + ".dss";
    std::ofstream out(p);
    out << feeders::make_builtin_feeder({}).dss_script;
    for (const char* reg : {"reg1a", "reg1b", "reg1c"}) {
      out << "Edit RegControl." << reg << " R=6 X=12\n";
    }
    out << "Solve\n";
    return p;
  }();
  static const struct Remover {
    ~Remover() { std::remove(path.c_str()); }
  } remover;
  FeederSpec f;
  f.script_path = path;
  return f;
}

EnvConfig config() {
  EnvConfig c;
  c.agents = gridrl::env::AgentChoice::evenly_spread(6);
  c.episode_steps = 5;
  return c;
}

TEST(HourlyControls, EveryHourIsThePreviousHourSettledOnItsOwnLoad) {
  PvEnv env(compensated_feeder(), week_of_data(), config());
  const HourlyControls* hourly = env.hourly_controls();
  ASSERT_NE(hourly, nullptr);
  ASSERT_EQ(static_cast<int>(hourly->states.size()), week_of_data()->rows);
  EXPECT_EQ(hourly->failures, 0);
  std::set<std::vector<double>> distinct;
  for (const ControlState& s : hourly->states) distinct.insert(s.taps);
  EXPECT_GT(distinct.size(), 1u) << "the regulator should follow the daily load";

  powerflow::PowerFlow& pf = env.powerflow();
  model::Circuit& circuit = pf.circuit();
  const ControlledElements controlled = controlled_elements(circuit);
  ASSERT_FALSE(controlled.transformers.empty());
  for (const Agent& a : env.agents()) pf.set_injection_power(a.pv_injection, 0, 0);
  for (int h : {1, 9, 30, week_of_data()->rows - 1}) {
    apply_control_state(hourly->states[static_cast<size_t>(h - 1)], controlled, &circuit, &pf);
    pf.reinitialize();
    env.set_hour_loads(h);
    const powerflow::ControlSummary c = powerflow::solve_with_controls(&pf, {});
    ASSERT_TRUE(c.last.converged());
    EXPECT_EQ(capture_control_state(circuit, controlled), hourly->states[static_cast<size_t>(h)])
        << "hour " << h;
  }
}

TEST(HourlyControls, EnvironmentsOfOneInstanceShareItsStatesAndResetsUseThem) {
  const auto instance = make_instance(FeederSpec{}, week_of_data(), config());
  ASSERT_NE(instance->hourly, nullptr);
  PvEnv a(instance), b(instance);
  EXPECT_EQ(a.hourly_controls(), instance->hourly.get());
  EXPECT_EQ(b.hourly_controls(), instance->hourly.get());
  const ControlledElements controlled = controlled_elements(a.powerflow().circuit());
  for (std::uint64_t seed : {3u, 4u, 5u}) {
    a.reset(seed);
    EXPECT_EQ(capture_control_state(a.powerflow().circuit(), controlled),
              a.hourly_controls()->states[static_cast<size_t>(a.hour())]);
  }
  // Another instance of the same problem computes the same states.
  EXPECT_EQ(make_instance(FeederSpec{}, week_of_data(), config())->hourly->states,
            instance->hourly->states);
}

TEST(HourlyControls, OtherSettingsShareTheStatesUnlessTheSolveChanges) {
  const auto instance = make_instance(FeederSpec{}, week_of_data(), config());
  EnvConfig q_only = config();
  q_only.q_only = true;
  EXPECT_EQ(with_config(*instance, q_only)->hourly, instance->hourly);
  EnvConfig tighter = config();
  tighter.tolerance_pu = 1e-6;
  const auto recomputed = with_config(*instance, tighter);
  EXPECT_NE(recomputed->hourly, instance->hourly);
  ASSERT_NE(recomputed->hourly, nullptr);
  EXPECT_EQ(recomputed->hourly->states.size(), instance->hourly->states.size());
  EnvConfig bad = config();
  bad.delta = -1;
  EXPECT_THROW(with_config(*instance, bad), Error);
}

TEST(HourlyControls, SettlingOffKeepsTheScriptsOwnState) {
  EnvConfig off = config();
  off.settle_regulators = false;
  PvEnv env(FeederSpec{}, week_of_data(), off);
  EXPECT_EQ(env.hourly_controls(), nullptr);
  const ControlledElements controlled = controlled_elements(env.powerflow().circuit());
  const ControlState before = capture_control_state(env.powerflow().circuit(), controlled);
  env.reset(8);
  EXPECT_EQ(capture_control_state(env.powerflow().circuit(), controlled), before);
}

// The pass over `hours` hours in two identical environments, one with PowerFlow's factor reuse
// (the default: incremental assembly of Y, refactorizations written into the existing solve
// schedule) and one without (every change assembled and converted from scratch, as before):
// the same regulator and capacitor states hour by hour, the same failures, the same number of
// factorizations and bitwise the same voltages at the end.
void expect_factor_reuse_changes_nothing(const FeederSpec& feeder,
                                         const std::shared_ptr<const data::LoadData>& data,
                                         int hours) {
  EnvConfig c = config();
  c.settle_regulators = false;  // the pass is run below, twice
  PvEnv reuse(feeder, data, c), plain(feeder, data, c);
  plain.powerflow().set_factor_reuse(false);
  struct Pass {
    HourlyControls controls;
    long long factorizations = 0;
    std::vector<std::complex<double>> voltages;
  };
  auto run = [&](PvEnv& env) {
    powerflow::PowerFlow& pf = env.powerflow();
    model::Circuit& circuit = pf.circuit();
    for (const Agent& a : env.agents()) pf.set_injection_power(a.pv_injection, 0, 0);
    powerflow::SolveOptions options;
    options.tolerance = c.tolerance_pu;
    options.max_iterations = c.max_iterations;
    const long long before = pf.factorizations();
    Pass p;
    p.controls = settle_hours_in_order(
        &pf, &circuit, controlled_elements(circuit), hours, [&](int h) { env.set_hour_loads(h); },
        options);
    p.factorizations = pf.factorizations() - before;
    p.voltages = pf.voltages();
    return p;
  };
  const Pass a = run(reuse), b = run(plain);
  ASSERT_EQ(a.controls.states.size(), b.controls.states.size());
  for (size_t h = 0; h < a.controls.states.size(); ++h) {
    ASSERT_EQ(a.controls.states[h], b.controls.states[h]) << "hour " << h;
  }
  EXPECT_EQ(a.controls.failed, b.controls.failed);
  EXPECT_EQ(a.factorizations, b.factorizations);
  EXPECT_GT(a.factorizations, hours / 10) << "the taps should move, or nothing was tested";
  EXPECT_TRUE(a.voltages == b.voltages) << "voltages differ (bitwise) after the pass";
}

TEST(HourlyControls, FactorReuseGivesTheSameStatesOnTheBuiltinFeeder) {
  expect_factor_reuse_changes_nothing(compensated_feeder(), week_of_data(), week_of_data()->rows);
}

// A feeder whose regulators and switched capacitors both move: shared data, hence skipped
// without it. Synthesized (builtin) load data, a month of hours.
TEST(HourlyControls, FactorReuseGivesTheSameStatesOnIeee13) {
  const std::string script = test_support::shared_path("feeders/13Bus/IEEE13Nodeckt.dss");
  if (script.empty()) {
    GRIDRL_SKIP_DATA_TEST(
        "../shared/feeders/13Bus/IEEE13Nodeckt.dss not found: the IEEE 13 feeder "
        "is shared data outside the repository");
  }
  problem::ProblemSettings p;
  p.feeder.script_path = script;
  expect_factor_reuse_changes_nothing(p.feeder, problem::load_problem_data(p, nullptr), 30 * 24);
}

// The feeder the optimization is for (12 single-phase regulators and 9 switched capacitors
// under control, ~3 factorizations an hour);
// a day of hours keeps the test short.
TEST(HourlyControls, FactorReuseGivesTheSameStatesOn8500Node) {
  const std::string script = test_support::shared_path("feeders/8500-Node/Master.dss");
  if (script.empty()) {
    GRIDRL_SKIP_DATA_TEST(
        "../shared/feeders/8500-Node/Master.dss not found: the IEEE 8500-Node "
        "feeder is shared data outside the repository");
  }
  problem::ProblemSettings p;
  p.feeder.script_path = script;
  expect_factor_reuse_changes_nothing(p.feeder, problem::load_problem_data(p, nullptr), 24);
}

}  // namespace
}  // namespace gridrl::env
