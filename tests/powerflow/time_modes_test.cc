// Daily, yearly and duty solutions (powerflow/time_modes.h): the shape lookup on its own
// numbers, the load power of every step on hand-made cases (tests/dss_cases/daily_shape.dss,
// held_shape.dss), snapshots unchanged, bad input, and every node's voltage and every tap at
// every step against OpenDSS itself (dss-python, run by tests/opendss/timeseries_reference.py;
// skipped, saying why, when it is not importable or ../shared is absent).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "../session_support.h"
#include "../test_support.h"
#include "common/error.h"
#include "powerflow/opendss_series.h"
#include "session/session.h"

namespace gridrl::powerflow {
namespace {

namespace ts = test_support;
using session::Session;

model::LoadShape shape(std::vector<double> mult, double interval_h, std::vector<double> hours = {},
                       std::vector<double> qmult = {}) {
  model::LoadShape s;
  s.name = "s";
  s.mult = std::move(mult);
  s.interval_h = interval_h;
  s.hours = std::move(hours);
  s.qmult = std::move(qmult);
  return s;
}

TEST(ShapeLookup, AFixedIntervalShapeHoldsTheNearestPointRoundingHalvesToEvenAndWraps) {
  const model::LoadShape s = shape({0.6, 1.0, 0.8}, 1.0);
  // round(h): 0.5 -> 0 (the last point), 1.5 -> 2, 2.5 -> 2, 3.5 -> 4 -> point 1.
  const double hours[] = {0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.5, 2.75, 3.0, 3.5, 4.0, 6.0, 7.0};
  const double want[] = {0.8, 0.8, 0.8, 0.6, 0.6, 1.0, 1.0, 0.8, 0.8, 0.6, 0.6, 0.8, 0.6};
  for (size_t k = 0; k < std::size(hours); ++k) {
    EXPECT_EQ(model::shape_factor_at(s, hours[k]).p, want[k]) << "hour " << hours[k];
    EXPECT_EQ(model::shape_factor_at(s, hours[k]).q, want[k]) << "Q follows P without qmult";
  }
}

TEST(ShapeLookup, AVariableIntervalShapeInterpolatesBetweenPointsAndWrapsOnItsLastHour) {
  const model::LoadShape s = shape({0.5, 1.0, 0.8, 0.2}, 0.0, {0, 2, 4, 6}, {0.4, 0.6, 1.0, 0.0});
  EXPECT_DOUBLE_EQ(model::shape_factor_at(s, 1.0).p, 0.75);
  EXPECT_DOUBLE_EQ(model::shape_factor_at(s, 1.0).q, 0.5);
  EXPECT_EQ(model::shape_factor_at(s, 4.000001).p, 0.8) << "within 1e-5 h of a point";
  EXPECT_DOUBLE_EQ(model::shape_factor_at(s, 5.0).p, 0.5);
  EXPECT_EQ(model::shape_factor_at(s, 6.0).p, 0.2);
  EXPECT_DOUBLE_EQ(model::shape_factor_at(s, 7.0).p, 0.75) << "7 h wraps to 1 h";
}

TEST(ShapeLookup, NormalizeDividesByTheLargestMagnitudeOrByPbase) {
  model::LoadShape s = shape({2, -4, 1}, 1, {}, {0.5, 0.25, 0});
  s.use_actual = true;
  model::normalize_shape(&s);
  EXPECT_EQ(s.mult, (std::vector<double>{0.5, -1, 0.25}));
  EXPECT_EQ(s.qmult, (std::vector<double>{1, 0.5, 0}));
  EXPECT_FALSE(s.use_actual);
  model::LoadShape b = shape({2, 4, 1}, 1);
  b.pbase = 8;
  b.npts = 2;  // only the points in use
  model::normalize_shape(&b);
  EXPECT_EQ(b.mult, (std::vector<double>{0.25, 0.5, 1}));
  model::LoadShape zeros = shape({0, 0}, 1);
  model::normalize_shape(&zeros);
  EXPECT_EQ(zeros.mult, (std::vector<double>{0, 0}));
}

TEST(ShapeLookup, NptsBelowTheValuesUsesTheFirstNptsAndUseActualQIsZeroWithoutQmult) {
  model::LoadShape s = shape({1, 2, 3, 4}, 1.0);
  s.npts = 2;
  EXPECT_EQ(model::shape_factor_at(s, 3.0).p, 1.0) << "point 3 of 2 wraps to point 1";
  s.use_actual = true;
  EXPECT_EQ(model::shape_factor_at(s, 2.0).q, 0.0);
}

struct StepPower {
  double p_kw, q_kvar;
};

// Solves a case in the given mode commands and returns each step's power of every load.
std::vector<std::vector<StepPower>> load_powers(const std::string& file,
                                                const std::vector<std::string>& cmds) {
  std::unique_ptr<Session> s = ts::run_dss_case(file, cmds);
  std::vector<std::vector<StepPower>> rows;
  s->on_step = [&rows](const TimeStep&, PowerFlow& pf) {
    rows.emplace_back();
    for (int k = 0; k < pf.num_injections(); ++k) {
      rows.back().push_back({pf.injection_p_kw(k), pf.injection_q_kvar(k)});
    }
  };
  s->interpreter().run_command("Solve", SourceLocation{"test", 1});
  return rows;
}

TEST(TimeModes, AVariableIntervalDailyShapeGivesTheLoadTheInterpolatedPowerAtEveryStep) {
  const auto rows =
      load_powers("daily_shape.dss", {"Set mode=daily stepsize=30m number=14 tolerance=1e-10"});
  // Hours 0.5, 1, ..., 7: mult and qmult of [0 2 4 6] h interpolated, 6.5 and 7 wrap to 0.5, 1.
  const double p[] = {.625, .75, .875, 1.0, .95, .9, .85, .8, .65, .5, .35, .2, .625, .75};
  const double q[] = {.45, .5, .55, .6, .7, .8, .9, 1.0, .75, .5, .25, 0, .45, .5};
  ASSERT_EQ(rows.size(), std::size(p));
  for (size_t k = 0; k < rows.size(); ++k) {
    EXPECT_NEAR(rows[k][0].p_kw, 1200 * p[k], 1e-9) << "step " << k + 1;
    EXPECT_NEAR(rows[k][0].q_kvar, 600 * q[k], 1e-9) << "step " << k + 1;
  }
}

TEST(TimeModes, AFixedIntervalShapeIsHeldBetweenPointsAndUseActualGivesKwAndKvar) {
  const auto rows = load_powers(
      "held_shape.dss", {"Set mode=daily stepsize=0.25h number=16 loadmult=0.5 tolerance=1e-10"});
  // Hours 0.25 ... 4: point round(h) (halves to even), 0 = the last point, 4 wraps to 1.
  const int point[] = {3, 3, 1, 1, 1, 2, 2, 2, 2, 2, 3, 3, 3, 1, 1, 1};
  const double mult[] = {0.6, 1.0, 0.8};
  // useactual: kW = mult, kvar = qmult, or kW tan(acos 0.8) where qmult is 0 (point 2).
  const double act_p[] = {300, 500, 400}, act_q[] = {100, 375, 150};
  ASSERT_EQ(rows.size(), std::size(point));
  for (size_t k = 0; k < rows.size(); ++k) {
    const int i = point[k] - 1;
    EXPECT_NEAR(rows[k][0].p_kw, 1200 * 0.5 * mult[i], 1e-9) << "step " << k + 1;
    EXPECT_NEAR(rows[k][0].q_kvar, 600 * 0.5 * mult[i], 1e-9) << "step " << k + 1;
    EXPECT_NEAR(rows[k][1].p_kw, act_p[i], 1e-9) << "useactual: no LoadMult, step " << k + 1;
    EXPECT_NEAR(rows[k][1].q_kvar, act_q[i], 1e-9) << "step " << k + 1;
  }
}

TEST(TimeModes, TheClockAdvancesBeforeEachStepAndContinuesOverTheNextSolve) {
  std::unique_ptr<Session> s =
      ts::run_dss_case("held_shape.dss", {"Set mode=daily stepsize=1500 number=3"});
  std::vector<std::pair<int, double>> clock;
  s->on_step = [&clock](const TimeStep& t, PowerFlow&) {
    clock.emplace_back(t.time.hour, t.time.sec);
  };
  s->interpreter().run_command("Solve", SourceLocation{"test", 1});
  s->interpreter().run_command("Solve number=1", SourceLocation{"test", 2});
  const std::vector<std::pair<int, double>> want = {{0, 1500}, {0, 3000}, {1, 900}, {1, 2400}};
  EXPECT_EQ(clock, want);
  s->interpreter().run_command("Set mode=yearly", SourceLocation{"test", 3});
  EXPECT_EQ(s->circuit().settings.number, 8760);
  EXPECT_EQ(s->circuit().settings.time.hour, 0) << "Set Mode restarts the clock";
  s->interpreter().run_command("Set time=[2.5 60]", SourceLocation{"test", 4});
  EXPECT_EQ(s->circuit().settings.time.hour, 2) << "2.5 rounds to even";
  EXPECT_EQ(s->circuit().settings.time.sec, 60);
}

TEST(TimeModes, ASnapshotAfterADailyRunDrawsTheSnapshotPowersExactly) {
  std::unique_ptr<Session> fresh = ts::run_dss_case("held_shape.dss", {});
  (void)fresh->solve();
  std::unique_ptr<Session> s =
      ts::run_dss_case("held_shape.dss", {"Set mode=daily number=5", "Solve", "Set mode=snapshot"});
  s->interpreter().run_command("Solve", SourceLocation{"test", 1});
  PowerFlow& a = fresh->powerflow();
  PowerFlow& b = s->powerflow();
  for (int k = 0; k < a.num_injections(); ++k) {
    EXPECT_EQ(a.injection_p_kw(k), b.injection_p_kw(k));
    EXPECT_EQ(a.injection_q_kvar(k), b.injection_q_kvar(k));
  }
  // The same fixed point reached from another start: equal to the tolerance (1e-4 pu).
  ASSERT_EQ(a.network().num_nodes(), b.network().num_nodes());
  for (int n = 0; n < a.network().num_nodes(); ++n) EXPECT_NEAR(a.vmag_pu(n), b.vmag_pu(n), 2e-4);
}

TEST(TimeModes, BadInputIsAnErrorNamingTheFileAndLine) {
  EXPECT_NE(
      ts::dss_case_error("held_shape.dss", {"Set stepsize=-1h"}).find("x.dss:100: StepSize=-1h"),
      std::string::npos);
  EXPECT_NE(
      ts::dss_case_error("held_shape.dss", {"Set stepsize=5x"}).find("unit must be h, m or s"),
      std::string::npos);
  for (const char* mode : {"dynamic", "harmonic", "M1", "faultstudy", "direct"}) {
    const std::string e = ts::dss_case_error("held_shape.dss", {std::string("Set mode=") + mode});
    EXPECT_NE(e.find("x.dss:100: Mode="), std::string::npos) << e;
    EXPECT_NE(e.find("not supported"), std::string::npos) << e;
  }
  EXPECT_NE(ts::dss_case_error("held_shape.dss", {"Solve mode=harmonic"}).find("x.dss:100"),
            std::string::npos);
  // npts above the values: refused where the shape was defined.
  const std::string few =
      ts::dss_case_error("held_shape.dss", {"New LoadShape.few npts=5 interval=1 mult=[1 2 3]",
                                            "Load.pq.daily=few", "Set mode=daily", "Solve"});
  EXPECT_NE(few.find("x.dss:100"), std::string::npos) << few;
  EXPECT_NE(few.find("npts=5 but mult has only 3 values"), std::string::npos) << few;
  const std::string csv = ts::dss_case_error(
      "held_shape.dss", {"New LoadShape.f npts=3 interval=1 mult=(file=no_such.csv)"});
  EXPECT_NE(csv.find("x.dss:100"), std::string::npos) << csv;
  EXPECT_NE(csv.find("no_such.csv"), std::string::npos) << csv;
  const std::string csvfile = ts::dss_case_error(
      "held_shape.dss", {"New LoadShape.f npts=3 interval=1 csvfile=no_such.csv"});
  EXPECT_NE(csvfile.find("x.dss:100"), std::string::npos) << csvfile;
  // Duty turns time control on, as OpenDSS.
  EXPECT_EQ(ts::dss_case_error("held_shape.dss", {"Set mode=duty number=2", "Solve"}), "");
  EXPECT_EQ(
      ts::dss_case_error("held_shape.dss", {"Set mode=duty number=2 controlmode=static", "Solve"}),
      "");
  const std::string multirate = ts::dss_case_error("held_shape.dss", {"Set controlmode=multirate"});
  EXPECT_NE(multirate.find("x.dss:100"), std::string::npos) << multirate;
  EXPECT_NE(multirate.find("unknown ControlMode 'multirate'"), std::string::npos) << multirate;
  // A PVSystem's shape must exist when it is named (as in OpenDSS); pv_time_test.cc has more.
  const std::string pv = ts::dss_case_error(
      "held_shape.dss", {"New PVSystem.pv phases=3 bus1=load kv=12.47 pmpp=100 daily=nosuch"});
  EXPECT_NE(pv.find("x.dss:100"), std::string::npos) << pv;
  EXPECT_NE(pv.find("LoadShape.nosuch is not defined"), std::string::npos) << pv;
}

// ---- against OpenDSS ----

using opendss_series::compare_with_opendss;
using opendss_series::Comparison;

const char* const kDay =
    "New LoadShape.day npts=24 interval=1 mult=[0.45 0.42 0.40 0.40 0.42 0.50 0.62 0.72 0.80 "
    "0.85 0.88 0.90 0.91 0.92 0.94 0.97 1.00 1.05 1.10 1.08 1.00 0.85 0.65 0.52]";

TEST(TimeModesOpenDSS, Ieee13DailyHourlyStaticControlsMatchOpenDSSAtEveryStep) {
  const std::string feeder = ts::shared_path("feeders/13Bus/IEEE13Nodeckt.dss");
  if (feeder.empty()) GRIDRL_SKIP_DATA_TEST("../shared/feeders/13Bus is absent in this checkout");
  const Comparison c = compare_with_opendss(
      feeder,
      {kDay, "BatchEdit Load..* daily=day", "Set tolerance=1e-10 maxiterations=500",
       "Set mode=daily stepsize=1h", "Set controlmode=static"},
      24);
  if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
  EXPECT_EQ(c.steps, 24);
  EXPECT_LE(c.max_dv_pu, 1e-6) << "worst at " << c.worst;
  EXPECT_EQ(c.tap_mismatches, 0);
  std::printf("IEEE 13 daily, 24 h: max |dV| %.3g pu (at %s), %d tap mismatches\n", c.max_dv_pu,
              c.worst.c_str(), c.tap_mismatches);
}

TEST(TimeModesOpenDSS, HandMadeShapesMatchOpenDSSAtEveryStep) {
  struct Case {
    const char* file;
    std::vector<std::string> cmds;
    int steps;
  };
  const Case cases[] = {
      {"daily_shape.dss",
       {"Set tolerance=1e-10 maxiterations=500", "Set mode=daily stepsize=30m"},
       14},
      {"held_shape.dss",
       {"Set tolerance=1e-10 maxiterations=500 loadmult=0.5", "Set mode=daily stepsize=0.25h"},
       16},
      {"held_shape.dss",
       {"Set tolerance=1e-10 maxiterations=500", "Set mode=yearly stepsize=2h hour=5"},
       10},
      {"held_shape.dss",
       {"Set tolerance=1e-10 maxiterations=500",
        "New LoadShape.norm npts=3 interval=1 mult=[2 4 1] qmult=[1 3 2] action=normalize",
        "Load.pq.daily=norm", "Set mode=daily stepsize=1h"},
       6},
      {"held_shape.dss",
       {"Set tolerance=1e-10 maxiterations=500", "Load.pq.duty=actual",
        "Set mode=duty stepsize=600 controlmode=static"},
       12},
  };
  for (const Case& k : cases) {
    const Comparison c = compare_with_opendss(ts::dss_case_path(k.file), k.cmds, k.steps);
    if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
    EXPECT_EQ(c.steps, k.steps) << k.file;
    EXPECT_LE(c.max_dv_pu, 1e-6) << k.file << ": worst at " << c.worst;
  }
}

}  // namespace
}  // namespace gridrl::powerflow
