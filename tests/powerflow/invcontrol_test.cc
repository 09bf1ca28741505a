// InvControl on PVSystems (powerflow/inv_controls.h): volt-var, volt-watt and VV_VW on the
// hand-made cases tests/dss_cases/invcontrol_*.dss, their own numbers (the converged kvar and
// kW against the curves at the converged voltage), bad input, and every node at every step
// (and snapshot) against OpenDSS itself (dss-python via tests/opendss/timeseries_reference.py;
// skipped, saying why, when it is not importable or ../shared is absent).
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

const char* const kTight = "Set tolerance=1e-10 maxiterations=500";

struct Case {
  std::string file;
  std::vector<std::string> cmds;
  int steps;
};

Comparison expect_matches_opendss(const Case& k, bool snapshot = false) {
  const std::string path =
      k.file.find('/') == std::string::npos ? ts::dss_case_path(k.file) : k.file;
  const Comparison c = snapshot ? compare_snapshots_with_opendss(path, k.cmds, k.steps)
                                : compare_with_opendss(path, k.cmds, k.steps);
  if (c.steps < 0) return c;
  EXPECT_EQ(c.steps, k.steps) << k.file;
  EXPECT_LE(c.max_dv_pu, 1e-6) << k.file << ": worst at " << c.worst;
  std::printf("%s (%s, %d %s): max |dV| %.3g pu (at %s)\n", k.file.c_str(), k.cmds.back().c_str(),
              k.steps, snapshot ? "solves" : "steps", c.max_dv_pu, c.worst.c_str());
  return c;
}

// What the curves ask of one PVSystem at the present solution, worked out here from its
// voltages and output (the mean |V| of its phases over kV/sqrt(3), the curves of
// tests/dss_cases/invcontrol_circuit.dss).
struct PvReading {
  double v_pu = 0, p_kw = 0, q_kvar = 0, headroom_kvar = 0;
};

PvReading reading(PowerFlow& pf, const std::string& name) {
  const model::Circuit& c = pf.circuit();
  const size_t i = c.pvsystems.position(name);
  const model::PVSystem& pv = c.pvsystems.items()[i];
  const int k = pf.pv_injection(i);
  const Injection& inj = pf.injection(k);
  double sum = 0;
  for (int j = 0; j < pv.phases; ++j) sum += std::abs(pf.voltages()[inj.from[j]]);
  const double vbase = pv.phases == 1 ? pv.kv * 1000 : pv.kv * 1000 / std::sqrt(3.0);
  PvReading r;
  r.v_pu = sum / pv.phases / vbase;
  r.p_kw = -pf.injection_p_kw(k);
  r.q_kvar = -pf.injection_q_kvar(k);
  r.headroom_kvar = std::sqrt(pv.kva * pv.kva - r.p_kw * r.p_kw);
  return r;
}

// The curves of invcontrol_circuit.dss, by hand.
double vv_curve(double v) {
  if (v <= 0.95) return 1;
  if (v <= 0.99) return (0.99 - v) / 0.04;
  if (v <= 1.01) return 0;
  if (v <= 1.05) return -(v - 1.01) / 0.04;
  return -1;
}
double vw_curve(double v) {
  if (v <= 1.02) return 1;
  if (v <= 1.06) return 1 - 0.8 * (v - 1.02) / 0.04;
  return 0.2;
}

TEST(InvControl, VoltVarSettlesOnTheCurveWithinItsTolerance) {
  // pv1's kvarMaxAbs lowered to 40 kvar, below what the curve asks of it.
  auto s =
      ts::run_dss_case("invcontrol_voltvar.dss", {kTight, "PVSystem.pv1.kvarMaxAbs=40", "Solve"});
  PowerFlow& pf = s->powerflow();
  // pv3: on the slope above 1.01 pu; the kvar is the curve's at the settled voltage within
  // VarChangeTolerance (0.025 of the available kvar) plus the slope (25 pu/pu) times
  // VoltageChangeTolerance (1e-4): the voltage the last action used.
  const PvReading pv3 = reading(pf, "pv3");
  EXPECT_GT(pv3.v_pu, 1.01);
  EXPECT_LT(pv3.v_pu, 1.05);
  EXPECT_NEAR(pv3.p_kw, 2000, 1e-9);
  EXPECT_NEAR(pv3.headroom_kvar, std::sqrt(2200.0 * 2200 - 2000.0 * 2000), 1e-9);
  EXPECT_NEAR(pv3.q_kvar / pv3.headroom_kvar, vv_curve(pv3.v_pu), 0.025 + 25 * 1e-4);
  EXPECT_LT(pv3.q_kvar, -200);  // absorbing a good part of its 917 kvar
  // pv1: the curve asks for more than kvarMaxAbs, which caps it.
  const PvReading pv1 = reading(pf, "pv1");
  EXPECT_LT(vv_curve(pv1.v_pu) * pv1.headroom_kvar, -50);
  EXPECT_GE(pv1.q_kvar, -40 - 1e-9);
  EXPECT_NEAR(pv1.q_kvar / pv1.headroom_kvar, -40 / pv1.headroom_kvar, 0.025);
  // The PVSystems hold the kvar as their own (OpenDSS's kvar mode).
  EXPECT_TRUE(s->circuit().pvsystems.find("pv3")->kvar_given);
  EXPECT_NEAR(s->circuit().pvsystems.find("pv3")->kvar, pv3.q_kvar, 1e-9);
  EXPECT_TRUE(s->last().controls_settled);
  EXPECT_GT(s->last().control_iterations, 2);
}

TEST(InvControl, VoltWattLimitsTheKwToTheCurveWithinItsTolerance) {
  auto s = ts::run_dss_case("invcontrol_voltwatt.dss", {kTight, "Solve"});
  PowerFlow& pf = s->powerflow();
  for (const char* name : {"pv3", "pv1"}) {
    const PvReading r = reading(pf, name);
    const model::PVSystem& pv = *s->circuit().pvsystems.find(name);
    EXPECT_GT(r.v_pu, 1.02) << name;  // on the slope
    // ActivePChangeTolerance (0.01 of Pmpp) plus the slope (20 pu/pu) times 1e-4.
    EXPECT_NEAR(r.p_kw / pv.pmpp, vw_curve(r.v_pu), 0.01 + 20 * 1e-4) << name;
    EXPECT_LT(r.p_kw, 0.95 * pv.pmpp) << name;
    EXPECT_NEAR(r.q_kvar, 0, 1e-12) << name;  // pf=1 stays
  }
}

TEST(InvControl, VvVwDoesBothAndFixedFactorsAndVarmaxChangeTheSteps) {
  auto s = ts::run_dss_case("invcontrol_vv_vw.dss", {kTight, "Solve"});
  const PvReading pv3 = reading(s->powerflow(), "pv3");
  EXPECT_LT(pv3.p_kw, 2000 - 1);
  EXPECT_LT(pv3.q_kvar, -100);
  // The reactive reference under VARAVAL follows the kW the volt-watt function leaves.
  EXPECT_NEAR(pv3.q_kvar / pv3.headroom_kvar, vv_curve(pv3.v_pu), 0.025 + 25 * 1e-4 + 0.01);
  // deltaQ_factor given: each action moves that share of the way; VARMAX takes kvarMax
  // (kVA here) as the reference.
  auto fixed = ts::run_dss_case("invcontrol_voltvar.dss",
                                {kTight, "InvControl.vv.deltaQ_factor=0.3", "Solve"});
  auto varmax = ts::run_dss_case("invcontrol_voltvar.dss",
                                 {kTight, "InvControl.vv.RefReactivePower=VARMAX", "Solve"});
  const PvReading a = reading(fixed->powerflow(), "pv3");
  const PvReading b = reading(varmax->powerflow(), "pv3");
  EXPECT_NEAR(a.q_kvar / a.headroom_kvar, vv_curve(a.v_pu), 0.025 + 25 * 1e-4);
  EXPECT_NEAR(b.q_kvar / 2200, vv_curve(b.v_pu), 0.025 + 25 * 1e-4);
  EXPECT_LT(b.q_kvar, a.q_kvar - 50);  // more absorption against 2200 kvar than 917
}

TEST(InvControl, CurvesAreReadWithOpenDSSsMemoryOfTheLastPoint) {
  auto s = ts::run_dss_case("invcontrol_circuit.dss", {});
  model::XYCurve& vv = *s->circuit().xycurves.find("vv");
  EXPECT_EQ(vv.last_accessed, 0u);
  // Between 1.01 and 1.05: the search ends at 1.01's point (index 3).
  EXPECT_DOUBLE_EQ(model::curve_y_resuming(vv, 1.03), -0.5);
  EXPECT_EQ(vv.last_accessed, 3u);
  // Just above 1.01: resuming after it, the point is not taken as is (the stateless lookup
  // takes it: within 1e-5).
  EXPECT_DOUBLE_EQ(model::curve_y_at(vv, 1.010001), 0.0);
  EXPECT_NEAR(model::curve_y_resuming(vv, 1.010001), -0.000025, 1e-12);
  // Below that point the search starts over, and then the point is taken as is.
  EXPECT_DOUBLE_EQ(model::curve_y_resuming(vv, 0.97), 0.5);
  EXPECT_EQ(vv.last_accessed, 1u);
  EXPECT_DOUBLE_EQ(model::curve_y_resuming(vv, 1.010001), 0.0);
  EXPECT_EQ(vv.last_accessed, 3u);
  // Beyond the last point: the line through the last two; an edit starts over.
  EXPECT_DOUBLE_EQ(model::curve_y_resuming(vv, 1.6), -1.0);
  EXPECT_EQ(vv.last_accessed, 4u);
  s->interpreter().run_command("XYCurve.vv.npts=6", SourceLocation{"x.dss", 1});
  EXPECT_EQ(s->circuit().xycurves.find("vv")->last_accessed, 0u);
}

void expect_error(const std::string& error, const std::string& where, const std::string& what) {
  EXPECT_NE(error.find(where), std::string::npos) << error;
  EXPECT_NE(error.find(what), std::string::npos) << error;
}

TEST(InvControl, BadInputIsAnErrorNamingTheFileAndLine) {
  const std::string f = "invcontrol_circuit.dss";
  expect_error(ts::dss_case_error(f, {"New InvControl.ic mode=voltvolt"}), "x.dss:100",
               "unknown Mode 'voltvolt'");
  expect_error(ts::dss_case_error(f, {"New InvControl.ic mode=wattpf"}), "x.dss:100",
               "Mode=wattpf is not supported");
  expect_error(ts::dss_case_error(f, {"New InvControl.ic combimode=vv_drc"}), "x.dss:100",
               "CombiMode=vv_drc is not supported");
  expect_error(ts::dss_case_error(f, {"New InvControl.ic mode=voltvar vvc_curve1=nosuch"}),
               "x.dss:100", "XYCurve.nosuch is not defined");
  // A name that is a LoadShape, not an XYCurve.
  expect_error(ts::dss_case_error(f, {"New InvControl.ic mode=voltvar vvc_curve1=sun"}),
               "x.dss:100", "XYCurve.sun is not defined");
  // No curve for the mode: at the Solve, naming the InvControl's line.
  const std::string missing = ts::dss_case_error(f, {"New InvControl.ic mode=voltvar", "Solve"});
  expect_error(missing, "x.dss:100", "Mode=VOLTVAR needs vvc_curve1");
  expect_error(missing, "x.dss:101", "Solve");
  expect_error(ts::dss_case_error(f, {"New InvControl.ic combimode=vv_vw vvc_curve1=vv", "Solve"}),
               "x.dss:100", "CombiMode=VV_VW needs voltwatt_curve");
  expect_error(ts::dss_case_error(f, {"New InvControl.ic DERList=[PVSystem.pv3 PVSystem.nosuch] "
                                      "mode=voltvar vvc_curve1=vv"}),
               "x.dss:100", "PVSystem.nosuch is not defined");
  expect_error(ts::dss_case_error(f, {"New InvControl.ic DERList=[pv3] mode=voltvar"}), "x.dss:100",
               "'pv3' needs its class (PVSystem.pv3)");
  expect_error(ts::dss_case_error(f, {"New InvControl.ic PVSystemList=[pv3 nosuch]"}), "x.dss:100",
               "PVSystem.nosuch is not defined");
  expect_error(ts::dss_case_error(f, {"New InvControl.ic DERList=[Storage.s1]"}), "x.dss:100",
               "InvControl on Storage is not supported");
  expect_error(ts::dss_case_error(f, {"New XYCurve.big npts=2 xarray=[1 2] yarray=[1 1.5]",
                                      "New InvControl.ic mode=voltwatt voltwatt_curve=big"}),
               "x.dss:101", "outside 0..1 pu");
  expect_error(ts::dss_case_error(f, {"New InvControl.ic mode=voltvar RateofChangeMode=LPF"}),
               "x.dss:100", "RateofChangeMode=LPF is not supported");
  expect_error(ts::dss_case_error(f, {"New InvControl.ic mode=voltvar hysteresis_offset=-0.01"}),
               "x.dss:100", "hysteresis_offset=-0.01");
  expect_error(ts::dss_case_error(f, {"New InvControl.ic mode=voltvar monBus=[mid]"}), "x.dss:100",
               "monBus");
  expect_error(ts::dss_case_error(f, {"New InvControl.ic mode=voltvar avgwindowlen=10x"}),
               "x.dss:100", "the unit can only be h, m or s");
  expect_error(ts::dss_case_error(f, {"New InvControl.ic mode=voltvar RefReactivePower=VARS"}),
               "x.dss:100", "unknown RefReactivePower");
  expect_error(ts::dss_case_error(f, {"New InvControl.ic mode=voltvar ControlModel=1"}),
               "x.dss:100", "ControlModel=1 is not supported");
  expect_error(ts::dss_case_error(f, {"New InvControl.ic mode=voltvar flarp=1"}), "x.dss:100",
               "unknown property 'flarp'");
  // Defined before any PVSystem with an empty list: nothing to control.
  expect_error(ts::dss_case_error("pq_load.dss", {"New InvControl.ic mode=voltvar"}), "x.dss:100",
               "no PVSystem to control");
}

TEST(InvControl, ReadsOpenDSSsNamesAndDefaults) {
  auto s =
      ts::run_dss_case("invcontrol_circuit.dss",
                       {"New InvControl.a PVSystemList=[pv1] mode=VOLTWATT voltwatt_curve=vw "
                        "VoltwattYAxis=PCTPMPPPU deltaP_factor=0.4 EventLog=yes avgwindowlen=2m",
                        "New InvControl.b mode=v vvc_curve1=vv voltage_curvex_ref=ravg "
                        "monVoltageCalc=MIN VarChangeTolerance=0.01 VoltageChangeTolerance=0.001 "
                        "DbVMin=0.9 LPFTau=3 enabled=no"});
  const model::InvControl& a = *s->circuit().invcontrols.find("a");
  EXPECT_EQ(a.mode, model::InvControl::Mode::kVoltWatt);
  EXPECT_EQ(a.watt_axis, model::InvControl::WattAxis::kPctPmpp);
  EXPECT_EQ(a.delta_p_factor, 0.4);
  EXPECT_EQ(a.delta_q_factor, -1);
  EXPECT_EQ(a.avg_window_s, 120);
  ASSERT_EQ(a.ders.size(), 1u);
  EXPECT_EQ(a.ders[0].pv, s->circuit().pvsystems.position("pv1"));
  const model::InvControl& b = *s->circuit().invcontrols.find("b");
  EXPECT_EQ(b.mode, model::InvControl::Mode::kVoltVar);  // "v": the first of OpenDSS's modes
  EXPECT_EQ(b.curve_x_ref, model::InvControl::CurveXRef::kRavg);
  EXPECT_EQ(b.mon_phase, -3);
  EXPECT_EQ(b.var_change_tolerance, 0.01);
  EXPECT_FALSE(b.enabled);
  EXPECT_EQ(b.ders.size(), 2u);  // every PVSystem
  // Mode= after CombiMode= clears it (OpenDSS).
  auto c =
      ts::run_dss_case("invcontrol_circuit.dss", {"New InvControl.c combimode=vv_vw mode=voltvar"});
  EXPECT_FALSE(c->circuit().invcontrols.find("c")->vv_vw);
}

// ---- against OpenDSS ----

const char* const kModes[] = {"invcontrol_voltvar.dss", "invcontrol_voltwatt.dss",
                              "invcontrol_vv_vw.dss"};

TEST(InvControlOpenDSS, SnapshotsMatchOpenDSS) {
  for (const char* f : kModes) {
    const Comparison c = expect_matches_opendss({f, {kTight}, 1}, true);
    if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
  }
}

TEST(InvControlOpenDSS, DailyStaticTimeAndEventMatchOpenDSSAtEveryStep) {
  for (const char* f : kModes) {
    for (const char* mode : {"static", "time", "event"}) {
      const Comparison c = expect_matches_opendss(
          {f, {kTight, std::string("Set mode=daily stepsize=1h controlmode=") + mode}, 24});
      if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
    }
  }
}

TEST(InvControlOpenDSS, ReferencesFactorsAndAxesMatchOpenDSS) {
  const std::vector<std::vector<std::string>> edits = {
      {"InvControl.vv.RefReactivePower=VARMAX"},
      {"InvControl.vv.deltaQ_factor=0.3"},
      {"InvControl.vv.monVoltageCalc=MAX", "InvControl.vv.VarChangeTolerance=0.005"},
      {"PVSystem.pv3.wattPriority=yes", "InvControl.vv.RefReactivePower=VARMAX"},
  };
  for (const auto& e : edits) {
    std::vector<std::string> cmds = {kTight};
    cmds.insert(cmds.end(), e.begin(), e.end());
    const Comparison c = expect_matches_opendss({"invcontrol_voltvar.dss", cmds, 1}, true);
    if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
  }
  for (const char* axis : {"PAVAILABLEPU", "PCTPMPPPU", "KVARATINGPU"}) {
    const Comparison c = expect_matches_opendss(
        {"invcontrol_vv_vw.dss",
         {kTight, "PVSystem.pv3.%Pmpp=90", std::string("InvControl.vvvw.VoltwattYAxis=") + axis,
          "InvControl.vvvw.deltaP_factor=0.6"},
         1},
        true);
    if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
  }
}

TEST(InvControlOpenDSS, RollingAverageReferencesMatchOpenDSSAtEveryStep) {
  for (const char* ref : {"avg", "ravg"}) {
    for (const char* mode : {"static", "time"}) {
      const Comparison c =
          expect_matches_opendss({"invcontrol_voltvar.dss",
                                  {kTight, std::string("InvControl.vv.voltage_curvex_ref=") + ref,
                                   "InvControl.vv.avgwindowlen=3h",
                                   std::string("Set mode=daily stepsize=1h controlmode=") + mode},
                                  24});
      if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
    }
  }
}

TEST(InvControlOpenDSS, TwoInvControlsAndVarFollowInverterMatchOpenDSSAtEveryStep) {
  // One InvControl per PVSystem, each its own mode; then volt-var skipping the PVSystems
  // at night (varFollowInverter=yes), with a fixed deltaQ_factor.
  const std::vector<std::vector<std::string>> runs = {
      {"New InvControl.a DERList=[PVSystem.pv3] mode=voltvar vvc_curve1=vv",
       "New InvControl.b PVSystemList=[pv1] mode=voltwatt voltwatt_curve=vw"},
      {"New InvControl.a mode=voltvar vvc_curve1=vv deltaQ_factor=0.4",
       "BatchEdit PVSystem..* varFollowInverter=yes"},
  };
  for (const auto& r : runs) {
    for (const char* mode : {"static", "time"}) {
      std::vector<std::string> cmds = {kTight};
      cmds.insert(cmds.end(), r.begin(), r.end());
      cmds.push_back(std::string("Set mode=daily stepsize=1h controlmode=") + mode);
      const Comparison c = expect_matches_opendss({"invcontrol_circuit.dss", cmds, 24});
      if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
    }
  }
}

TEST(InvControlOpenDSS, PminNoVarsAndPminkvarMaxMatchOpenDSSAtEveryStep) {
  // pv3 (Pmpp 2000 kW, cut-out 440 kW): no kvar below 200 kW, the kvar limits ramp below
  // 1000 kW; pv1 (380 kW) likewise at 19 and 228 kW. First without an InvControl (pf and kvar
  // modes), then under volt-var in both control modes.
  const std::vector<std::vector<std::string>> runs = {
      {"PVSystem.pv3.pf=0.9 %PminNoVars=10 %PminkvarMax=50",
       "PVSystem.pv1.kvar=-50 %PminNoVars=5 %PminkvarMax=60", "Set controlmode=static"},
      // %PminkvarMax alone in kvar mode: while off (0 kW, below the cut-out's AC power) the
      // kvar stays what the last evaluation left (OpenDSS does not assign it there).
      {"PVSystem.pv1.kvar=-50 %PminkvarMax=60", "PVSystem.pv3.kvar=100 %PminkvarMax=40",
       "Set controlmode=static"},
      {"BatchEdit PVSystem..* %PminNoVars=10 %PminkvarMax=50",
       "New InvControl.vv mode=voltvar vvc_curve1=vv", "Set controlmode=static"},
      {"BatchEdit PVSystem..* %PminNoVars=10 %PminkvarMax=50",
       "New InvControl.vv mode=voltvar vvc_curve1=vv", "Set controlmode=time"},
  };
  for (const auto& r : runs) {
    std::vector<std::string> cmds = {kTight, "Set mode=daily stepsize=1h"};
    cmds.insert(cmds.end(), r.begin(), r.end());
    const Comparison c = expect_matches_opendss({"invcontrol_circuit.dss", cmds, 24});
    if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
  }
}

TEST(InvControlOpenDSS, Ieee13WithPvSystemsUnderOneInvControlMatchesOpenDSSAtEveryStep) {
  GRIDRL_SHARED_PATH_OR_SKIP(feeder, "feeders/13Bus/IEEE13Nodeckt.dss");
  const std::vector<std::string> cmds = {
      "New LoadShape.day npts=24 interval=1 mult=[0.45 0.42 0.40 0.40 0.42 0.50 0.62 0.72 0.80 "
      "0.85 0.88 0.90 0.91 0.92 0.94 0.97 1.00 1.05 1.10 1.08 1.00 0.85 0.65 0.52]",
      "New LoadShape.sun npts=24 interval=1 mult=[0 0 0 0 0 0.05 0.15 0.3 0.5 0.7 0.85 0.95 1.0 "
      "0.95 0.85 0.7 0.5 0.3 0.15 0.05 0 0 0 0]",
      "BatchEdit Load..* daily=day",
      "New PVSystem.pv675 phases=3 bus1=675 kV=4.16 kVA=1000 Pmpp=900 daily=sun",
      "New PVSystem.pv680 phases=3 bus1=680 kV=4.16 kVA=1500 Pmpp=1400 daily=sun",
      "New PVSystem.pv611 phases=1 bus1=611.3 kV=2.4 kVA=300 Pmpp=280 daily=sun",
      "New PVSystem.pv652 phases=1 bus1=652.1 kV=2.4 kVA=250 Pmpp=250 daily=sun kvarMaxAbs=60",
      "New XYCurve.vv npts=6 xarray=[0.5 0.96 0.99 1.01 1.04 1.5] yarray=[1 1 0 0 -1 -1]",
      "New XYCurve.vw npts=4 xarray=[0.5 1.01 1.05 1.5] yarray=[1 1 0.3 0.3]",
      "New InvControl.ic DERList=[PVSystem.pv675 PVSystem.pv680 PVSystem.pv611 PVSystem.pv652] "
      "combimode=vv_vw vvc_curve1=vv voltwatt_curve=vw",
      "Set maxcontroliter=100",
      kTight,
      "Set mode=daily stepsize=1h"};
  // Snapshot first (the regulators and the InvControl in one static loop), then the day.
  {
    std::vector<std::string> snap(cmds.begin(), cmds.end() - 1);
    const Comparison c = expect_matches_opendss({feeder, snap, 1}, true);
    if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
  }
  for (const char* mode : {"static", "time", "event"}) {
    std::vector<std::string> run = cmds;
    run.push_back(std::string("Set controlmode=") + mode);
    const Comparison c = expect_matches_opendss({feeder, run, 24});
    if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
    EXPECT_EQ(c.tap_mismatches, 0) << mode;
    std::printf("IEEE 13 with an InvControl, %s: %d taps by OpenDSS\n", mode, c.tap_changes);
  }
}

}  // namespace
}  // namespace gridrl::powerflow
