// The PV output rules (model/pv_output.h) on numbers worked out by hand from dss_capi's
// PVsystem.pas (ComputePanelPower, ComputeInverterPower, SetNominalDEROutput).
#include "model/pv_output.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "common/error.h"
#include "curve_examples.h"

namespace gridrl::model {
namespace {

using examples::curve;
using examples::eff;
using examples::p_t;
using examples::tshape;

// A circuit holding the curves the PV systems below name.
Circuit curves_circuit() {
  Circuit c;
  *c.xycurves.add("eff").first = eff();
  *c.xycurves.add("pt").first = p_t();
  return c;
}

PVSystem pv(double kva, double pmpp, double irradiance) {
  PVSystem p;
  p.name = "pv";
  p.kva = p.kvar_max = p.kvar_max_abs = kva;
  p.pmpp = pmpp;
  p.irradiance = irradiance;
  return p;
}

PvConditions at_temperature(double c) {
  PvConditions at;
  at.temperature_c = c;
  return at;
}

TEST(PvOutputRules, PanelPowerFollowsTheTemperatureCurveAndTheInverterItsEfficiencyCurve) {
  const Circuit c = curves_circuit();
  PVSystem p = pv(500, 500, 0.8);
  p.p_t_curve = "pt";
  p.eff_curve = "eff";
  PvConditions at = at_temperature(50);  // P-T factor 1.0 - 0.2 x 25/50 = 0.9
  at.shape_factor = 1.0;
  const PvOutput out = pv_output(p, c, at);
  EXPECT_DOUBLE_EQ(out.panel_kw, 360);  // 0.8 x 500 x 0.9
  // Efficiency at 360/500 = 0.72: 0.93 + 0.04 x 0.32/0.6.
  EXPECT_DOUBLE_EQ(out.p_kw, 360 * (0.93 + 0.04 * 0.32 / 0.6));
  EXPECT_EQ(out.q_kvar, 0);
  p.pu_pmpp = 0.6;
  EXPECT_DOUBLE_EQ(pv_output(p, c, at).p_kw, 300) << "capped at Pmpp x %Pmpp";
  at.shape_factor = 0.5;
  EXPECT_DOUBLE_EQ(pv_output(p, c, at).panel_kw, 180) << "the shape multiplies irradiance";
}

TEST(PvOutputRules, IrradianceAbovePmppIsCappedAtPmpp) {
  const Circuit c;
  EXPECT_EQ(pv_output(pv(600, 500, 1.2), c, at_temperature(25)).p_kw, 500);
}

TEST(PvOutputRules, TheInverterComesOnAtCutInAndGoesOffBelowCutOut) {
  const Circuit c;
  PVSystem p = pv(100, 100, 1);
  p.pct_cutin = 30;
  p.pct_cutout = 10;
  const double irradiance[] = {0.5, 0.2, 0.05, 0.2, 0.4, 0.2, 0.1};
  const double want_kw[] = {50, 20, 0, 0, 40, 20, 10};  // on, on, off, off, on, on, on
  for (size_t k = 0; k < std::size(irradiance); ++k) {
    p.irradiance = irradiance[k];
    const PvOutput out = pv_output(p, c, at_temperature(25));
    EXPECT_DOUBLE_EQ(out.p_kw, want_kw[k]) << "evaluation " << k + 1;
    EXPECT_EQ(out.inverter_on, want_kw[k] > 0) << "evaluation " << k + 1;
    p.inverter_on = out.inverter_on;
  }
}

TEST(PvOutputRules, ReversedCutInAndCutOutWithThePanelBetweenThemIsAnErrorInASolve) {
  const Circuit c;
  PVSystem p = pv(100, 100, 0.2);
  p.pct_cutin = 10;
  p.pct_cutout = 30;
  EXPECT_FALSE(pv_output(p, c, at_temperature(25)).inverter_on) << "on -> off";
  p.inverter_on = false;
  EXPECT_TRUE(pv_output(p, c, at_temperature(25)).inverter_on) << "off -> on: it flips";
  try {
    (void)pv_solve_output(p, c, at_temperature(25));
    FAIL() << "a solve must refuse it";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("give %cutin >= %cutout"), std::string::npos) << e.what();
  }
  p.irradiance = 0.5;
  EXPECT_NO_THROW((void)pv_solve_output(p, c, at_temperature(25))) << "above both: no flip";
}

TEST(PvOutputRules, PfGivesKvarAndTheKvaLimitFollowsThePriority) {
  const Circuit c;
  PVSystem p = pv(500, 500, 0.6);
  p.pf = 0.8;
  PvOutput out = pv_output(p, c, at_temperature(25));
  EXPECT_DOUBLE_EQ(out.q_kvar, 225);  // 300 x tan(acos 0.8)
  p.pf = -0.8;
  EXPECT_DOUBLE_EQ(pv_output(p, c, at_temperature(25)).q_kvar, -225) << "pf's sign";
  // 400 kVA: 350 kW and 262.5 kvar is 437.5 kVA.
  p = pv(400, 500, 0.7);
  p.pf = 0.8;
  out = pv_output(p, c, at_temperature(25));
  EXPECT_DOUBLE_EQ(out.q_kvar, 262.5) << "kvar kept";
  EXPECT_DOUBLE_EQ(out.p_kw, std::sqrt(400.0 * 400.0 - 262.5 * 262.5));
  p.watt_priority = true;
  out = pv_output(p, c, at_temperature(25));
  EXPECT_DOUBLE_EQ(out.p_kw, 350) << "wattPriority: kW kept";
  EXPECT_DOUBLE_EQ(out.q_kvar, std::sqrt(400.0 * 400.0 - 350.0 * 350.0));
  p.irradiance = 1.0;
  out = pv_output(p, c, at_temperature(25));
  EXPECT_EQ(out.p_kw, 400) << "wattPriority above kVA: kVA of kW, no kvar";
  EXPECT_EQ(out.q_kvar, 0);
  p.watt_priority = false;
  p.pf_priority = true;
  out = pv_output(p, c, at_temperature(25));
  EXPECT_DOUBLE_EQ(out.p_kw, 320) << "PFpriority: pf kept";
  EXPECT_DOUBLE_EQ(out.q_kvar, 240);
}

TEST(PvOutputRules, KvarIsLimitedToKvarMaxAndKvarMaxAbsAsOpenDSSWritesTheTest) {
  const Circuit c;
  PVSystem p = pv(600, 500, 0.5);
  p.kvar_given = true;
  p.kvar = 300;
  p.kvar_max = 200;
  EXPECT_EQ(pv_output(p, c, at_temperature(25)).q_kvar, 200);
  p.kvar = -300;
  p.kvar_max_abs = 100;
  EXPECT_EQ(pv_output(p, c, at_temperature(25)).q_kvar, -100);
  // pf mode: 500 kW at pf 0.9 asks 242.2 kvar, above kvarMaxAbs only; OpenDSS's test
  // (|kvar| > kvarMax or |kvar| > kvarMaxAbs, then the limit of the kvar's sign) gives kvarMax.
  p = pv(600, 500, 1.0);
  p.pf = 0.9;
  p.kvar_max = 300;
  p.kvar_max_abs = 100;
  EXPECT_EQ(pv_output(p, c, at_temperature(25)).q_kvar, 300);
}

TEST(PvOutputRules, PfPriorityWithGivenKvarAboveKvarMaxKeepsThePfTheKvarAskedFor) {
  const Circuit c;
  PVSystem p = pv(400, 500, 0.5);  // 250 kW asking 200 kvar, limited to 150
  p.kvar_given = true;
  p.kvar = 200;
  p.kvar_max = 150;
  p.pf_priority = true;
  PvOutput out = pv_output(p, c, at_temperature(25));
  EXPECT_EQ(out.q_kvar, 150);
  EXPECT_NEAR(out.p_kw, 187.5, 1e-9) << "150 x 250/200";
  p.irradiance = 1.0;  // 375 kW, 150 kvar: 403.9 kVA, then kVA at pf cos(atan(0.4))
  out = pv_output(p, c, at_temperature(25));
  const double pf = std::cos(std::atan(0.4));
  EXPECT_NEAR(out.p_kw, 400 * pf, 1e-9);
  EXPECT_NEAR(out.q_kvar, 400 * std::sin(std::acos(pf)), 1e-9);
}

TEST(PvOutputRules, GivenKvarFlowsWhileOffUnlessVarFollowInverter) {
  const Circuit c;
  PVSystem p = pv(400, 400, 0.05);  // 20 kW, below the 80 kW cut-out: off
  p.kvar_given = true;
  p.kvar = 80;
  PvOutput out = pv_output(p, c, at_temperature(25));
  EXPECT_FALSE(out.inverter_on);
  EXPECT_EQ(out.p_kw, 0);
  EXPECT_EQ(out.q_kvar, 80);
  p.var_follow_inverter = true;
  EXPECT_EQ(pv_output(p, c, at_temperature(25)).q_kvar, 0);
}

TEST(PvOutputRules, KvarAboveKvaLeavingNoRealPowerIsAnError) {
  const Circuit c;
  PVSystem p = pv(400, 500, 1.0);
  p.kvar_given = true;
  p.kvar = 500;
  p.kvar_max = 600;  // above kVA: OpenDSS computes sqrt(400^2 - 500^2)
  EXPECT_THROW((void)pv_output(p, c, at_temperature(25)), Error);
}

TEST(PvConditionsInTime, ShapesAndTemperaturesFallBackToTheDailyOnesAndDutyStartShifts) {
  Circuit c;
  LoadShape& day = *c.loadshapes.add("day").first;
  day.mult = {0.1, 0.2, 0.3, 0.4};
  LoadShape& year = *c.loadshapes.add("year").first;
  year.mult = {1, 2, 3, 4};
  *c.tshapes.add("tday").first = tshape(1, {10, 20, 30, 40});
  PVSystem p = pv(100, 100, 1);
  p.temperature_c = 33;
  p.daily = "day";
  p.tdaily = "tday";
  EXPECT_EQ(pv_conditions(p, c, SolveMode::kSnapshot, 2).shape_factor, 1);
  EXPECT_EQ(pv_conditions(p, c, SolveMode::kSnapshot, 2).temperature_c, 33);
  EXPECT_EQ(pv_conditions(p, c, SolveMode::kDaily, 2).shape_factor, 0.2);
  EXPECT_EQ(pv_conditions(p, c, SolveMode::kDaily, 2).temperature_c, 20);
  p.duty_start_h = 1;
  EXPECT_EQ(pv_conditions(p, c, SolveMode::kYearly, 2).shape_factor, 0.2) << "no yearly: daily";
  EXPECT_EQ(pv_conditions(p, c, SolveMode::kDuty, 2).temperature_c, 20) << "no Tduty: Tdaily";
  p.yearly = "year";
  EXPECT_EQ(pv_conditions(p, c, SolveMode::kYearly, 2).shape_factor, 3) << "hour 2 + DutyStart";
  p.tdaily.clear();
  EXPECT_EQ(pv_conditions(p, c, SolveMode::kDaily, 2).temperature_c, 33) << "Temperature";
}

}  // namespace
}  // namespace gridrl::model
