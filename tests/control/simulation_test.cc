// gridrl simulate's run over time (control/simulation.h): the report's definitions on a
// hand-made series, where a moment falls among the data's rows, the clouds, every controller
// on the built-in feeder over a day, and -- with no controller acting -- the same voltages and
// taps as the time-series engine running the script with the data as its LoadShapes.
#include "control/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <memory>
#include <vector>

#include "../dss/script_dir.h"
#include "builtin_data.h"
#include "common/error.h"
#include "control/series_metrics.h"
#include "data/load_data.h"
#include "data/shape_export.h"
#include "env/cloud_process.h"
#include "env/feeder_loads.h"
#include "env/pv_env.h"
#include "oracle/oracle_controller.h"
#include "powerflow/control_devices.h"
#include "session/session.h"
#include "test_support.h"

namespace gridrl::control {
namespace {

TEST(SeriesTally, MinutesOutsideTheRangesAndEnergiesFollowTheirDefinitions) {
  SeriesTally tally;
  // Two agents, two steps of half an hour each.
  const double v1[] = {0.949, 1.0}, p1[] = {2, 0}, pe1[] = {3, 1}, q1[] = {1, -2};
  const double v2[] = {1.06, 0.9}, p2[] = {1, 1}, pe2[] = {1, 1}, q2[] = {0, 0.5};
  SeriesStep s;
  s.hours = 0.5;
  s.agents = 2;
  s.v_pu = v1, s.p_kw = p1, s.p_env_kw = pe1, s.q_kvar = q1;
  s.source_kw = 10, s.losses_kw = 1, s.reward = -1, s.violations = 1;
  tally.add(s);
  s.v_pu = v2, s.p_kw = p2, s.p_env_kw = pe2, s.q_kvar = q2;
  s.source_kw = 20, s.losses_kw = 3, s.reward = 0, s.violations = 2;
  tally.add(s);
  tally.add_failed_step();
  const SeriesFigures f = tally.figures();
  EXPECT_EQ(f.steps, 2);
  EXPECT_EQ(f.failed_steps, 1);
  EXPECT_DOUBLE_EQ(f.hours, 1.0);
  // Outside A: 0.949 (step 1), 1.06 and 0.9 (step 2): three agent-steps of 30 minutes.
  EXPECT_DOUBLE_EQ(f.agent_minutes_outside_a, 90);
  // Outside B (0.9167-1.0583): 1.06 and 0.9.
  EXPECT_DOUBLE_EQ(f.agent_minutes_outside_b, 60);
  EXPECT_DOUBLE_EQ(f.v_min_pu, 0.9);
  EXPECT_DOUBLE_EQ(f.v_max_pu, 1.06);
  EXPECT_DOUBLE_EQ(f.pv_available_kwh, 0.5 * (3 + 1 + 1 + 1));
  EXPECT_DOUBLE_EQ(f.pv_delivered_kwh, 0.5 * (2 + 0 + 1 + 1));
  EXPECT_DOUBLE_EQ(f.pv_curtailed_kwh(), 1.0);
  EXPECT_DOUBLE_EQ(f.curtailment_fraction(), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(f.q_injected_kvarh, 0.5 * (1 + 0.5));
  EXPECT_DOUBLE_EQ(f.q_absorbed_kvarh, 0.5 * 2);
  EXPECT_DOUBLE_EQ(f.losses_kwh, 2.0);
  EXPECT_DOUBLE_EQ(f.source_kwh, 15.0);
  EXPECT_DOUBLE_EQ(f.mean_reward, -0.5);
  EXPECT_DOUBLE_EQ(f.violation_fraction, 3.0 / 4.0);
}

TEST(RowBlend, ARowsValueSitsAtItsIntervalsEndAndIsLinearBetween) {
  const std::vector<double> series = {10, 20, 40};
  // Hourly rows: row 0 at 1 h, row 1 at 2 h, row 2 at 3 h; wrapping after the last.
  EXPECT_DOUBLE_EQ(env::row_blend(1.0, 3, 60).value(series), 10);
  EXPECT_DOUBLE_EQ(env::row_blend(2.0, 3, 60).value(series), 20);
  EXPECT_DOUBLE_EQ(env::row_blend(1.25, 3, 60).value(series), 12.5);
  EXPECT_DOUBLE_EQ(env::row_blend(2.5, 3, 60).value(series), 30);
  EXPECT_DOUBLE_EQ(env::row_blend(3.5, 3, 60).value(series), 25);  // row 2 to row 0
  EXPECT_DOUBLE_EQ(env::row_blend(0.5, 3, 60).value(series), 25);  // before row 0's point
  EXPECT_DOUBLE_EQ(env::row_blend(4.0, 3, 60).value(series), 10);
  // 1-minute rows: a moment a rounding error off a row's point is that row exactly.
  const std::vector<double> minutes = {1, 2, 3, 4};
  const env::RowBlend b = env::row_blend(3.0 / 60.0, 4, 1);
  EXPECT_EQ(b.row0, 2);
  EXPECT_EQ(b.w, 0.0);
  EXPECT_EQ(env::row_at(0.999, 3, 60), 0);
  EXPECT_EQ(env::row_at(1.0, 3, 60), 1);
  EXPECT_EQ(env::row_at(3.5, 3, 60), 0);
}

TEST(CloudProcess, IsSeededUniformAtAnyMomentAndCorrelatedOverItsTime) {
  env::CloudProcess a(0.2, 900, 7), b(0.2, 900, 7), clear(0.2, 0, 7);
  double sum = 0, below_half = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double c = a.advance(3600);  // hours: nearly independent draws
    ASSERT_EQ(c, b.advance(3600));
    ASSERT_GE(c, 0.2);
    ASSERT_LE(c, 1.0);
    sum += c;
    below_half += c < 0.6 ? 1 : 0;
    EXPECT_EQ(clear.advance(3600), 1.0);
  }
  EXPECT_NEAR(sum / n, 0.6, 0.01);  // the mean of U[0.2, 1]
  EXPECT_NEAR(below_half / n, 0.5, 0.015);
  // One second apart the sky barely moves; an hour apart it is another sky.
  double step_second = 0, step_hour = 0;
  for (int k = 0; k < 1000; ++k) {
    const double c0 = a.factor();
    step_second += std::fabs(a.advance(1) - c0);
    const double c1 = a.factor();
    step_hour += std::fabs(a.advance(3600) - c1);
  }
  EXPECT_LT(step_second, 0.1 * step_hour);
}

env::EnvConfig day_config() {
  env::EnvConfig c;
  c.agents = gridrl::env::AgentChoice{};
  return c;
}

SimulationOptions day_at(double start_hours) {
  SimulationOptions o;
  o.start_hours = start_hours;
  o.hours = 24;
  o.step_s = 3600;
  o.control_steps = 20;
  return o;
}

TEST(Simulation, EveryControllerRunsADayWithoutFailureOrNaN) {
  env::PvEnv env(env::FeederSpec{}, testing::builtin_load_data(7), day_config());
  for (const std::string& name : baseline_names()) {
    std::unique_ptr<Controller> c = make_baseline(name, BaselineOptions{});
    int observed = 0;
    const SimulationResult r =
        simulate(&env, c.get(), day_at(24 * 3), [&](const SimulationStep& s) {
          ++observed;
          EXPECT_FALSE(s.failed) << name;
          for (int i = 0; i < s.env->num_agents(); ++i) {
            ASSERT_TRUE(std::isfinite(s.env->v_pu(i))) << name;
            ASSERT_LE(s.env->p_kw(i), s.env->p_env_kw(i) + 1e-12) << name;
          }
        });
    const SeriesFigures& f = r.figures;
    EXPECT_EQ(observed, 24) << name;
    EXPECT_EQ(f.steps, 24) << name;
    EXPECT_DOUBLE_EQ(f.hours, 24) << name;
    EXPECT_GT(f.pv_available_kwh, 0) << name;
    EXPECT_TRUE(std::isfinite(f.v_min_pu) && std::isfinite(f.v_max_pu)) << name;
    EXPECT_TRUE(std::isfinite(f.losses_kwh) && f.losses_kwh > 0) << name;
    EXPECT_EQ(f.tap_operations.size(), r.regcontrols.size()) << name;
    if (name == "none") {
      EXPECT_EQ(f.pv_curtailed_kwh(), 0.0);
      EXPECT_EQ(f.q_injected_kvarh + f.q_absorbed_kvarh, 0.0);
    }
  }
}

TEST(Simulation, IntegralVoltVarKeepsTheDayInRangeAWhereMpptLeavesIt) {
  // June 21st: at noon the PV (twice the load's peak) lifts the feeder out of Range A.
  env::PvEnv env(env::FeederSpec{}, testing::builtin_load_data(180), day_config());
  auto none = make_baseline("none", BaselineOptions{});
  auto vv = make_baseline("voltvar-integral", BaselineOptions{});
  const SeriesFigures mppt = simulate(&env, none.get(), day_at(24 * 171)).figures;
  const SeriesFigures integral = simulate(&env, vv.get(), day_at(24 * 171)).figures;
  ASSERT_GT(mppt.agent_minutes_outside_a, 0) << "the day must need control for this test";
  EXPECT_LT(integral.agent_minutes_outside_a, 0.5 * mppt.agent_minutes_outside_a);
  EXPECT_GT(integral.q_absorbed_kvarh, 0);
}

TEST(Simulation, TheSameSeedGivesTheSameRunAndAnotherSeedAnotherSky) {
  env::PvEnv env(env::FeederSpec{}, testing::builtin_load_data(7), day_config());
  auto c = make_baseline("voltvar-integral", BaselineOptions{});
  SimulationOptions o = day_at(24 * 2);
  const SeriesFigures a = simulate(&env, c.get(), o).figures;
  const SeriesFigures b = simulate(&env, c.get(), o).figures;
  EXPECT_EQ(a.pv_available_kwh, b.pv_available_kwh);
  EXPECT_EQ(a.q_absorbed_kvarh, b.q_absorbed_kvarh);
  EXPECT_EQ(a.v_max_pu, b.v_max_pu);
  EXPECT_EQ(a.losses_kwh, b.losses_kwh);
  o.seed = 2;
  EXPECT_NE(simulate(&env, c.get(), o).figures.pv_available_kwh, a.pv_available_kwh);
  o.cloud_tau_s = 0;  // a clear sky: more sun than any cloudy one
  EXPECT_GT(simulate(&env, c.get(), o).figures.pv_available_kwh, a.pv_available_kwh);
}

TEST(OutageProcess, IsOfflineItsShareOfTheTimeInOutagesOfItsMeanLength) {
  OutageProcess p(50, 0.2, 3.0, 11);
  long long offline = 0, samples = 0, outages = 0;
  std::vector<char> before(50, 0);
  for (int i = 0; i < 50; ++i) before[static_cast<size_t>(i)] = p.offline(i) ? 1 : 0;
  for (int k = 0; k < 20000; ++k) {
    p.advance(0.25);
    for (int i = 0; i < 50; ++i) {
      const bool off = p.offline(i);
      offline += off ? 1 : 0;
      outages += off && !before[static_cast<size_t>(i)] ? 1 : 0;
      before[static_cast<size_t>(i)] = off ? 1 : 0;
      ++samples;
    }
  }
  const double share = static_cast<double>(offline) / static_cast<double>(samples);
  EXPECT_NEAR(share, 0.2, 0.01);
  const double mean_hours = 0.25 * static_cast<double>(offline) / static_cast<double>(outages);
  EXPECT_NEAR(mean_hours, 3.0, 0.2);  // an exponential's mean, sampled every quarter hour
}

TEST(Simulation, EachRobustnessOptionChangesWhatItShould) {
  env::PvEnv env(env::FeederSpec{}, testing::builtin_load_data(180), day_config());
  auto none = make_baseline("none", BaselineOptions{});
  auto vv = make_baseline("voltvar", BaselineOptions{});
  const SimulationOptions base = day_at(24 * 171);
  const SeriesFigures none0 = simulate(&env, none.get(), base).figures;
  const SeriesFigures vv0 = simulate(&env, vv.get(), base).figures;
  auto finite = [](const SeriesFigures& f) {
    return f.failed_steps == 0 && std::isfinite(f.v_min_pu) && std::isfinite(f.v_max_pu) &&
           std::isfinite(f.losses_kwh) && std::isfinite(f.q_absorbed_kvarh) &&
           std::isfinite(f.mean_reward);
  };
  // Noise moves what Volt-VAR does, not what MPPT does; the sky stays the same.
  SimulationOptions o = base;
  o.measurement_noise_pu = 0.01;
  const SeriesFigures vv_noisy = simulate(&env, vv.get(), o).figures;
  EXPECT_TRUE(finite(vv_noisy));
  EXPECT_NE(vv_noisy.q_absorbed_kvarh, vv0.q_absorbed_kvarh);
  EXPECT_EQ(vv_noisy.pv_available_kwh, vv0.pv_available_kwh);
  EXPECT_EQ(simulate(&env, none.get(), o).figures.v_max_pu, none0.v_max_pu);
  // Outages: what offline inverters could have given is lost; nothing else breaks.
  o = base;
  o.outage_fraction = 0.3;
  const SeriesFigures none_out = simulate(&env, none.get(), o).figures;
  EXPECT_TRUE(finite(none_out));
  EXPECT_EQ(none_out.pv_available_kwh, none0.pv_available_kwh);
  EXPECT_GT(none_out.curtailment_fraction(), 0.1);
  EXPECT_LT(none_out.curtailment_fraction(), 0.5);
  EXPECT_TRUE(finite(simulate(&env, vv.get(), o).figures));
  // Load growth: more energy through the substation, the same sun.
  o = base;
  o.load_scale = 1.5;
  const SeriesFigures none_grown = simulate(&env, none.get(), o).figures;
  EXPECT_TRUE(finite(none_grown));
  EXPECT_GT(none_grown.source_kwh, none0.source_kwh + 100);
  EXPECT_EQ(none_grown.pv_available_kwh, none0.pv_available_kwh);
  // And the environment is left as episodes expect it: the same run again, the same figures.
  EXPECT_EQ(simulate(&env, vv.get(), base).figures.q_absorbed_kvarh, vv0.q_absorbed_kvarh);
}

TEST(Simulation, TheOracleSolvesEachMomentAnew) {
  env::EnvConfig c = day_config();
  c.agents = gridrl::env::AgentChoice::evenly_spread(6);
  env::PvEnv env(env::FeederSpec{}, testing::builtin_load_data(180), c);
  oracle::OracleController o(&env);
  SimulationOptions so = day_at(24 * 171 + 10);
  so.hours = 3;
  so.control_steps = 1;
  std::vector<double> delivered;
  simulate(&env, &o, so, [&](const SimulationStep& s) {
    double p = 0;
    for (int i = 0; i < s.env->num_agents(); ++i) p += s.env->p_kw(i);
    delivered.push_back(p);
  });
  EXPECT_EQ(o.stats().episodes, 1 + 3);  // the start, then every step's conditions
  ASSERT_EQ(delivered.size(), 3u);
  EXPECT_NE(delivered[0], delivered[1]);
  EXPECT_NE(delivered[1], delivered[2]);
}

TEST(Simulation, BadOptionsAreErrors) {
  env::PvEnv env(env::FeederSpec{}, testing::builtin_load_data(2), day_config());
  auto c = make_baseline("none", BaselineOptions{});
  SimulationOptions o = day_at(0);
  o.step_s = 0;
  EXPECT_THROW(simulate(&env, c.get(), o), Error);
  o = day_at(0);
  o.hours = 1.0 / 7.0;  // not a whole number of hourly steps
  EXPECT_THROW(simulate(&env, c.get(), o), Error);
  o = day_at(-1);
  EXPECT_THROW(simulate(&env, c.get(), o), Error);
  o = day_at(0);
  o.outage_fraction = 1;
  EXPECT_THROW(simulate(&env, c.get(), o), Error);
  o = day_at(0);
  o.measurement_noise_pu = -0.1;
  EXPECT_THROW(simulate(&env, c.get(), o), Error);
  EXPECT_THROW(parse_regulator_mode("sometimes"), Error);
}

// With no controller acting and no PV (inverters of 1e-9 times the load: nothing the power
// flow sees), simulate's feeder is the script's in a yearly solution that follows the data as
// LoadShapes: every node's voltage and every tap at every step of a summer day whose load
// moves the regulators, in ControlMode=Time.
TEST(Simulation, WithoutControlItIsTheTimeSeriesEnginesRunOfTheScript) {
  namespace ts = test_support;
  const std::string index = ts::shared_path("data/iowa240/loads/csv/load_index.csv");
  const std::string master = ts::shared_path("data/iowa240/opendss/Master.dss");
  if (index.empty() || master.empty()) GRIDRL_SKIP_DATA_TEST("../shared/data/iowa240 is absent");
  const auto data = std::make_shared<data::LoadData>(data::read_load_index(index));
  constexpr int kSteps = 24;
  constexpr int kStartHour = 24 * 199;  // July 19th

  testing::ScriptDir dir;
  const data::ShapeExport shapes = data::write_load_shapes(*data, dir.path("shapes"));
  session::Session engine;
  engine.run_file(master);
  std::vector<std::vector<std::complex<double>>> engine_v;
  std::vector<std::vector<int>> engine_taps;
  engine.on_step = [&](const powerflow::TimeStep&, powerflow::PowerFlow& pf) {
    engine_v.push_back(pf.voltages());
    std::vector<int> taps;
    for (const model::RegControl& rc : engine.circuit().regcontrols.items()) {
      taps.push_back(powerflow::tap_position(*engine.circuit().transformers.find(rc.transformer),
                                             powerflow::regulated_winding(rc)));
    }
    engine_taps.push_back(taps);
  };
  for (const std::string& cmd : {"Redirect " + shapes.script,
                                 "Set mode=yearly stepsize=1h number=" + std::to_string(kSteps) +
                                     " hour=" + std::to_string(kStartHour) +
                                     " controlmode=time tolerance=1e-10 maxiterations=100",
                                 std::string("Solve")}) {
    engine.interpreter().run_command(cmd, SourceLocation{"test", 1});
  }
  ASSERT_EQ(engine_v.size(), static_cast<size_t>(kSteps));

  env::EnvConfig config;
  config.agents = gridrl::env::AgentChoice{};
  config.tolerance_pu = 1e-10;
  config.max_iterations = 100;
  config.settle_regulators = false;
  config.pv_scale = 1e-9;
  env::FeederSpec feeder;
  feeder.script_path = master;
  env::PvEnv env(feeder, data, config);
  auto none = make_baseline("none", BaselineOptions{});
  SimulationOptions o;
  o.start_hours = kStartHour;
  o.hours = kSteps;
  o.control_steps = 1;
  o.settled_start = false;
  o.cloud_tau_s = 0;
  int k = 0;
  simulate(&env, none.get(), o, [&](const SimulationStep& s) {
    ASSERT_FALSE(s.failed);
    const std::vector<std::complex<double>>& v = env.powerflow().voltages();
    const std::vector<std::complex<double>>& ve = engine_v[static_cast<size_t>(k)];
    ASSERT_EQ(v.size(), ve.size());
    double worst = 0;
    for (size_t n = 0; n < v.size(); ++n) {
      const double base_v = env.powerflow().node_vbase_v(static_cast<int>(n));
      worst = std::max(worst, std::abs(v[n] - ve[n]) / (base_v > 0 ? base_v : 1.0));
    }
    EXPECT_LT(worst, 1e-7) << "step " << s.index;
    EXPECT_EQ(*s.taps, engine_taps[static_cast<size_t>(k)]) << "step " << s.index;
    ++k;
  });
  EXPECT_EQ(k, kSteps);
  EXPECT_NE(engine_taps.front(), engine_taps.back()) << "no tap moved: the test proves less";
}

}  // namespace
}  // namespace gridrl::control
