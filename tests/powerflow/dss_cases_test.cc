// One-feature circuits (tests/dss_cases/*.dss, written for these tests) whose answers are
// worked out by hand below. They pin down each model on its own, so a failure here names the
// model that is wrong, where a feeder comparison would only say "node 675.2 is off".
//
// Conventions of every case: a 12.47 kV three-phase source with Z1 = Z0 = j0.001 ohm, so its
// impedance matrix is diagonal (Zs = (2Z1+Z0)/3 = Z1, Zm = (Z0-Z1)/3 = 0) and is included in
// the hand answers exactly; lines with Z1 = Z0 and C1 = C0 = 0. Every circuit is balanced with
// wye-grounded loads, so each phase is the same single-phase circuit (phase k is phase 1
// rotated by -120(k-1) degrees) driven by E = 12470/sqrt(3) V at 0 degrees. Solved to
// tolerance 1e-12, answers must agree within 1e-9 relative (|V - V_hand| <= 1e-9 |V_hand|,
// which bounds magnitude and angle, 1e-9 rad, at once).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "../test_support.h"
#include "common/error.h"
#include "session/session.h"

namespace gridrl::powerflow {
namespace {

using session::Session;

namespace ts = test_support;
using cplx = std::complex<double>;

constexpr double kRelTol = 1e-9;
const double kSqrt3 = std::sqrt(3.0);
const double kE = 12470.0 / kSqrt3;  // source phase voltage, volts
const cplx kZs(0.0, 0.001);          // source impedance per phase, ohms
const cplx kJ(0.0, 1.0);
const cplx kA = std::polar(1.0, -2.0 * ts::kPi / 3.0);  // phase rotation 1 -> 2 -> 3

// Runs a case file plus optional commands, then solves at tolerance 1e-12 (the fixed point
// converges linearly; a few more iterations make it exact to rounding).
std::unique_ptr<Session> solve_case(const std::string& file,
                                    const std::vector<std::string>& commands = {}) {
  auto session = std::make_unique<Session>();
  session->run_file(ts::dss_case_path(file));
  for (const std::string& command : commands) {
    session->interpreter().run_command(command, SourceLocation{"dss_cases_test", 0});
  }
  session->circuit().settings.tolerance = 1e-12;
  session->circuit().settings.max_iterations = 200;
  const ControlSummary& result = session->solve();
  EXPECT_TRUE(result.last.converged()) << file << ": " << result.last.report();
  return session;
}

cplx node_voltage(Session& session, const std::string& bus, int number) {
  PowerFlow& pf = session.powerflow();
  const int node = ts::find_node(pf.network(), bus, number);
  if (node < 0) {
    ADD_FAILURE() << "node " << bus << "." << number << " not found";
    return {NAN, NAN};
  }
  return pf.voltages()[static_cast<size_t>(node)];
}

void expect_phasor(cplx got, cplx want, const std::string& what) {
  EXPECT_LE(std::abs(got - want), kRelTol * std::abs(want))
      << what << ": got " << std::abs(got) << " V at " << ts::angle_deg(got) << " deg, want "
      << std::abs(want) << " V at " << ts::angle_deg(want) << " deg";
}

// A balanced three-phase bus: phase 1 equals `v1` and phases 2, 3 are it rotated by -120 and
// +120 degrees.
void expect_balanced(Session& session, const std::string& bus, cplx v1) {
  for (int k = 1; k <= 3; ++k) {
    expect_phasor(node_voltage(session, bus, k), v1 * std::pow(kA, k - 1),
                  bus + "." + std::to_string(k));
  }
}

// Per-phase admittance of a wye load or capacitor rated P - jQ (kW, kvar, all phases) at
// kv_ll: (P - jQ)/3 / (kV_LL/sqrt(3))^2 = (P - jQ) / kV_LL^2, times 1e3 for kW and kV.
cplx wye_admittance(cplx s_kva, double kv_ll) { return std::conj(s_kva) / (kv_ll * kv_ll * 1e3); }

cplx load_power_kva(Session& session) {
  PowerFlow& pf = session.powerflow();
  return pf.injection_power_kva(pf.load_injection(0));
}

// (a) Constant-Z load behind a line: a plain voltage divider.
//   Y = (900 - j436) / (12.47^2 * 1000) S per phase,  Z = Zs + 2 + j4 ohm,
//   V_load = E * (1/Y) / (Z + 1/Y) = E / (1 + Z Y).
TEST(DssCasesTest, ConstantZLoadIsAVoltageDivider) {
  auto session = solve_case("line_const_z.dss");
  const cplx y = wye_admittance({900, 436}, 12.47);
  const cplx z = kZs + cplx(2, 4);
  expect_balanced(*session, "load", kE / (1.0 + z * y));
  // The source bus sits below E by exactly the source impedance's share: E (Z_l + 1/Y)/(Z+1/Y).
  expect_balanced(*session, "src", kE * (cplx(2, 4) + 1.0 / y) / (z + 1.0 / y));
}

// (b) Constant-PQ load (model=1) at the end of a line. Per phase S = (1200 + j600)/3 kVA,
// Z = Zs + 1.5 + j3.5 ohm, E real. KVL: V = E - Z conj(S/V). Multiply by conj(V):
//   |V|^2 = E conj(V) - Z conj(S)  =>  E conj(V) = x + Z conj(S),  with x = |V|^2.
// Taking |.|^2:  E^2 x = (x + Re(Z S*))^2 + Im(Z S*)^2, with Z S* = (RP + XQ) + j(XP - RQ):
//   x^2 + (2(RP + XQ) - E^2) x + |Z|^2 |S|^2 = 0,
// whose larger root is the normal operating point, and then V = conj(x + Z S*) / E exactly.
// The load end sits at ~0.974 pu, inside [vminpu, vmaxpu], so the load is truly constant PQ.
TEST(DssCasesTest, ConstantPqLoadFollowsTheQuadratic) {
  auto session = solve_case("pq_load.dss");
  const cplx s = cplx(1200e3, 600e3) / 3.0;  // VA per phase
  const cplx z = kZs + cplx(1.5, 3.5);
  const cplx zs_conj = z * std::conj(s);
  const double b = 2.0 * zs_conj.real() - kE * kE;
  const double c = std::norm(z) * std::norm(s);
  const double x = (-b + std::sqrt(b * b - 4.0 * c)) / 2.0;
  expect_balanced(*session, "load", std::conj(x + zs_conj) / kE);
  const cplx consumed = load_power_kva(*session);
  EXPECT_NEAR(consumed.real(), 1200.0, 1200.0 * kRelTol);
  EXPECT_NEAR(consumed.imag(), 600.0, 600.0 * kRelTol);
}

// (c) Delta (12.47 kV) - grounded wye (0.48 kV) transformer, no load, no magnetizing branch,
// ppm_antifloat=0: no current flows, so the secondary is the ideal ratio of the primary.
// The delta is the high-voltage winding, so OpenDSS (ANSI, LeadLag=lag) connects phase i's
// winding from node i to node i-1: winding 1 sees V1 - V3 = sqrt(3) E at -30 degrees. Per-turn
// voltages are equal on both sides, on bases 12470 V (delta: kV) and 480/sqrt(3) V (3-phase
// wye: kV/sqrt(3)):  V_lv1 = (V1 - V3) (480/sqrt(3)) / 12470 = E (480/12470) at -30 degrees,
// i.e. 277.128 V, exactly 1 pu on the 0.48 kV base: the low side lags the high side by 30.
TEST(DssCasesTest, DeltaWyeTransformerShiftsThirtyDegreesAtRatio) {
  auto session = solve_case("delta_wye.dss");
  const cplx src1 = node_voltage(*session, "src", 1);
  expect_phasor(src1, kE, "src.1 (no current: no source drop)");
  const cplx lv1 = src1 * (480.0 / 12470.0) * std::polar(1.0, -ts::kPi / 6.0);
  expect_balanced(*session, "lv", lv1);
  const int node = ts::find_node(session->powerflow().network(), "lv", 1);
  ASSERT_GE(node, 0);
  EXPECT_NEAR(session->powerflow().vmag_pu(node), 1.0, kRelTol);
  // Line-to-line on the secondary: 480 V.
  const cplx vll = node_voltage(*session, "lv", 1) - node_voltage(*session, "lv", 2);
  EXPECT_NEAR(std::abs(vll), 480.0, 480.0 * kRelTol);
}

// (d) A constant-Z load draws S = S_rated (|V| / V_rated)^2, where V_rated is its own
// kV/sqrt(3) (12.0 kV here, not the system's 12.47): Y = conj(S_rated)/(3 V_rated^2) per phase
// and S = 3 |V|^2 conj(Y). Checked at three source voltages; between any two of them the power
// ratio is the squared voltage ratio.
TEST(DssCasesTest, ConstantZLoadPowerScalesWithVoltageSquared) {
  const double v_rated = 12000.0 / kSqrt3;
  const cplx s_rated(600, 450);
  std::vector<double> vmag;
  std::vector<double> p_kw;
  for (const char* pu : {"0.95", "1.0", "1.05"}) {
    SCOPED_TRACE(std::string("source pu=") + pu);
    auto session = solve_case("const_z_power.dss", {std::string("Vsource.source.pu=") + pu});
    const double v = std::abs(node_voltage(*session, "load", 1));
    const cplx s = load_power_kva(*session);
    const double scale = (v / v_rated) * (v / v_rated);
    EXPECT_NEAR(s.real(), s_rated.real() * scale, s_rated.real() * kRelTol);
    EXPECT_NEAR(s.imag(), s_rated.imag() * scale, s_rated.imag() * kRelTol);
    vmag.push_back(v);
    p_kw.push_back(s.real());
  }
  ASSERT_EQ(vmag.size(), 3u);
  EXPECT_GT(vmag[2], vmag[0] * 1.05);  // the edit really moved the voltage
  EXPECT_NEAR(p_kw[2] / p_kw[0], (vmag[2] / vmag[0]) * (vmag[2] / vmag[0]), kRelTol);
}

// (e) Single-phase centre-tapped transformer, 7.2 kV / 0.12 / 0.12 kV, primary from src.1 to
// ground, secondary halves [s.1 - ground] and [ground - s.2], no load, no magnetizing, no
// anti-float shunt. A one-phase winding's base is its kV, so the equal per-turn voltages give
//   (V_s1 - 0) / 120 = E / 7200  =>  V_s1 =  E / 60
//   (0 - V_s2) / 120 = E / 7200  =>  V_s2 = -E / 60   (180 degrees from V_s1)
// and V_s1 - V_s2 = E / 30 (the ~240 V leg-to-leg voltage).
TEST(DssCasesTest, CentreTappedTransformerLegsAreOppositeAtRatio) {
  auto session = solve_case("centre_tap.dss");
  const cplx src1 = node_voltage(*session, "src", 1);
  expect_phasor(src1, kE, "src.1");
  const cplx s1 = node_voltage(*session, "s", 1);
  const cplx s2 = node_voltage(*session, "s", 2);
  expect_phasor(s1, src1 / 60.0, "s.1");
  expect_phasor(s2, -src1 / 60.0, "s.2");
  EXPECT_NEAR(std::abs(s1 - s2), std::abs(src1) / 30.0, kRelTol * std::abs(src1) / 30.0);
}

// (f) Shunt capacitor at the end of an unloaded line: a linear circuit.
//   B = 1200 / (12.47^2 * 1000) S per phase (OpenDSS: C = (kvar/3) / (w (kV/sqrt3)^2 1000)),
//   Z = Zs + 3 + j6 ohm,  V_cap = E (1/(jB)) / (Z + 1/(jB)) = E / (1 + jB Z).
// Re(1 + jBZ) = 1 - B X < 1, so the capacitor raises the line-end voltage above E.
TEST(DssCasesTest, ShuntCapacitorRaisesLineEndVoltage) {
  auto session = solve_case("shunt_cap.dss");
  const double b = 1200.0 / (12.47 * 12.47 * 1e3);
  const cplx z = kZs + cplx(3, 6);
  const cplx v_cap = kE / (1.0 + kJ * b * z);
  expect_balanced(*session, "cap", v_cap);
  EXPECT_GT(std::abs(node_voltage(*session, "cap", 1)), kE * 1.04);
}

// (g) Switch=y: OpenDSS makes the line r1 = x1 = r0 = x0 = 1 ohm and C1 = 1.1 nF, C0 = 1 nF
// per unit length, length 0.001 with no units. Balanced, so Zsw = (1 + j1) 0.001 ohm and the
// positive-sequence shunt jwC1 * 0.001 splits half to each end (pi model). The ladder:
//   Yb = jwC/2 + Y_load,  Ya = jwC/2 + 1/(Zsw + 1/Yb),
//   V_src = E (1/Ya) / (Zs + 1/Ya),  V_load = V_src (1/Yb) / (Zsw + 1/Yb).
// And it is a near-short: the two ends differ by ~1.5e-5 relative at 77 A.
TEST(DssCasesTest, SwitchLineIsANearShort) {
  auto session = solve_case("switch_line.dss");
  const double omega = 2.0 * ts::kPi * 60.0;
  const cplx zsw(0.001, 0.001);
  const cplx half_shunt = kJ * omega * 1.1e-9 * 0.001 / 2.0;
  const cplx yb = half_shunt + wye_admittance({1500, 700}, 12.47);
  const cplx ya = half_shunt + 1.0 / (zsw + 1.0 / yb);
  const cplx v_src = kE * (1.0 / ya) / (kZs + 1.0 / ya);
  const cplx v_load = v_src * (1.0 / yb) / (zsw + 1.0 / yb);
  expect_balanced(*session, "src", v_src);
  expect_balanced(*session, "load", v_load);
  const cplx a = node_voltage(*session, "src", 1), b = node_voltage(*session, "load", 1);
  EXPECT_LT(std::abs(a - b), 1e-4 * std::abs(a));
}

// (h) Constant-|I| load (model=5): OpenDSS draws I = conj(S / (Vb V/|V|)) = conj(S) e^{j th}/Vb
// per phase, th = arg V, Vb = 12470/sqrt(3) (its rated kV, 3-phase wye), S = (1000+j480)/3 kVA.
// KVL: E = V + Z I = e^{j th} (|V| + W),  W = Z conj(S) / Vb = a + jb,  Z = Zs + 2.5 + j5.
// So E^2 = (|V| + a)^2 + b^2  =>  |V| = -a + sqrt(E^2 - b^2),  and V = |V| E / (|V| + W).
// The power it draws is S |V| / Vb (linear in |V|). The load end is at ~0.968 pu, inside
// [vminpu, vmaxpu].
TEST(DssCasesTest, ConstantCurrentLoadFollowsClosedForm) {
  auto session = solve_case("const_i_load.dss");
  const cplx s = cplx(1000e3, 480e3) / 3.0;
  const cplx z = kZs + cplx(2.5, 5);
  const cplx w = z * std::conj(s) / kE;
  const double vmag = -w.real() + std::sqrt(kE * kE - w.imag() * w.imag());
  expect_balanced(*session, "load", vmag * kE / (vmag + w));
  const cplx consumed = load_power_kva(*session);
  EXPECT_NEAR(consumed.real(), 1000.0 * vmag / kE, 1000.0 * kRelTol);
  EXPECT_NEAR(consumed.imag(), 480.0 * vmag / kE, 480.0 * kRelTol);
}

// (i) A kW-only edit keeps the pf of the last kW + kvar (OpenDSS, Load.pas
// TLoadObj.RecalcElementData): kW + kvar sets pf = kW/kVA * sign(kW kvar), a later kW-only
// edit gives kvar = kW sqrt(1/pf^2 - 1), negated for pf < 0. Constant Z (model=2), so each
// answer is the divider of (a), V = E / (1 + Z Y), with Y from the recomputed kvar.
//   kW=-300 kvar=200: pf = +0.832 (kvar > 0); then kW=-600: kvar = -600 * 200/300 = -400.
//   kW=900 kvar=-436: pf = -0.900 (kvar < 0); then kW=600:  kvar = -600 * 436/900.
// (The default pf 0.88 would give -323.8 and +323.8 kvar.)
TEST(DssCasesTest, KwOnlyEditKeepsThePowerFactorOfKwAndKvar) {
  const cplx z = kZs + cplx(2, 4);
  struct Step {
    std::vector<std::string> commands;
    cplx s_kva;
  };
  const std::vector<Step> steps = {
      {{"Edit Load.z kW=-600"}, {-600, -400}},
      {{"Edit Load.z kW=900 kvar=-436", "Edit Load.z kW=600"}, {600, -600 * 436.0 / 900.0}},
  };
  for (const Step& step : steps) {
    auto session = solve_case("kw_edit_keeps_pf.dss", step.commands);
    const cplx v = kE / (1.0 + z * wye_admittance(step.s_kva, 12.47));
    expect_balanced(*session, "load", v);
    // Constant Z: it draws the rated S times (|V| / V_rated)^2.
    const cplx want = step.s_kva * std::norm(v) / (kE * kE);
    const cplx consumed = load_power_kva(*session);
    EXPECT_NEAR(consumed.real(), want.real(), std::abs(want) * kRelTol);
    EXPECT_NEAR(consumed.imag(), want.imag(), std::abs(want) * kRelTol);
  }
}

// (j) A 50 Hz circuit (Set DefaultBaseFrequency=50 before New Circuit) takes a LineCode's
// reactances as 50 Hz values: OpenDSS sets a new LineCode's and Line's BaseFrequency to the
// circuit's (LineCode.pas InitPropertyValues, CktElement.pas constructor), so the frequency
// factor f/f_base is 1. The answer is the divider of (a), Z = Zs + 2 + j4 ohm; a 60 Hz base
// would have made it 2 + j3.33 (plus an earth-return term on R).
TEST(DssCasesTest, FiftyHertzLineCodeKeepsItsReactance) {
  auto session = solve_case("fifty_hz_line.dss");
  const cplx y = wye_admittance({900, 436}, 12.47);
  expect_balanced(*session, "load", kE / (1.0 + (kZs + cplx(2, 4)) * y));
}

}  // namespace
}  // namespace gridrl::powerflow
