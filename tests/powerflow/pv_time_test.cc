// PVSystems in time (model/pv_output.h, powerflow/time_modes.h): the output of every step on
// hand-made cases worked out by hand (tests/dss_cases/pv_*.dss), the inverter state carried
// between steps, edits and solves, bad input, and every node at every step (and snapshot)
// against OpenDSS itself (dss-python via tests/opendss/timeseries_reference.py; skipped,
// saying why, when it is not importable or ../shared is absent).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "../session_support.h"
#include "../test_support.h"
#include "common/error.h"
#include "opendss_series.h"
#include "session/session.h"

namespace gridrl::powerflow {
namespace {

namespace ts = test_support;
using opendss_series::compare_snapshots_with_opendss;
using opendss_series::compare_with_opendss;
using opendss_series::Comparison;
using session::Session;

struct PvPower {
  double p_kw, q_kvar;  // generated
};

// Each step's output of every PVSystem (in circuit order) of a time-mode Solve.
std::vector<std::vector<PvPower>> pv_powers(Session* s) {
  std::vector<std::vector<PvPower>> rows;
  s->on_step = [&rows](const TimeStep&, PowerFlow& pf) {
    rows.emplace_back();
    for (size_t i = 0; i < pf.circuit().pvsystems.size(); ++i) {
      const int k = pf.pv_injection(i);
      rows.back().push_back({-pf.injection_p_kw(k), -pf.injection_q_kvar(k)});
    }
  };
  s->interpreter().run_command("Solve", SourceLocation{"test", 1});
  return rows;
}

const double kSun[] = {0,   0,    0,    0,   0,   0.05, 0.15, 0.3,  0.5, 0.7, 0.85, 0.95,
                       1.0, 0.95, 0.85, 0.7, 0.5, 0.3,  0.15, 0.05, 0,   0,   0,    0};

TEST(PvTimeModes, DailyIrradianceWithCutInAndCutOutCarriedFromStepToStep) {
  std::unique_ptr<Session> s =
      ts::run_dss_case("pv_daily.dss", {"Set mode=daily stepsize=1h number=24 tolerance=1e-10"});
  const auto rows = pv_powers(s.get());
  ASSERT_EQ(rows.size(), 24u);
  // pv3: 0.98 x sun x 500 kW, on at and above 120 kW (20% of 600 kVA), off below it.
  // pv1: sun x 100 kW, on from 30 kW (25% of 120) in the morning, off below 6 kW (5%).
  const bool pv1_on[] = {0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0};
  const double tan_pf = std::sqrt(1 / (0.95 * 0.95) - 1);
  for (size_t k = 0; k < rows.size(); ++k) {
    const double panel3 = 0.98 * kSun[k] * 500;  // hour k+1: point k+1
    const double p3 = panel3 >= 120 ? panel3 : 0;
    EXPECT_NEAR(rows[k][0].p_kw, p3, 1e-9) << "hour " << k + 1;
    EXPECT_NEAR(rows[k][0].q_kvar, p3 * tan_pf, 1e-9) << "hour " << k + 1;
    EXPECT_NEAR(rows[k][1].p_kw, pv1_on[k] ? kSun[k] * 100 : 0, 1e-9) << "hour " << k + 1;
    EXPECT_EQ(rows[k][1].q_kvar, 0) << "hour " << k + 1;
  }
  EXPECT_FALSE(s->circuit().pvsystems.find("pv1")->inverter_on) << "off at midnight";
}

TEST(PvTimeModes, TemperatureCurveEfficiencyCurveAndPmppCapAtEveryHalfHour) {
  std::unique_ptr<Session> s = ts::run_dss_case(
      "pv_temperature.dss", {"Set mode=daily stepsize=30m number=48 tolerance=1e-10"});
  const auto rows = pv_powers(s.get());
  ASSERT_EQ(rows.size(), 48u);
  // Hour 10.5 (step 21): sun between 9 h (0.6) and 12 h (1.0): 0.6 + 0.4 x 1.5/3 = 0.8;
  // temps between 8 h (20) and 12 h (45): 20 + 25 x 2.5/4 = 35.625 C, P-T factor
  // 1.0 - 0.2 x 10.625/50 = 0.9575: panel 0.8 x 500 x 0.9575 = 383 kW; efficiency at
  // 383/500 = 0.766: 0.93 + 0.04 x 0.366/0.6; kW = 383 x that, under the 450 kW cap.
  const double panel = 0.8 * 500 * (1.0 - 0.2 * 10.625 / 50);
  EXPECT_NEAR(rows[20][0].p_kw, panel * (0.93 + 0.04 * (panel / 500 - 0.4) / 0.6), 1e-9);
  // Hour 12 (step 24): sun 1.0, 45 C: factor 1.0 - 0.2 x 20/50 = 0.92, panel 460 kW;
  // efficiency at 0.92: 0.93 + 0.04 x 0.52/0.6.
  const double panel12 = 500 * (1.0 + (45.0 - 25) / 50 * (0.8 - 1.0));
  EXPECT_NEAR(rows[23][0].p_kw, panel12 * (0.93 + (panel12 / 500 - 0.4) / 0.6 * 0.04), 1e-9);
  // pvf, fixed TShape of 4 h: hour 12 holds point round(3) = 3 (40 C, factor 0.94):
  // 1.05 x 280 x 0.94 kW at pf -0.97.
  const double pvf_kw = 1.05 * 280 * (1.0 + (40.0 - 25) / 50 * (0.8 - 1.0));
  EXPECT_NEAR(rows[23][1].p_kw, pvf_kw, 1e-9);
  EXPECT_NEAR(rows[23][1].q_kvar, -pvf_kw * std::sqrt(1 / (0.97 * 0.97) - 1), 1e-9);
  // Hour 0.5 (step 1): no sun; the inverter is off.
  EXPECT_EQ(rows[0][0].p_kw, 0);
}

TEST(PvTimeModes, PmppCapsTheAcPowerWhenTheShapeIsAboveOne) {
  // 1.2 x 500 kW panel at 25 C, 0.9833 efficiency at 1.2 (the last two points' line), 590 kW
  // capped at 90% of Pmpp: 450 kW.
  std::unique_ptr<Session> s = ts::run_dss_case(
      "pv_temperature.dss", {"New LoadShape.bright npts=1 mult=[1.2]", "PVSystem.pvt.daily=bright",
                             "PVSystem.pvt.Tdaily=none temperature=25",
                             "Set mode=daily stepsize=1h number=2 tolerance=1e-10"});
  const auto rows = pv_powers(s.get());
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_NEAR(rows[1][0].p_kw, 450, 1e-9);
}

TEST(PvTimeModes, CutInAboveCutOutIsOffOnTheWayUpAndOnOnTheWayDown) {
  std::unique_ptr<Session> s =
      ts::run_dss_case("pv_cutin.dss", {"Set mode=daily stepsize=0.25h number=12 tolerance=1e-10"});
  const auto rows = pv_powers(s.get());
  ASSERT_EQ(rows.size(), 12u);
  // Step k at hour k/4 holds point k of the ramp (of 400 kW). Cut-in 140 kW, cut-out 60 kW:
  // off from step 1 (0 kW) and at 40, 80, 120 kW going up; on at 160, 200, 160, 120, 80 kW;
  // off at 40 kW (below 60), 20 kW and 0.
  const double ramp[] = {0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.4, 0.3, 0.2, 0.1, 0.05, 0};
  const bool on[] = {0, 0, 0, 0, 1, 1, 1, 1, 1, 0, 0, 0};
  for (size_t k = 0; k < rows.size(); ++k) {
    const double p = on[k] ? ramp[k] * 400 : 0;
    EXPECT_NEAR(rows[k][0].p_kw, p, 1e-9) << "pvp step " << k + 1;
    EXPECT_NEAR(rows[k][1].p_kw, p, 1e-9) << "pvk step " << k + 1;
    EXPECT_NEAR(rows[k][1].q_kvar, -60, 1e-9)
        << "pvk: kvar given, delivered while off, step " << k + 1;
    EXPECT_NEAR(rows[k][2].q_kvar, on[k] ? 80 : 0, 1e-9)
        << "pvv: varFollowInverter, step " << k + 1;
  }
}

TEST(PvTimeModes, TheKvaLimitFollowsWattOrPfPriority) {
  std::unique_ptr<Session> s =
      ts::run_dss_case("pv_kva.dss", {"Set mode=daily stepsize=1h number=6 tolerance=1e-10"});
  const auto rows = pv_powers(s.get());
  ASSERT_EQ(rows.size(), 6u);
  // Hour 4: full sun, 500 kW at pf 0.9 asks 242.16 kvar: 555.6 kVA of 400.
  const double q = 500 * std::sqrt(1 / 0.81 - 1);
  EXPECT_NEAR(rows[3][0].p_kw, std::sqrt(400 * 400 - q * q), 1e-9) << "default: kvar kept";
  EXPECT_NEAR(rows[3][0].q_kvar, q, 1e-9);
  EXPECT_NEAR(rows[3][1].p_kw, 400, 1e-9) << "wattPriority";
  EXPECT_EQ(rows[3][1].q_kvar, 0);
  EXPECT_NEAR(rows[3][2].p_kw, 360, 1e-9) << "PFpriority";
  EXPECT_NEAR(rows[3][2].q_kvar, 400 * std::sqrt(1 - 0.81), 1e-9);
  // pvq: kvar=200 limited to 150 at 250 kW (hour 2): kW 150 x 250/200 = 187.5.
  EXPECT_NEAR(rows[1][3].p_kw, 187.5, 1e-9);
  EXPECT_NEAR(rows[1][3].q_kvar, 150, 1e-9);
  // Hour 1: no sun, every inverter off; pvq still gives its 150 kvar.
  EXPECT_EQ(rows[0][0].p_kw, 0);
  EXPECT_NEAR(rows[0][3].q_kvar, 150, 1e-9);
}

TEST(PvTimeModes, EditsAndSnapshotSolvesMoveTheInverterStateToo) {
  // pvp: 400 kVA, cut-in 140 kW, cut-out 60 kW, daily=ramp; snapshot irradiance 1 (400 kW).
  std::unique_ptr<Session> s = ts::run_dss_case("pv_cutin.dss", {"PVSystem.pvp.irradiance=0.1"});
  const model::PVSystem& pvp = *s->circuit().pvsystems.find("pvp");
  EXPECT_FALSE(pvp.inverter_on) << "40 kW after the edit: off";
  s->interpreter().run_command("PVSystem.pvp.irradiance=0.25", SourceLocation{"x", 1});
  EXPECT_FALSE(pvp.inverter_on) << "100 kW: below the cut-in, still off";
  (void)s->solve();
  PowerFlow& pf = s->powerflow();
  EXPECT_EQ(pf.injection_p_kw(pf.pv_injection(0)), 0);
  s->interpreter().run_command("PVSystem.pvp.irradiance=0.5", SourceLocation{"x", 2});
  EXPECT_TRUE(pvp.inverter_on) << "200 kW: on";
  s->interpreter().run_command("PVSystem.pvp.irradiance=0.25", SourceLocation{"x", 3});
  (void)s->solve();
  EXPECT_NEAR(-s->powerflow().injection_p_kw(s->powerflow().pv_injection(0)), 100, 1e-9)
      << "100 kW: above the cut-out, still on";
}

TEST(PvTimeModes, ASnapshotNowCutsOutAtCutOutAndCapsAtPmpp) {
  // Before PV output followed OpenDSS's ComputeInverterPower, a snapshot cut off below %cutin
  // (a fresh inverter is on and goes off only below %cutout) and did not cap kW at Pmpp.
  std::unique_ptr<Session> s =
      ts::run_dss_case("pv_cutin.dss", {"PVSystem.pvp.irradiance=0.25",
                                        "New PVSystem.big phases=3 bus1=pv "
                                        "kV=12.47 kVA=600 Pmpp=500 irradiance=1.2"});
  (void)s->solve();
  PowerFlow& pf = s->powerflow();
  EXPECT_NEAR(-pf.injection_p_kw(pf.pv_injection(0)), 100, 1e-9) << "between cut-out and cut-in";
  EXPECT_NEAR(-pf.injection_p_kw(pf.pv_injection(3)), 500, 1e-9);
}

void expect_error(const std::string& error, const std::string& where, const std::string& what) {
  EXPECT_NE(error.find(where), std::string::npos) << error;
  EXPECT_NE(error.find(what), std::string::npos) << error;
}

const char* const kPv = "New PVSystem.x phases=3 bus1=pv kV=12.47 kVA=100 Pmpp=100 ";

TEST(PvTimeModes, BadInputIsAnErrorNamingTheFileAndLine) {
  const std::string f = "pv_cutin.dss";
  expect_error(ts::dss_case_error(f, {std::string(kPv) + "EffCurve=nosuch"}), "x.dss:100",
               "XYCurve.nosuch is not defined");
  expect_error(ts::dss_case_error(f, {std::string(kPv) + "P-TCurve=nosuch"}), "x.dss:100",
               "XYCurve.nosuch is not defined");
  expect_error(ts::dss_case_error(f, {std::string(kPv) + "Tdaily=nosuch"}), "x.dss:100",
               "TShape.nosuch is not defined");
  expect_error(ts::dss_case_error(f, {std::string(kPv) + "yearly=nosuch"}), "x.dss:100",
               "LoadShape.nosuch is not defined");
  // A curve with fewer points than npts: refused where the curve was defined.
  expect_error(ts::dss_case_error(f, {"New XYCurve.few npts=5 xarray=[0 1 2] yarray=[1 2 3]",
                                      std::string(kPv) + "EffCurve=few"}),
               "x.dss:100", "npts=5 but xarray has only 3 values");
  expect_error(ts::dss_case_error(f, {"New XYCurve.few npts=2 xarray=[0 1] yarray=[1]",
                                      std::string(kPv) + "P-TCurve=few"}),
               "x.dss:100", "npts=2 but yarray has only 1 values");
  expect_error(ts::dss_case_error(f, {"New TShape.few npts=4 temp=[1 2 3]",
                                      std::string(kPv) + "Tdaily=few", "Set mode=daily", "Solve"}),
               "x.dss:100", "npts=4 but temp has only 3 values");
  expect_error(ts::dss_case_error(f, {"New TShape.t npts=2 interval=0 temp=[1 2]",
                                      std::string(kPv) + "Tdaily=t", "Set mode=daily", "Solve"}),
               "x.dss:100", "no hour= values");
  expect_error(ts::dss_case_error(f, {"New XYCurve.c csvfile=pv_curves/efficiency.csv"}),
               "x.dss:100", "give npts before csvfile");
  expect_error(ts::dss_case_error(f, {"New XYCurve.c npts=9 csvfile=" +
                                      ts::dss_case_path("pv_curves/efficiency.csv")}),
               "x.dss:100", "has only 4 lines");
  expect_error(ts::dss_case_error(f, {"New XYCurve.c points=[0 1 2]"}), "x.dss:100", "x y pairs");
  expect_error(ts::dss_case_error(f, {std::string(kPv) + "balanced=yes"}), "x.dss:100",
               "not supported");
  expect_error(ts::dss_case_error(f, {std::string(kPv) + "limitcurrent=yes"}), "x.dss:100",
               "not supported");
  // %cutin below %cutout with the panel between them: OpenDSS's state flips at every
  // evaluation. The edit is taken (one evaluation, as OpenDSS's); the solve is refused.
  expect_error(
      ts::dss_case_error(f, {std::string(kPv) + "irradiance=0.2 %cutin=10 %cutout=30", "Solve"}),
      "x.dss:100", "give %cutin >= %cutout");
}

TEST(PvTimeModes, XyCurvePointsAndCsvFileGiveTheSameCurveAsArrays) {
  std::unique_ptr<Session> s = ts::run_dss_case(
      "pv_temperature.dss", {"New XYCurve.pts points=[0.1 0.88 0.3 0.92 0.6 0.95 1 0.96]"});
  const model::XYCurve& csv = *s->circuit().xycurves.find("effcsv");
  const model::XYCurve& pts = *s->circuit().xycurves.find("pts");
  EXPECT_EQ(csv.x, pts.x);
  EXPECT_EQ(csv.y, pts.y);
  EXPECT_EQ(pts.npts, 4);
  const model::TShape& t = *s->circuit().tshapes.find("tempcsv");
  EXPECT_EQ(t.hours, (std::vector<double>{6, 12, 18, 24}));
  EXPECT_EQ(t.temp, (std::vector<double>{12, 38, 25, 10}));
}

// ---- against OpenDSS ----

const char* const kTight = "Set tolerance=1e-10 maxiterations=500";

struct Case {
  const char* file;
  std::vector<std::string> cmds;
  int steps;
};

void expect_matches_opendss(const Case& k, bool snapshot = false) {
  const Comparison c =
      snapshot ? compare_snapshots_with_opendss(ts::dss_case_path(k.file), k.cmds, k.steps)
               : compare_with_opendss(ts::dss_case_path(k.file), k.cmds, k.steps);
  if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
  EXPECT_EQ(c.steps, k.steps) << k.file;
  EXPECT_LE(c.max_dv_pu, 1e-6) << k.file << ": worst at " << c.worst;
  std::printf("%s (%s, %d steps): max |dV| %.3g pu (at %s)\n", k.file, k.cmds.back().c_str(),
              k.steps, c.max_dv_pu, c.worst.c_str());
}

TEST(PvTimeModesOpenDSS, DailyIrradianceShapeMatchesOpenDSSAtEveryStep) {
  expect_matches_opendss({"pv_daily.dss", {kTight, "Set mode=daily stepsize=1h"}, 24});
}

TEST(PvTimeModesOpenDSS, YearlyAndDutyWithDutyStartMatchOpenDSSAtEveryStep) {
  expect_matches_opendss({"pv_daily.dss", {kTight, "Set mode=yearly stepsize=1h hour=20"}, 30});
  expect_matches_opendss(
      {"pv_daily.dss",
       {kTight, "New LoadShape.fast npts=8 interval=0.5 mult=[0 0.3 0.6 1 0.8 0.5 0.2 0]",
        "PVSystem.pv3.duty=fast", "PVSystem.pv3.dutystart=1.5",
        "Set mode=duty stepsize=900 controlmode=static"},
       20});
}

TEST(PvTimeModesOpenDSS, TemperatureAndEfficiencyCurvesMatchOpenDSSAtEveryStep) {
  expect_matches_opendss({"pv_temperature.dss", {kTight, "Set mode=daily stepsize=30m"}, 48});
  expect_matches_opendss({"pv_temperature.dss",
                          {kTight, "PVSystem.pvt.Tyearly=hourly", "PVSystem.pvt.yearly=sun",
                           "PVSystem.pvt.dutystart=3", "Set mode=yearly stepsize=1h"},
                          30});
}

TEST(PvTimeModesOpenDSS, CutInAndCutOutMatchOpenDSSAtEveryStep) {
  expect_matches_opendss({"pv_cutin.dss", {kTight, "Set mode=daily stepsize=0.25h"}, 30});
}

TEST(PvTimeModesOpenDSS, KvaLimitedInvertersMatchOpenDSSAtEveryStep) {
  expect_matches_opendss({"pv_kva.dss", {kTight, "Set mode=daily stepsize=1h"}, 12});
}

TEST(PvTimeModesOpenDSS, SnapshotsMatchOpenDSS) {
  // P-T curve at Temperature, efficiency, %Pmpp, irradiance above 1; kVA priorities at full
  // sun; the hysteresis band after edits (pvp off, then 100 kW: stays off; pvk fresh: on).
  expect_matches_opendss({"pv_temperature.dss", {kTight, "PVSystem.pvt.temperature=60"}, 2}, true);
  expect_matches_opendss({"pv_kva.dss", {kTight, "PVSystem.pvd.irradiance=1"}, 2}, true);
  expect_matches_opendss({"pv_cutin.dss",
                          {kTight, "PVSystem.pvp.irradiance=0.1", "PVSystem.pvp.irradiance=0.25",
                           "PVSystem.pvk.irradiance=0.25"},
                          2},
                         true);
}

TEST(PvTimeModesOpenDSS, Ieee13WithPvSystemsMatchesOpenDSSAtEveryStep) {
  const std::string feeder = ts::shared_path("feeders/13Bus/IEEE13Nodeckt.dss");
  if (feeder.empty()) GRIDRL_SKIP_DATA_TEST("../shared/feeders/13Bus is absent in this checkout");
  const std::vector<std::string> cmds = {
      "New LoadShape.day npts=24 interval=1 mult=[0.45 0.42 0.40 0.40 0.42 0.50 0.62 0.72 0.80 "
      "0.85 0.88 0.90 0.91 0.92 0.94 0.97 1.00 1.05 1.10 1.08 1.00 0.85 0.65 0.52]",
      "New LoadShape.sun npts=24 interval=1 mult=[0 0 0 0 0 0.05 0.15 0.3 0.5 0.7 0.85 0.95 1.0 "
      "0.95 0.85 0.7 0.5 0.3 0.15 0.05 0 0 0 0]",
      "New XYCurve.eff npts=4 xarray=[0.1 0.2 0.4 1.0] yarray=[0.86 0.9 0.93 0.97]",
      "New XYCurve.pt npts=4 xarray=[0 25 75 100] yarray=[1.2 1.0 0.8 0.6]",
      "New TShape.temp npts=24 interval=1 temp=[14 13 12 12 11 12 15 19 24 29 34 38 41 43 44 43 "
      "40 36 31 26 22 19 17 15]",
      "BatchEdit Load..* daily=day",
      "New PVSystem.pv675 phases=3 bus1=675 kV=4.16 kVA=800 Pmpp=700 pf=0.95 daily=sun "
      "EffCurve=eff P-TCurve=pt Tdaily=temp",
      "New PVSystem.pv611 phases=1 bus1=611.3 kV=2.4 kVA=150 Pmpp=150 daily=sun %cutin=25 "
      "%cutout=5",
      "New PVSystem.pv634 phases=3 bus1=634 kV=0.48 kVA=250 Pmpp=300 pf=-0.9 daily=sun "
      "wattPriority=yes",
      "New PVSystem.pv671 phases=3 bus1=671 conn=delta kV=4.16 kVA=500 Pmpp=450 kvar=100 "
      "daily=sun varFollowInverter=yes",
      kTight,
      "Set mode=daily stepsize=1h"};
  // Static control at every step, then the regulators in time mode (one tap per hour each).
  for (const char* mode : {"static", "time"}) {
    std::vector<std::string> run = cmds;
    run.push_back(std::string("Set controlmode=") + mode);
    const Comparison c = compare_with_opendss(feeder, run, 24);
    if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
    EXPECT_EQ(c.steps, 24) << mode;
    EXPECT_LE(c.max_dv_pu, 1e-6) << mode << ": worst at " << c.worst;
    EXPECT_EQ(c.tap_mismatches, 0) << mode;
    EXPECT_GT(c.tap_changes, 0) << mode << ": the PV must move the regulators to test them";
    std::printf(
        "IEEE 13 with 4 PVSystems, daily 24 h, %s control: max |dV| %.3g pu (at %s), "
        "%d taps by OpenDSS\n",
        mode, c.max_dv_pu, c.worst.c_str(), c.tap_changes);
  }
}

}  // namespace
}  // namespace gridrl::powerflow
