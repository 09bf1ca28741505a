// Monitors (powerflow/monitors.h): modes 0, 1, 2, 3 and 6 sampled after every time step,
// written as OpenDSS's Export Monitors writes them, and compared with OpenDSS's own files and
// with the doubles they were rounded from (dss-python, tests/opendss/monitors_reference.py;
// skipped, saying why, when it is absent).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "../session_support.h"
#include "../test_support.h"
#include "common/error.h"
#include "model/pv_output.h"
#include "session/session.h"

namespace gridrl::powerflow {
namespace {

namespace ts = test_support;
using session::Session;

const std::vector<std::string> kMonitors = {
    "Set tolerance=1e-10 maxiterations=500",
    "New Monitor.vi element=Line.l1 terminal=2 mode=0",
    "New Monitor.pq Line.l1 1 mode=1",  // element and terminal given by position
    "New Monitor.pqr element=Line.l1 terminal=1 mode=1 ppolar=no",
    "New Monitor.tap element=Transformer.reg terminal=2 mode=2",
    "New Monitor.xf element=Transformer.reg terminal=2 mode=0 vipolar=no",
    "Set mode=daily stepsize=1s number=30 controlmode=time",
    "Solve",
};

// Every kind of Load and PVSystem of monitor_pc.dss in every mode and form, over a day of
// hourly steps (no Solve: the OpenDSS reference steps through it, gridrl's tests add one).
const std::vector<std::string> kPcMonitors = {
    "New Monitor.pv3 element=PVSystem.pv3 mode=0",
    "New Monitor.pv3p element=PVSystem.pv3 mode=1 ppolar=no",
    "New Monitor.pv3s element=PVSystem.pv3 mode=3",
    "New Monitor.pv1 element=PVSystem.pv1 mode=0 vipolar=no",
    "New Monitor.pv1s PVSystem.pv1 1 mode=3",
    "New Monitor.pvd element=PVSystem.pvd mode=1",
    "New Monitor.pvds element=PVSystem.pvd mode=3",
    "New Monitor.pvw element=PVSystem.pvw mode=1 ppolar=no",
    "New Monitor.pvws element=PVSystem.pvw mode=3",
    "New Monitor.home element=Load.home mode=1 ppolar=no",
    "New Monitor.homev element=Load.home mode=0",
    "New Monitor.d1 element=Load.d1 mode=0",
    "New Monitor.z1 element=Load.z1 mode=1",
    "New Monitor.c3 element=Load.c3 mode=0 vipolar=no",
    "Set tolerance=1e-10 maxiterations=500",
    "Set mode=daily stepsize=1h number=24 controlmode=time",
};

// OpenDSS's masks on modes 0 and 1 (sequences +16, magnitudes +32, one pair +64, one number
// +96) and residual=yes, on monitor_pc.dss's unbalanced three-phase lines, a three-phase wye
// load (four conductors), a one-phase PVSystem (no sequences: it has one phase) and a
// one-phase delta load, over a day of hourly steps.
const std::vector<std::string> kMaskMonitors = {
    "New Monitor.s16 element=Line.l2 mode=16",
    "New Monitor.s16r element=Line.l2 mode=16 vipolar=no residual=yes",
    "New Monitor.s17 element=Line.l1 mode=17",
    "New Monitor.s17r element=Line.l2 mode=17 ppolar=no",
    "New Monitor.m32 element=Line.l1 mode=32 residual=yes",
    "New Monitor.m32r element=Line.l2 mode=32 vipolar=no",
    "New Monitor.m33 element=Line.l2 mode=33 ppolar=no",
    "New Monitor.m48 element=Line.l2 mode=48",
    "New Monitor.m49 element=Line.l1 mode=49",
    "New Monitor.p64 element=Line.l2 mode=64",
    "New Monitor.p64r element=Line.l2 mode=64 vipolar=no",
    "New Monitor.p65 element=Line.l2 mode=65",
    "New Monitor.p65r element=Line.l2 mode=65 ppolar=no",
    "New Monitor.p80 element=Line.l2 mode=80",
    "New Monitor.p81 element=Line.l2 mode=81 ppolar=no",
    "New Monitor.n96 element=Line.l2 mode=96",
    "New Monitor.n97 element=Line.l2 mode=97",
    "New Monitor.n112 element=Line.l2 mode=112",
    "New Monitor.n113 element=Line.l2 mode=113",
    "New Monitor.res element=Line.l2 terminal=2 mode=0 residual=yes",
    "New Monitor.home16 element=Load.home mode=16",
    "New Monitor.home97 element=Load.home mode=97",
    "New Monitor.home64 element=Load.home mode=64 residual=yes",
    "New Monitor.pv1s element=PVSystem.pv1 mode=17",
    "New Monitor.pv1m element=PVSystem.pv1 mode=96",
    "New Monitor.d1 element=Load.d1 mode=65",
    "New Monitor.d1r element=Load.d1 mode=0 residual=yes",
    "New Monitor.home3 element=Load.home mode=3",  // a Load has no state variables
    "New Monitor.loss element=Line.l2 mode=9",     // losses, W and var
    "New Monitor.homeloss element=Load.home mode=9",
    "New Monitor.ends element=Line.l1 mode=11",  // both terminals' V and I
    "New Monitor.pv1all element=PVSystem.pv1 mode=11",
    "Set tolerance=1e-10 maxiterations=500",
    "Set mode=daily stepsize=1h number=24 controlmode=time",
};

std::vector<std::string> with_solve(std::vector<std::string> cmds) {
  cmds.push_back("Solve");
  return cmds;
}

std::unique_ptr<Session> run_monitors(const std::vector<std::string>& cmds) {
  return ts::run_dss_case("timed_regulator.dss", cmds);
}

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  for (const std::string& c : ts::split(line, ',')) out.push_back(ts::trim(c));
  return out;
}

const model::Monitor& monitor_named(const Session& s, const std::string& name) {
  const model::Monitor* m = const_cast<Session&>(s).circuit().monitors.find(name);
  if (m == nullptr) throw std::runtime_error("no Monitor." + name);
  return *m;
}

// Row `row` of mode-1 monitor `name`'s file: each conductor's kW and kvar (ppolar=no).
std::vector<cplx> powers_at(const Session& s, const std::string& name, size_t row) {
  const MonitorRecorder* m = const_cast<Session&>(s).monitors();
  for (size_t k = 0; k < m->size(); ++k) {
    if (m->name(k) != name) continue;
    const std::vector<std::string> c = cells(ts::split(m->csv(k), '\n').at(row));
    std::vector<cplx> out;
    for (size_t j = 2; j + 1 < c.size(); j += 2)
      out.emplace_back(std::stod(c[j]), std::stod(c[j + 1]));
    return out;
  }
  throw std::runtime_error("no Monitor." + name);
}

TEST(Monitors, EachModeRecordsItsChannelsAtEveryStep) {
  const auto s = run_monitors(kMonitors);
  const MonitorRecorder* m = s->monitors();
  ASSERT_NE(m, nullptr);
  ASSERT_EQ(m->size(), 5u);
  EXPECT_EQ(m->samples(), 30);
  EXPECT_EQ(m->file_name("timed_regulator", 0), "timed_regulator_Mon_vi_1.csv");
  const std::vector<std::string> vi = ts::split(m->csv(0), '\n');
  EXPECT_EQ(vi[0], "hour,t(sec),V1,VAngle1,V2,VAngle2,V3,VAngle3,I1,IAngle1,I2,IAngle2,I3,IAngle3");
  EXPECT_EQ(vi[1].rfind("0, 1.00000, ", 0), 0u) << vi[1];
  EXPECT_EQ(ts::split(m->csv(1), '\n')[0],
            "hour,t(sec),\"S1 (kVA)\",Ang1,\"S2 (kVA)\",Ang2,\"S3 (kVA)\",Ang3");
  // The tap monitor: 1.0 until the first tap at 26 s, then one step (0.2/32 pu) more each time.
  const std::vector<std::string> tap = ts::split(m->csv(3), '\n');
  EXPECT_EQ(tap[0], "hour,t(sec),\"Tap (pu)\"");
  EXPECT_EQ(cells(tap[25])[2], "1");
  EXPECT_EQ(cells(tap[26])[2], "1.00625");
  // Mode 0 in volts and amps: the load bus's phase-1 voltage is the power flow's.
  const std::vector<std::string> row30 = cells(vi[30]);
  const auto index = ts::node_index(s->powerflow().network());
  const double v_load1 =
      std::abs(s->powerflow().voltages()[static_cast<size_t>(index.at("load.1"))]);
  EXPECT_NEAR(std::stod(row30[2]), v_load1, 1e-5 * v_load1);
}

// A Load's and a PVSystem's channels are their models' currents at the solution: a constant-PQ
// load draws its shape's power, a PVSystem delivers its output (negative power into the
// terminal), the neutral carries the phases' currents back, and the state variables are the
// PVSystem's output and its InvControl's view of it.
TEST(Monitors, LoadAndPvChannelsAreTheirModelsAtTheSolution) {
  const auto s = ts::run_dss_case("monitor_pc.dss", with_solve(kPcMonitors));
  const MonitorRecorder* m = s->monitors();
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->samples(), 24);
  std::map<std::string, size_t> k_of;
  for (size_t k = 0; k < m->size(); ++k) k_of[m->name(k)] = k;
  EXPECT_EQ(ts::split(m->csv(k_of.at("pv3")), '\n')[0],
            "hour,t(sec),V1,VAngle1,V2,VAngle2,V3,VAngle3,V4,VAngle4,"
            "I1,IAngle1,I2,IAngle2,I3,IAngle3,I4,IAngle4");
  EXPECT_EQ(ts::split(m->csv(k_of.at("d1")), '\n')[0],
            "hour,t(sec),V1,VAngle1,V2,VAngle2,I1,IAngle1,I2,IAngle2");
  EXPECT_EQ(ts::split(m->csv(k_of.at("pvd")), '\n')[0],
            "hour,t(sec),\"S1 (kVA)\",Ang1,\"S2 (kVA)\",Ang2,\"S3 (kVA)\",Ang3");
  EXPECT_EQ(ts::split(m->csv(k_of.at("pv3s")), '\n')[0],
            "hour,t(sec),Irradiance,PanelkW,P_TFactor,Efficiency,Vreg,\"Vavg (DRC)\",volt-var,"
            "volt-watt,DRC,VV_DRC,watt-pf,watt-var,kW_out_desired,\"Grid voltage\",di/dt,it,"
            "\"it History\",\"Rated VDC\",\"Avg duty cycle\",\"Target (Amps)\",\"Series L\","
            "\"Max. Amps (phase)\"");
  // The last step (hour 24): the home load draws 0.52 x (1500 kW, 500 kvar), a third per phase
  // and nothing in its grounded neutral; at hour 12 pv3 delivers 0.95 of its 2000 kW Pmpp.
  const std::vector<cplx> home = powers_at(*s, "home", 24);
  ASSERT_EQ(home.size(), 4u);
  for (int p = 0; p < 3; ++p) {
    EXPECT_NEAR(home[p].real(), 0.52 * 1500 / 3, 1e-3);
    EXPECT_NEAR(home[p].imag(), 0.52 * 500 / 3, 1e-3);
  }
  EXPECT_EQ(home[3], cplx(0, 0));
  const std::vector<cplx> pv3 = powers_at(*s, "pv3p", 12);
  EXPECT_NEAR(pv3[0].real() + pv3[1].real() + pv3[2].real(), -1900, 1e-2);
  // Now, at the end of the day: currents into each conductor sum to zero, and the power into
  // the PV's terminal is minus its output.
  const PowerFlow& pf = const_cast<Session&>(*s).powerflow();
  std::vector<cplx> v, i;
  m->terminal(pf, k_of.at("pv3"), &v, &i);
  ASSERT_EQ(i.size(), 4u);
  EXPECT_LT(std::abs(i[0] + i[1] + i[2] + i[3]), 1e-12 * std::abs(i[0]) + 1e-15);
  const size_t pv3_index = const_cast<Session&>(*s).circuit().pvsystems.position("pv3");
  const int inj = pf.pv_injection(pv3_index);
  cplx s_kva(0, 0);
  for (size_t c = 0; c < 4; ++c) s_kva += v[c] * std::conj(i[c]) / 1000.0;
  EXPECT_NEAR(s_kva.real(), pf.injection_p_kw(inj), 1e-9);
  EXPECT_NEAR(s_kva.imag(), pf.injection_q_kvar(inj), 1e-9);
  // The delta PVSystem's state variables at hour 12: irradiance 0.9 x the sun shape's 0.95,
  // the P-T curve at 34 C (1 - 0.2 x 9 / 50), the panel's kW from both, and its kVDC in volts.
  const std::vector<std::string> noon = cells(ts::split(m->csv(k_of.at("pvds")), '\n')[12]);
  EXPECT_EQ(noon[2], "0.855");
  EXPECT_EQ(noon[4], "0.964");
  EXPECT_EQ(noon[3], "535.743");  // 0.855 x 650 x 0.964
  EXPECT_EQ(noon[19], "900");
}

// Row `row` of monitor `name`'s file, its cells.
std::vector<std::string> row_of(const Session& s, const std::string& name, size_t row) {
  const MonitorRecorder* m = const_cast<Session&>(s).monitors();
  for (size_t k = 0; k < m->size(); ++k) {
    if (m->name(k) == name) return cells(ts::split(m->csv(k), '\n').at(row));
  }
  throw std::runtime_error("no Monitor." + name);
}

TEST(Monitors, MasksNameTheirChannelsAsOpenDSSAndFollowFromTheTerminal) {
  const auto s = ts::run_dss_case("monitor_pc.dss", with_solve(kMaskMonitors));
  const MonitorRecorder* m = s->monitors();
  std::map<std::string, std::string> header;
  for (size_t k = 0; k < m->size(); ++k) header[m->name(k)] = ts::split(m->csv(k), '\n')[0];
  EXPECT_EQ(header["s16"],
            "hour,t(sec),V0,VAngle0,V1,VAngle1,V2,VAngle2,I0,IAngle0,I1,IAngle1,I2,IAngle2");
  EXPECT_EQ(header["s16r"],
            "hour,t(sec),V0.re,V0.im,V1.re,V1.im,V2.re,V2.im,VN.re,VN.im,"
            "I0.re,I0.im,I1.re,I1.im,I2.re,I2.im,IN.re,IN.im");
  EXPECT_EQ(header["s17r"],
            "hour,t(sec),\"P0 (kW)\",\"Q0 (kvar)\",\"P1 (kW)\",\"Q1 (kvar)\",\"P2 (kW)\","
            "\"Q2 (kvar)\"");
  EXPECT_EQ(header["m32"],
            "hour,t(sec),\"|V|1 (volts)\",\"|V|2 (volts)\",\"|V|3 (volts)\",\"|VN| (volts)\","
            "\"|I|1 (amps)\",\"|I|2 (amps)\",\"|I|3 (amps)\",\"|IN| (amps)\"");
  EXPECT_EQ(header["p64"], "hour,t(sec),V1,V1ang,I1,I1ang");
  EXPECT_EQ(header["p65"], "hour,t(sec),\"S1 (kVA)\",Ang");
  EXPECT_EQ(header["n96"], "hour,t(sec),V,I");
  EXPECT_EQ(header["n113"], "hour,t(sec),\"S1 (kVA)\"");
  EXPECT_EQ(header["pv1s"], "hour,t(sec),\"S1 (kVA)\",Ang1,\"S2 (kVA)\",Ang2");  // one phase
  EXPECT_EQ(header["home3"], "hour,t(sec)");
  EXPECT_EQ(header["loss"], "hour,t(sec),watts,vars");
  EXPECT_EQ(header["ends"],
            "hour,t(sec),V1T1,Deg,V2T1,Deg,V3T1,Deg,V1T2,Deg,V2T2,Deg,V3T2,Deg,"
            "I1T1,Deg,I2T1,Deg,I3T1,Deg,I1T2,Deg,I2T2,Deg,I3T2,Deg");
  // At noon, from l2's sending-end voltages and currents: the symmetrical components, the
  // residual (their sum over the phases), the total power three times the sequences' and the
  // sum of the phases' (kVA, angle) pairs.
  const auto s2 = ts::run_dss_case("monitor_pc.dss", kMaskMonitors);
  s2->interpreter().run_command("Set number=12", SourceLocation{"test", 0});
  s2->interpreter().run_command("Solve", SourceLocation{"test", 0});
  std::map<std::string, size_t> k_of;
  const MonitorRecorder* m2 = s2->monitors();
  for (size_t k = 0; k < m2->size(); ++k) k_of[m2->name(k)] = k;
  std::vector<cplx> v, i;
  m2->terminal(s2->powerflow(), k_of.at("s16r"), &v, &i);
  const cplx a = std::polar(1.0, 2 * M_PI / 3);
  const cplx v1 = (v[0] + a * v[1] + a * a * v[2]) / 3.0,
             i1 = (i[0] + a * i[1] + a * a * i[2]) / 3.0;
  const cplx v0 = (v[0] + v[1] + v[2]) / 3.0, v2 = (v[0] + a * a * v[1] + a * v[2]) / 3.0;
  const std::vector<std::string> r = row_of(*s2, "s16r", 12);
  const auto near = [](const std::string& cell, double x) {
    EXPECT_NEAR(std::stod(cell), x, 1e-5 * std::max(1.0, std::fabs(x))) << cell << " vs " << x;
  };
  near(r[2], v0.real());
  near(r[5], v1.imag());
  near(r[6], v2.real());
  near(r[8], (v0 + v1 + v2).real());  // the residual of the sequences, as OpenDSS sums them
  near(r[12], i1.real());
  const std::vector<std::string> pos = row_of(*s2, "p81", 12);
  near(pos[2], 3 * (v1 * std::conj(i1)).real() / 1000);
  near(pos[3], 3 * (v1 * std::conj(i1)).imag() / 1000);
  const std::vector<std::string> mag = row_of(*s2, "n112", 12);
  near(mag[2], std::abs(v1));
  near(mag[3], std::abs(i1));
  double kva = 0, angles = 0, vmean = 0;
  for (int p = 0; p < 3; ++p) {
    const cplx sp = v[p] * std::conj(i[p]) / 1000.0;
    kva += std::abs(sp);
    angles += std::arg(sp) * 180 / M_PI;
    vmean += std::abs(v[p]) / 3;
  }
  const std::vector<std::string> sum = row_of(*s2, "p65", 12);
  near(sum[2], kva);
  near(sum[3], angles);
  near(row_of(*s2, "n97", 12)[2], kva);
  near(row_of(*s2, "n113", 12)[2], 3 * std::abs(v1 * std::conj(i1)) / 1000);
  near(row_of(*s2, "n96", 12)[2], vmean);
}

TEST(Monitors, BadMonitorsAreErrorsNamingTheDefinition) {
  auto error_of = [](const std::vector<std::string>& cmds) {
    return ts::dss_case_error("timed_regulator.dss", cmds);
  };
  const std::string flicker = error_of({"New Monitor.m element=Line.l1 mode=4"});
  EXPECT_NE(flicker.find("x.dss:100"), std::string::npos) << flicker;
  EXPECT_NE(flicker.find("mode=4"), std::string::npos) << flicker;
  EXPECT_NE(error_of({"New Monitor.m element=Line.l1 mode=128"}).find("mode=128"),
            std::string::npos);
  EXPECT_NE(error_of({"New Monitor.m element=Line.l1 mode=21"}).find("mode=21"),
            std::string::npos);  // 16 + 5
  // Powers, magnitudes only, with the residual: OpenDSS writes a value it never computed.
  const std::string unset =
      error_of({"New Monitor.m element=Line.l1 mode=33 residual=yes", "Set mode=daily", "Solve"});
  EXPECT_NE(unset.find("residual=yes with mode=33"), std::string::npos) << unset;
  const std::string missing =
      error_of({"New Monitor.m element=Line.nope", "Set mode=daily", "Solve"});
  EXPECT_NE(missing.find("Monitor.m: element 'line.nope' does not exist"), std::string::npos)
      << missing;
  const std::string no_pv =
      error_of({"New Monitor.m element=PVSystem.nope", "Set mode=daily", "Solve"});
  EXPECT_NE(no_pv.find("'pvsystem.nope' does not exist"), std::string::npos) << no_pv;
  const std::string other =
      error_of({"New Monitor.m element=Vsource.source", "Set mode=daily", "Solve"});
  EXPECT_NE(other.find("x.dss:100"), std::string::npos) << other;
  EXPECT_NE(other.find("is not supported"), std::string::npos) << other;
  const std::string state =
      error_of({"New Monitor.m element=Line.l1 mode=3", "Set mode=daily", "Solve"});
  EXPECT_NE(state.find("is not a PVSystem or a Load (mode 3"), std::string::npos) << state;
  const std::string terminal =
      error_of({"New Monitor.m element=Load.feeder terminal=2", "Set mode=daily", "Solve"});
  EXPECT_NE(terminal.find("load.feeder has no terminal 2"), std::string::npos) << terminal;
  const std::string disabled = error_of(
      {"New Monitor.m element=Load.feeder", "Load.feeder.enabled=no", "Set mode=daily", "Solve"});
  EXPECT_NE(disabled.find("load.feeder is disabled"), std::string::npos) << disabled;
  const std::string dyn =
      ts::dss_case_error("monitor_pc.dss", {"New Monitor.m element=PVSystem.pv3 mode=3",
                                            "PVSystem.pv3.DynamicEq=x", "Set mode=daily", "Solve"});
  EXPECT_NE(dyn.find("x.dss:100"), std::string::npos) << dyn;
  EXPECT_NE(dyn.find("DynamicEq=x"), std::string::npos) << dyn;
  // A snapshot study never samples, so a Monitor gridrl cannot record does not stop it.
  EXPECT_EQ(error_of({"New Monitor.m element=Line.l1 mode=3", "Solve"}), "");
}

// tests/opendss/monitors_reference.py's exit status: OpenDSS's exported files into `dir`, and
// with `steps` > 0 the doubles of every step into `dir`.raw (3: dss-python is absent).
int run_reference(const std::string& script, const std::vector<std::string>& cmds,
                  const std::string& dir, int steps) {
  std::filesystem::remove_all(dir);
  std::string args = "--out " + ts::shell_quote(dir);
  if (steps > 0)
    args += " --steps " + std::to_string(steps) + " --raw " + ts::shell_quote(dir + ".raw");
  return ts::run_opendss_reference("monitors_reference.py", script, cmds, args, dir + ".err");
}

void remove_reference(const std::string& dir) {
  std::filesystem::remove_all(dir);
  std::filesystem::remove(dir + ".err");
  std::filesystem::remove(dir + ".raw");
}

// Half a unit in the last of the 6 significant digits OpenDSS prints (%-.6g): how far a
// printed value can be from the single it was printed from.
double half_unit(double x) {
  return x == 0 ? 0.0 : 0.5 * std::pow(10.0, std::floor(std::log10(std::fabs(x))) - 5);
}

// Relative rounding of a double to single (2^-24), twice: each side was rounded once.
constexpr double kSingle = 2 * 6e-8;
// What two solutions converged to 1e-10 may differ by, relative to the largest value of the
// same quantity in the row: round-off of that size (a PV system's kW at night, a balanced
// neutral's current) is compared against it, not against itself.
constexpr double kSolution = 1e-9;

// One (magnitude, angle in degrees) or (re, im) pair of printed cells, and how far its value
// can be off from printing alone.
struct PrintedPair {
  cplx z;
  double printing = 0;
};

PrintedPair printed_pair(const std::string& a, const std::string& b, bool polar) {
  const double x = std::stod(a), y = std::stod(b);
  if (!polar) return {cplx(x, y), std::hypot(half_unit(x), half_unit(y))};
  return {std::polar(x, y * M_PI / 180.0),
          half_unit(x) + std::fabs(x) * half_unit(y) * M_PI / 180.0};
}

// Compares one row of a gridrl file with OpenDSS's, cell by cell to their printed digits:
// modes 0 and 1 as complex pairs (V and I of mode 0 each against their own largest), the
// others (taps, state variables, capacitor steps) one value at a time.
void expect_row_matches(const model::Monitor& mon, const std::vector<std::string>& ref,
                        const std::vector<std::string>& got, const std::string& where) {
  ASSERT_EQ(got.size(), ref.size()) << where;
  EXPECT_EQ(got[0], ref[0]) << where;
  EXPECT_EQ(got[1], ref[1]) << where;
  const int mode = mon.base_mode() == 11 ? 0 : mon.base_mode();  // 11: mode 0's pairs
  const bool singles = (mon.mode & 32) != 0 && mode <= 1;        // magnitudes only (+32, +96)
  if ((mode != 0 && mode != 1) || singles) {
    // Magnitudes of V then I (mode 0) or powers, each against the largest of its group.
    const size_t groups = mode == 0 ? 2 : 1, count = ref.size() - 2;
    for (size_t c = 2; c < ref.size(); ++c) {
      double largest = 0;
      if (mode == 0 || mode == 1) {
        const size_t g = (c - 2) * groups / count;
        for (size_t d = 2 + g * count / groups; d < 2 + (g + 1) * count / groups; ++d) {
          largest = std::max(largest, std::fabs(std::stod(ref[d])));
        }
      }
      const double x = std::stod(ref[c]), y = std::stod(got[c]);
      EXPECT_LE(std::fabs(y - x),
                half_unit(x) + half_unit(y) + kSingle * std::fabs(x) + kSolution * largest)
          << where << " channel " << c - 1 << ": " << got[c] << " vs OpenDSS " << ref[c];
    }
    return;
  }
  const bool polar = mode == 0 ? mon.vi_polar : mon.p_polar;
  const size_t pairs = (ref.size() - 2) / 2;
  const size_t groups = mode == 0 ? 2 : 1;  // V then I, or powers
  for (size_t g = 0; g < groups; ++g) {
    const size_t first = g * pairs / groups, last = (g + 1) * pairs / groups;
    double largest = 0;
    for (size_t p = first; p < last; ++p) {
      largest = std::max(largest, std::abs(printed_pair(ref[2 + 2 * p], ref[3 + 2 * p], polar).z));
    }
    for (size_t p = first; p < last; ++p) {
      const PrintedPair a = printed_pair(ref[2 + 2 * p], ref[3 + 2 * p], polar);
      const PrintedPair b = printed_pair(got[2 + 2 * p], got[3 + 2 * p], polar);
      EXPECT_LE(std::abs(b.z - a.z),
                a.printing + b.printing + kSingle * std::abs(a.z) + kSolution * largest)
          << where << " channels " << 2 * p + 1 << "-" << 2 * p + 2 << ": " << got[2 + 2 * p]
          << ", " << got[3 + 2 * p] << " vs OpenDSS " << ref[2 + 2 * p] << ", " << ref[3 + 2 * p];
    }
  }
}

// Every Monitor's file against the one OpenDSS exported into `dir`.
void expect_files_match(const Session& s, const std::string& dir) {
  const MonitorRecorder* m = const_cast<Session&>(s).monitors();
  ASSERT_NE(m, nullptr);
  for (size_t k = 0; k < m->size(); ++k) {
    const std::string file =
        dir + "/" + m->file_name(const_cast<Session&>(s).circuit().name_as_written, k);
    const std::vector<std::string> ref = ts::read_lines(file);
    const std::vector<std::string> got = ts::split(m->csv(k), '\n');
    ASSERT_GE(ref.size(), 2u) << file;
    ASSERT_EQ(got.size(), ref.size()) << file;
    EXPECT_EQ(got[0], ref[0]) << "header of " << file;
    for (size_t row = 1; row < ref.size(); ++row) {
      expect_row_matches(monitor_named(s, m->name(k)), cells(ref[row]), cells(got[row]),
                         file + " row " + std::to_string(row));
    }
  }
}

// The doubles of one step: per Monitor, its terminal's V and I and (PVSystems) state variables.
struct StepValues {
  std::map<std::string, std::vector<cplx>> v, i;  // the monitored terminal's
  std::map<std::string, int> terminal;
  std::map<std::string, std::vector<double>> vars;
};

// Records gridrl's doubles at every step of the Solve `s` is about to run.
void record_steps(Session* s, std::vector<StepValues>* steps) {
  s->on_step = [s, steps](const TimeStep&, PowerFlow& pf) {
    const MonitorRecorder* m = s->monitors();
    StepValues now;
    for (size_t k = 0; k < m->size(); ++k) {
      const model::Monitor& mon = monitor_named(*s, m->name(k));
      m->terminal(pf, k, &now.v[mon.name], &now.i[mon.name]);
      now.terminal[mon.name] = mon.terminal;
      const size_t dot = mon.element.find('.');
      if (mon.element.substr(0, dot) == "pvsystem") {
        const model::PVSystem* pv = s->circuit().pvsystems.find(mon.element.substr(dot + 1));
        now.vars[mon.name] = model::pv_variables(*pv, s->circuit());
      }
    }
    steps->push_back(now);
  };
}

std::vector<double> raw_numbers(const std::vector<std::string>& f) {
  std::vector<double> out;
  for (size_t c = 3; c < f.size(); ++c) out.push_back(std::stod(f[c]));
  return out;
}

// gridrl's doubles against OpenDSS's (monitors_reference.py --raw): voltages to 1e-6 of the
// terminal's largest, currents likewise, state variables to 1e-6 (relative above 1).
void expect_steps_match(const std::vector<StepValues>& steps, const std::string& raw_file) {
  size_t compared = 0;
  for (const std::string& line : ts::read_lines(raw_file)) {
    const std::vector<std::string> f = ts::split(line, ',');
    const size_t step = std::stoul(f.at(0));
    ASSERT_LE(step, steps.size()) << raw_file;
    const StepValues& got = steps[step - 1];
    const std::string& name = f.at(1);
    const std::string where = "Monitor." + name + " step " + f[0] + " " + f.at(2);
    std::vector<double> ref = raw_numbers(f);
    if (f[2] == "vars") {
      if (got.vars.count(name) == 0) continue;  // a Load's: OpenDSS has none
      const std::vector<double>& x = got.vars.at(name);
      ASSERT_EQ(x.size(), ref.size()) << where;
      for (size_t c = 0; c < x.size(); ++c) {
        EXPECT_NEAR(x[c], ref[c], 1e-6 * std::max(1.0, std::fabs(ref[c]))) << where << " " << c;
      }
      ++compared;
      continue;
    }
    const std::vector<cplx>& z = (f[2] == "V" ? got.v : got.i).at(name);
    if (ref.size() > 2 * z.size()) {  // OpenDSS gives every terminal's: the monitored one's
      const auto first = static_cast<long>(2 * z.size()) * (got.terminal.at(name) - 1);
      ASSERT_LE(static_cast<size_t>(first) + 2 * z.size(), ref.size()) << where;
      ref = std::vector<double>(ref.begin() + first,
                                ref.begin() + first + static_cast<long>(2 * z.size()));
    }
    ASSERT_EQ(2 * z.size(), ref.size()) << where;
    double largest = 0;
    for (size_t c = 0; c < z.size(); ++c) largest = std::max(largest, std::abs(z[c]));
    for (size_t c = 0; c < z.size(); ++c) {
      EXPECT_LE(std::abs(z[c] - cplx(ref[2 * c], ref[2 * c + 1])), 1e-6 * largest)
          << where << " conductor " << c + 1 << ": " << z[c] << " vs OpenDSS " << ref[2 * c] << ", "
          << ref[2 * c + 1];
    }
    ++compared;
  }
  EXPECT_GT(compared, 0u) << raw_file;
}

// What monitors_reference.py wrote on stderr.
std::string reference_error(const std::string& dir) { return ts::joined_lines(dir + ".err", "\n"); }

// `script` then `cmds` and a Solve of `steps` steps in gridrl against OpenDSS's files and
// doubles in `dir` (run_reference with as many steps), which it then removes.
void expect_day_matches(const std::string& script, const std::vector<std::string>& cmds,
                        const std::string& dir, size_t steps) {
  auto s = ts::run_dss_case(script, cmds);
  std::vector<StepValues> got;
  record_steps(s.get(), &got);
  s->interpreter().run_command("Solve", SourceLocation{"test", 0});
  ASSERT_EQ(got.size(), steps);
  expect_files_match(*s, dir);
  expect_steps_match(got, dir + ".raw");
  remove_reference(dir);
}

TEST(MonitorsOpenDSS, ExportedFilesMatchOpenDSSsToTheirPrintedDigits) {
  const std::string dir = ::testing::TempDir() + "/gridrl_mon_" + std::to_string(::getpid());
  const int rc = run_reference(ts::dss_case_path("timed_regulator.dss"), kMonitors, dir, 0);
  if (rc == 3) GRIDRL_SKIP_DATA_TEST("OpenDSS (dss-python) is absent");
  ASSERT_EQ(rc, 0) << reference_error(dir);
  expect_files_match(*run_monitors(kMonitors), dir);
  remove_reference(dir);
}

// Every mask and the residual (kMaskMonitors) over a day: the files to their printed digits.
TEST(MonitorsOpenDSS, MaskedMonitorsMatchOpenDSSOverADay) {
  const std::string dir = ::testing::TempDir() + "/gridrl_mon_mask_" + std::to_string(::getpid());
  const int rc = run_reference(ts::dss_case_path("monitor_pc.dss"), kMaskMonitors, dir, 24);
  if (rc == 3) GRIDRL_SKIP_DATA_TEST("OpenDSS (dss-python) is absent");
  ASSERT_EQ(rc, 0) << reference_error(dir);
  expect_day_matches(ts::dss_case_path("monitor_pc.dss"), kMaskMonitors, dir, 24);
}

// Loads (wye constant PQ, one-phase delta constant |I|, one-phase constant Z, CVR) and PVSystems
// (three-phase wye and delta, one-phase; under volt-var, volt-watt and VV_VW) in modes 0, 1
// and 3 over a day: the files to their printed digits, the doubles behind them to 1e-6.
TEST(MonitorsOpenDSS, LoadAndPvMonitorsMatchOpenDSSOverADay) {
  const std::string dir = ::testing::TempDir() + "/gridrl_mon_pc_" + std::to_string(::getpid());
  const int rc = run_reference(ts::dss_case_path("monitor_pc.dss"), kPcMonitors, dir, 24);
  if (rc == 3) GRIDRL_SKIP_DATA_TEST("OpenDSS (dss-python) is absent");
  ASSERT_EQ(rc, 0) << reference_error(dir);
  expect_day_matches(ts::dss_case_path("monitor_pc.dss"), kPcMonitors, dir, 24);
}

// The IEEE 13-node feeder on a daily demand shape with its regulators in time mode, a
// three-phase PVSystem at 675 and a one-phase one at 611 under volt-var: the delta, wye,
// constant-Z and constant-|I| loads and both PVSystems, files and doubles.
TEST(MonitorsOpenDSS, Ieee13LoadsAndPvSystemsMatchOpenDSS) {
  GRIDRL_SHARED_PATH_OR_SKIP(feeder, "feeders/13Bus/IEEE13Nodeckt.dss");
  const std::vector<std::string> cmds = {
      "New LoadShape.demand npts=24 interval=1 mult=[0.5 0.45 0.42 0.4 0.42 0.5 0.62 0.72 0.8 "
      "0.85 0.88 0.9 0.91 0.92 0.94 0.97 1.0 1.05 1.1 1.08 1.0 0.85 0.65 0.52]",
      "New LoadShape.sun npts=24 interval=1 mult=[0 0 0 0 0 0.05 0.15 0.3 0.5 0.7 0.85 0.95 1.0 "
      "0.95 0.85 0.7 0.5 0.3 0.15 0.05 0 0 0 0]",
      "BatchEdit Load..* daily=demand",
      "New PVSystem.pv675 phases=3 bus1=675 kV=4.16 kVA=900 Pmpp=800 irradiance=1 daily=sun",
      "New PVSystem.pv611 phases=1 bus1=611.3 kV=2.4 kVA=150 Pmpp=140 irradiance=1 daily=sun",
      "New XYCurve.vv npts=4 xarray=[0.5 0.95 1.05 1.5] yarray=[1 0 0 -1]",
      "New InvControl.vv mode=voltvar vvc_curve1=vv",
      "New Monitor.l671 element=Load.671 mode=0",
      "New Monitor.l671p element=Load.671 mode=1 ppolar=no",
      "New Monitor.l692 element=Load.692 mode=0",
      "New Monitor.l646 element=Load.646 mode=1",
      "New Monitor.l652 element=Load.652 mode=0 vipolar=no",
      "New Monitor.l611 element=Load.611 mode=1 ppolar=no",
      "New Monitor.pv675 element=PVSystem.pv675 mode=0",
      "New Monitor.pv675p element=PVSystem.pv675 mode=1 ppolar=no",
      "New Monitor.pv611s element=PVSystem.pv611 mode=3",
      "Set tolerance=1e-10 maxiterations=500",
      "Set mode=daily stepsize=1h number=24 controlmode=time",
  };
  const std::string dir = ::testing::TempDir() + "/gridrl_mon_13_" + std::to_string(::getpid());
  const int rc = run_reference(feeder, cmds, dir, 24);
  if (rc == 3) GRIDRL_SKIP_DATA_TEST("OpenDSS (dss-python) is absent");
  ASSERT_EQ(rc, 0) << reference_error(dir);
  expect_day_matches(feeder, cmds, dir, 24);
}

}  // namespace
}  // namespace gridrl::powerflow
