// RegControl and CapControl in ControlMode=Time (powerflow/time_controls.h): delays, tap
// delays, delayoff and DeadTime on hand-made cases (reverse power: reverse_regulator_test.cc)
// (tests/dss_cases/timed_regulator.dss, timed_capacitor.dss) with the step each action must come at
// worked out from the rules, and every node, tap and capacitor state at every step against OpenDSS
// itself (skipped, saying why, when dss-python or ../shared is absent).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "../session_support.h"
#include "../test_support.h"
#include "common/error.h"
#include "powerflow/controls.h"
#include "powerflow/opendss_series.h"
#include "session/session.h"

namespace gridrl::powerflow {
namespace {

namespace ts = test_support;
using opendss_series::compare_with_opendss;
using opendss_series::Comparison;
using session::Session;

// What each step of a run left: the regulator's tap position, the bank's steps in service, the
// regulator's sensed voltage.
struct Trace {
  std::vector<int> taps, caps;
  std::vector<double> v_sensed;
};

Trace run_trace(const std::string& file, const std::vector<std::string>& cmds) {
  Session s;
  s.run_file(ts::dss_case_path(file));
  for (const std::string& c : cmds) s.interpreter().run_command(c, SourceLocation{"test", 0});
  Trace t;
  s.on_step = [&](const TimeStep&, PowerFlow& pf) {
    const model::Circuit& c = pf.circuit();
    if (!c.regcontrols.items().empty()) {
      t.taps.push_back(tap_position(*c.transformers.find("reg"), 1));
      t.v_sensed.push_back(regulator_sensed_voltage(pf, 0));
    }
    if (!c.capacitors.items().empty())
      t.caps.push_back(capacitor_steps_in(c.capacitors.items()[0]));
  };
  s.interpreter().run_command("Solve", SourceLocation{"test", 0});
  return t;
}

// The steps (1-based) at which a traced value changed.
std::vector<int> change_steps(const std::vector<int>& values, int initial) {
  std::vector<int> steps;
  int before = initial;
  for (size_t k = 0; k < values.size(); ++k) {
    if (values[k] != before) steps.push_back(static_cast<int>(k) + 1);
    before = values[k];
  }
  return steps;
}

const std::vector<std::string> kSeconds45 = {
    "Set mode=daily stepsize=1s number=45 controlmode=time"};

TEST(TimeControls, ARegulatorWaitsItsDelayThenMovesOneTapEveryTapDelay) {
  // The load steps up between 10 and 10.8 s: the step at 11 s is the first out of band, so
  // the first tap comes at 11 + delay (15) = 26 s, then one every tapdelay (2 s), one tap each.
  const Trace t = run_trace("timed_regulator.dss", kSeconds45);
  ASSERT_EQ(t.taps.size(), 45u);
  const std::vector<int> changes = change_steps(t.taps, 0);
  ASSERT_GE(changes.size(), 5u);
  EXPECT_EQ(changes[0], 26);
  for (size_t k = 1; k < changes.size(); ++k) EXPECT_EQ(changes[k], changes[k - 1] + 2);
  for (size_t k = 0; k < changes.size(); ++k) {
    EXPECT_EQ(t.taps[static_cast<size_t>(changes[k] - 1)], static_cast<int>(k) + 1)
        << "one tap per action";
  }
  // Back in band the regulator stops: its last sensed voltage within vreg +- band / 2.
  EXPECT_LE(std::fabs(t.v_sensed.back() - 120.0), 1.0);
  EXPECT_GT(std::fabs(t.v_sensed[24] - 120.0), 1.0) << "still out of band before the delay";
}

TEST(TimeControls, InverseTimeShortensTheDelayByTheVoltageError) {
  // delay / min(10, 2 |vreg - v| / band), v sensed at the first step out of band (11 s).
  const Trace plain = run_trace("timed_regulator.dss", kSeconds45);
  const double v = plain.v_sensed[10];
  const double delay_s = 15.0 / std::min(10.0, 2.0 * std::fabs(120.0 - v) / 2.0);
  ASSERT_LT(delay_s, 14.0) << "the case must shorten the delay to test it";
  std::vector<std::string> cmds = {"RegControl.reg.inversetime=yes"};
  cmds.insert(cmds.end(), kSeconds45.begin(), kSeconds45.end());
  const Trace t = run_trace("timed_regulator.dss", cmds);
  const std::vector<int> changes = change_steps(t.taps, 0);
  ASSERT_FALSE(changes.empty());
  EXPECT_EQ(changes[0], static_cast<int>(std::ceil(11.0 + delay_s)));
}

TEST(TimeControls, StaticControlMovesEveryTapWithinTheStep) {
  const Trace t =
      run_trace("timed_regulator.dss", {"Set mode=daily stepsize=1s number=15 controlmode=static"});
  const std::vector<int> changes = change_steps(t.taps, 0);
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0], 11);
  EXPECT_GE(t.taps[10], 5);
}

TEST(TimeControls, EventModeMovesTheClockToEachActionAndTheNextStepStartsThere) {
  // ControlMode=Event: at the first step out of band (11 s) the regulator arms for 26 s; the
  // clock moves there, one tap, then every tapdelay (2 s) one more until back in band, all
  // within that step. The tap delay queued after the last tap still comes due (it finds
  // nothing left to do), so the step ends 2 s after the last tap, and the next step is one
  // step size after that.
  Session s;
  s.run_file(ts::dss_case_path("timed_regulator.dss"));
  // Ten taps in one step: more control iterations than the default 10.
  s.interpreter().run_command(
      "Set mode=daily stepsize=1s number=15 controlmode=event maxcontroliter=30",
      SourceLocation{"test", 0});
  std::vector<double> secs;
  std::vector<int> taps;
  s.on_step = [&](const TimeStep& step, PowerFlow& pf) {
    secs.push_back(step.time.sec);
    taps.push_back(tap_position(*pf.circuit().transformers.find("reg"), 1));
  };
  s.interpreter().run_command("Solve", SourceLocation{"test", 0});
  ASSERT_EQ(taps.size(), 15u);
  EXPECT_EQ(change_steps(taps, 0), std::vector<int>{11});
  const int n = taps[10];
  ASSERT_GE(n, 3);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(secs[static_cast<size_t>(k)], k + 1.0);
  EXPECT_DOUBLE_EQ(secs[10], 26.0 + 2.0 * n);
  EXPECT_DOUBLE_EQ(secs[11], secs[10] + 1.0);
  EXPECT_EQ(s.time_controls()->queued_actions(), 0u);
  EXPECT_EQ(s.last_series().tap_operations[0], n);
}

TEST(TimeControls, ACapacitorWaitsDelayAndDelayOffAndDeadTimeAfterOpening) {
  // Heavy load from 10 s: below ONsetting at 11 s, in at 11 + delay (5) = 16 s. Light from
  // 40 s: above OFFsetting at 41 s, out at 41 + delayoff (3) = 44 s. Heavy again from 50 s:
  // wanted in at 51 s, 7 s after the opening, so the delay is DeadTime (20) + delay (5) - 7
  // = 18 s: in at 69 s.
  const Trace t =
      run_trace("timed_capacitor.dss", {"Set mode=daily stepsize=1s number=75 controlmode=time"});
  ASSERT_EQ(t.caps.size(), 75u);
  EXPECT_EQ(change_steps(t.caps, 0), (std::vector<int>{16, 44, 69}));
}

TEST(TimeControls, TheQueueCarriesOverFromOneSolveToTheNext) {
  Session whole, split;
  whole.run_file(ts::dss_case_path("timed_regulator.dss"));
  split.run_file(ts::dss_case_path("timed_regulator.dss"));
  whole.interpreter().run_command(kSeconds45[0], SourceLocation{"test", 0});
  whole.interpreter().run_command("Solve", SourceLocation{"test", 0});
  // Armed at 11 s in the first Solve, the tap comes at 26 s in the second.
  split.interpreter().run_command("Set mode=daily stepsize=1s number=20 controlmode=time",
                                  SourceLocation{"test", 0});
  split.interpreter().run_command("Solve", SourceLocation{"test", 0});
  EXPECT_EQ(tap_position(*split.circuit().transformers.find("reg"), 1), 0);
  EXPECT_EQ(split.time_controls()->queued_actions(), 1u);
  EXPECT_EQ(split.last_series().tap_operations[0], 0) << "no tap in the first 20 s";
  split.interpreter().run_command("Solve number=25", SourceLocation{"test", 0});
  EXPECT_EQ(tap_position(*split.circuit().transformers.find("reg"), 1),
            tap_position(*whole.circuit().transformers.find("reg"), 1));
  EXPECT_EQ(split.last_series().tap_operations[0], whole.last_series().tap_operations[0]);
  EXPECT_EQ(whole.last_series().tap_operations[0],
            tap_position(*whole.circuit().transformers.find("reg"), 1))
      << "every tap counted once (the tap only rises in this case)";
  EXPECT_GE(whole.last_series().tap_operations[0], 5);
  for (int node = 0; node < whole.powerflow().network().num_nodes(); ++node) {
    EXPECT_EQ(split.powerflow().vmag_pu(node), whole.powerflow().vmag_pu(node));
  }
}

TEST(TimeControls, WhatTimeModeCannotRunIsAnErrorNamingTheControl) {
  const std::string pf =
      ts::dss_case_error("timed_capacitor.dss",
                         {"CapControl.bank.type=pf", "Set mode=daily controlmode=time", "Solve"});
  EXPECT_NE(pf.find("CapControl.bank: type PF is not supported"), std::string::npos) << pf;
}

// ---- against OpenDSS ----

void expect_matches_opendss(const std::string& script, const std::vector<std::string>& cmds,
                            int steps, const char* label, bool expect_taps,
                            bool expect_switchings) {
  const Comparison c = compare_with_opendss(script, cmds, steps);
  if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
  EXPECT_EQ(c.steps, steps) << label;
  EXPECT_LE(c.max_dv_pu, 1e-6) << label << ": worst at " << c.worst;
  EXPECT_EQ(c.tap_mismatches, 0) << label;
  EXPECT_EQ(c.capacitor_mismatches, 0) << label;
  if (expect_taps) {
    EXPECT_GT(c.tap_changes, 0) << label << ": the case moves no tap";
  }
  if (expect_switchings) {
    EXPECT_GT(c.switchings, 0) << label << ": the case switches nothing";
  }
  std::printf("%s: max |dV| %.3g pu (at %s), %d taps and %d capacitor switchings by OpenDSS\n",
              label, c.max_dv_pu, c.worst.c_str(), c.tap_changes, c.switchings);
}

const char* const kTight = "Set tolerance=1e-10 maxiterations=500";

TEST(TimeControlsOpenDSS, HandMadeRegulatorAndCapacitorMatchOpenDSSAtEveryStep) {
  expect_matches_opendss(ts::dss_case_path("timed_regulator.dss"),
                         {kTight, "Set mode=daily stepsize=1s controlmode=time"}, 45,
                         "timed_regulator, 45 x 1 s", true, false);
  expect_matches_opendss(ts::dss_case_path("timed_capacitor.dss"),
                         {kTight, "Set mode=daily stepsize=1s controlmode=time"}, 75,
                         "timed_capacitor, 75 x 1 s", false, true);
}

const char* const kDay =
    "New LoadShape.day npts=24 interval=1 mult=[0.45 0.42 0.40 0.40 0.42 0.50 0.62 0.72 0.80 "
    "0.85 0.88 0.90 0.91 0.92 0.94 0.97 1.00 1.05 1.10 1.08 1.00 0.85 0.65 0.52]";

// ControlMode=Event: the clock each step ends at (compare_with_opendss checks hour and
// seconds at every step), every node, tap and bank.
TEST(TimeControlsOpenDSS, EventModeMatchesOpenDSSAtEveryStep) {
  expect_matches_opendss(ts::dss_case_path("timed_regulator.dss"),
                         {kTight, "Set mode=daily stepsize=1s controlmode=event maxcontroliter=30"},
                         45, "timed_regulator, 45 x 1 s, event mode", true, false);
  expect_matches_opendss(ts::dss_case_path("timed_capacitor.dss"),
                         {kTight, "Set mode=daily stepsize=1s controlmode=event"}, 75,
                         "timed_capacitor, 75 x 1 s, event mode", false, true);
  const std::string feeder = ts::shared_path("feeders/34Bus/ieee34Mod2.dss");
  if (feeder.empty()) GRIDRL_SKIP_DATA_TEST("../shared/feeders/34Bus is absent in this checkout");
  expect_matches_opendss(
      feeder,
      {kDay, "BatchEdit Load..* daily=day", kTight,
       "Set mode=daily stepsize=15m number=96 controlmode=event maxcontroliter=60"},
      96, "IEEE 34 (Mod2), 96 x 15 min, event mode", true, false);
}

TEST(TimeControlsOpenDSS, Ieee13HourlyAndTwoSecondStepsMatchOpenDSS) {
  const std::string feeder = ts::shared_path("feeders/13Bus/IEEE13Nodeckt.dss");
  if (feeder.empty()) GRIDRL_SKIP_DATA_TEST("../shared/feeders/13Bus is absent in this checkout");
  expect_matches_opendss(
      feeder,
      {kDay, "BatchEdit Load..* daily=day", kTight, "Set mode=daily stepsize=1h controlmode=time"},
      24, "IEEE 13 daily, 24 x 1 h, time mode", true, false);
  // A load step at 30 s, then 2 s steps: the delay, then a tap every tapdelay.
  expect_matches_opendss(
      feeder,
      {"New LoadShape.jump npts=4 hour=[0 0.0083 0.0084 24] "
       "mult=[0.5 0.5 1.25 1.25]",
       "BatchEdit Load..* daily=jump", kTight, "Set mode=daily stepsize=2s controlmode=time"},
      90, "IEEE 13, 90 x 2 s, time mode", true, false);
}

TEST(TimeControlsOpenDSS, Ieee34WithDelayedRegulatorsMatchesOpenDSS) {
  const std::string feeder = ts::shared_path("feeders/34Bus/ieee34Mod2.dss");
  if (feeder.empty()) GRIDRL_SKIP_DATA_TEST("../shared/feeders/34Bus is absent in this checkout");
  expect_matches_opendss(feeder,
                         {kDay, "BatchEdit Load..* daily=day", kTight,
                          "Set mode=daily stepsize=15m number=96 controlmode=time"},
                         96, "IEEE 34 (Mod2), 96 x 15 min, time mode", true, false);
  expect_matches_opendss(feeder,
                         {kDay, "BatchEdit Load..* daily=day", kTight,
                          "Set mode=daily stepsize=15m number=96 controlmode=static"},
                         96, "IEEE 34 (Mod2), 96 x 15 min, static mode", false, false);
}

TEST(TimeControlsOpenDSS, Ieee123DailyInStaticAndTimeModeMatchesOpenDSS) {
  const std::string feeder = ts::shared_path("feeders/123Bus/IEEE123Master.dss");
  if (feeder.empty()) GRIDRL_SKIP_DATA_TEST("../shared/feeders/123Bus is absent in this checkout");
  expect_matches_opendss(feeder,
                         {kDay, "BatchEdit Load..* daily=day", kTight, "Solve",
                          "Set mode=daily stepsize=30m number=48 controlmode=time"},
                         48, "IEEE 123, 48 x 30 min, time mode", true, false);
  expect_matches_opendss(feeder,
                         {kDay, "BatchEdit Load..* daily=day", kTight, "Solve",
                          "Set mode=daily stepsize=30m number=48 controlmode=static"},
                         48, "IEEE 123, 48 x 30 min, static mode", false, false);
}

TEST(TimeControlsOpenDSS, Ieee37AndIowaDailyInBothControlModesMatchOpenDSS) {
  const std::string ieee37 = ts::shared_path("feeders/37Bus/ieee37.dss");
  const std::string iowa = ts::shared_path("data/iowa240/opendss/Master.dss");
  if (ieee37.empty() || iowa.empty())
    GRIDRL_SKIP_DATA_TEST("../shared's 37Bus or iowa240 is absent");
  for (const char* mode : {"static", "time"}) {
    const std::string set = std::string("Set mode=daily stepsize=1h controlmode=") + mode;
    expect_matches_opendss(ieee37, {kDay, "BatchEdit Load..* daily=day", kTight, "Solve", set}, 24,
                           (std::string("IEEE 37 daily, 24 x 1 h, ") + mode).c_str(), false, false);
    // Iowa's loads are its hour-1 data; at 3x them the substation regulators act.
    expect_matches_opendss(
        iowa, {kDay, "BatchEdit Load..* daily=day", kTight, "Set loadmult=3", "Solve", set}, 24,
        (std::string("Iowa 240 daily at LoadMult 3, 24 x 1 h, ") + mode).c_str(), true, false);
  }
}

TEST(TimeControlsOpenDSS, EuropeanLvDayOfMinutesMatchesOpenDSS) {
  const std::string feeder = ts::shared_path("feeders/LVTestCase/Master.dss");
  if (feeder.empty())
    GRIDRL_SKIP_DATA_TEST("../shared/feeders/LVTestCase is absent in this checkout");
  // The case's own commented-out study: its 55 loads follow 1-minute yearly shapes (useactual).
  // Every 5th minute of the day (the shapes are held between their points).
  expect_matches_opendss(feeder, {kTight, "Set mode=yearly number=288 stepsize=5m"}, 288,
                         "European LV, 288 x 5 min, yearly shapes", false, false);
}

TEST(TimeControlsOpenDSS, Ieee8500RegulatorsAndVoltOverrideCapacitorsMatchOpenDSSOverADay) {
  const std::string feeder = ts::shared_path("feeders/8500-Node/Master.dss");
  if (feeder.empty())
    GRIDRL_SKIP_DATA_TEST("../shared/feeders/8500-Node is absent in this checkout");
  // The master file does not solve: a static snapshot first settles taps and banks, then a
  // day in time mode with the kvar controls' voltage override and four regulators.
  expect_matches_opendss(feeder,
                         {kDay, "BatchEdit Load..* daily=day", kTight, "Solve",
                          "Set mode=daily stepsize=1h controlmode=time"},
                         24, "IEEE 8500-Node daily, 24 x 1 h, time mode", true, true);
  // Static control at every step: the same banks with their voltage override.
  expect_matches_opendss(feeder,
                         {kDay, "BatchEdit Load..* daily=day", kTight, "Solve",
                          "Set mode=daily stepsize=1h controlmode=static maxcontroliter=60"},
                         24, "IEEE 8500-Node daily, 24 x 1 h, static", true, true);
}

}  // namespace
}  // namespace gridrl::powerflow
