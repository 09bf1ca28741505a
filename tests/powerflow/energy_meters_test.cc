// EnergyMeters (powerflow/energy_meters.h, meter_zones.h): a hand-made case with its numbers
// derived here, bad input, and every register of every meter against OpenDSS itself
// (dss-python, tests/opendss/meters_reference.py; skipped, saying why, when it is absent),
// together with OpenDSS's own Export Meters file.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "../session_support.h"
#include "../test_support.h"
#include "common/error.h"
#include "session/session.h"

namespace gridrl::powerflow {
namespace {

namespace ts = test_support;
using session::Session;

double reg(Session& s, const std::string& name) {
  const EnergyMeterRecorder* m = s.meters();
  if (m == nullptr) throw Error("no meters");
  const std::vector<std::string>& names = m->register_names(0);
  for (size_t k = 0; k < names.size(); ++k) {
    if (names[k] == name) return m->registers(0)[k];
  }
  throw Error("no register " + name);
}

// meter_line.dss by hand: a 1000 V source behind R_s = 0.1 ohm, a line of R = 0.4 ohm, a
// P = 100 kW unity-pf constant-power load. The current is real: P = (1000 - (R_s + R) I) I, so
// I = (1000 - sqrt(1000^2 - 4 (R_s + R) P)) / (2 (R_s + R)) = 105.57 A; the load sees
// V = 1000 - 0.5 I = 947.2 V (0.947 pu: below NormVminpu 0.95, above EmergVminpu 0.90).
struct HandLine {
  double i = 0, v_load = 0, loss_kw = 0, p_in_kw = 0, overload = 0;
  HandLine() {
    const double r = 0.5, p = 100e3;
    i = (1000 - std::sqrt(1000.0 * 1000.0 - 4 * r * p)) / (2 * r);
    v_load = 1000 - r * i;
    loss_kw = i * i * 0.4 / 1000;
    p_in_kw = 100 + loss_kw;
    overload = i / 80 - 1;  // normamps=80: the line is 32% over its rating
  }
};

const std::vector<std::string> kDaily = {"Set tolerance=1e-12 maxiterations=500", "Set mode=daily",
                                         "Solve"};

TEST(EnergyMeters, HandMadeLineMatchesItsHandDerivation) {
  const HandLine h;
  auto s = ts::run_dss_case(ts::dss_case_path("meter_line.dss"), kDaily);
  ASSERT_NE(s->meters(), nullptr);
  EXPECT_EQ(s->meters()->samples(), 24);
  const double tol = 1e-9;
  // 24 Euler steps of 1 h at constant power.
  EXPECT_NEAR(reg(*s, "kWh"), 24 * h.p_in_kw, tol * 24 * h.p_in_kw);
  EXPECT_NEAR(reg(*s, "Max kW"), h.p_in_kw, tol * h.p_in_kw);
  EXPECT_NEAR(reg(*s, "Max kVA"), h.p_in_kw, 1e-6);
  EXPECT_NEAR(reg(*s, "kvarh"), 0, 1e-6);
  EXPECT_NEAR(reg(*s, "Zone kWh"), 2400, tol * 2400);
  EXPECT_NEAR(reg(*s, "Zone Max kW"), 100, tol * 100);
  // Losses I^2 R of the line only (the source impedance is upstream of the meter).
  EXPECT_NEAR(reg(*s, "Zone Losses kWh"), 24 * h.loss_kw, tol * 24 * h.loss_kw);
  EXPECT_NEAR(reg(*s, "Load Losses kWh"), 24 * h.loss_kw, tol * 24 * h.loss_kw);
  EXPECT_NEAR(reg(*s, "Line Losses"), 24 * h.loss_kw, tol * 24 * h.loss_kw);
  EXPECT_NEAR(reg(*s, "1- and 2-phase Line Losses"), 24 * h.loss_kw, tol * 24 * h.loss_kw);
  EXPECT_EQ(reg(*s, "3-phase Line Losses"), 0);
  EXPECT_EQ(reg(*s, "No Load Losses kWh"), 0);
  EXPECT_NEAR(reg(*s, "Zone Max kW Losses"), h.loss_kw, tol * h.loss_kw);
  // Over normamps: the excess share 1 - 1/(1 + overload) of the power in; the load below it
  // is unserved in proportion to the overload, which takes precedence over its low voltage.
  const double excess_kw = h.p_in_kw * (1 - 1 / (1 + h.overload));
  EXPECT_NEAR(reg(*s, "Overload kWh Normal"), 24 * excess_kw, tol * 24 * excess_kw);
  EXPECT_EQ(reg(*s, "Overload kWh Emerg"), 0);  // emergamps 600
  EXPECT_NEAR(reg(*s, "Load EEN"), 24 * 100 * h.overload, tol * 2400 * h.overload);
  EXPECT_EQ(reg(*s, "Load UE"), 0);
  // One voltage base (the line's from-bus, 1 kV), named line to line.
  EXPECT_NEAR(reg(*s, "1.73 kV Losses"), 24 * h.loss_kw, tol * 24 * h.loss_kw);
  EXPECT_NEAR(reg(*s, "1.73 kV Load Energy"), 2400, tol * 2400);
  EXPECT_EQ(s->meters()->register_names(0)[33], "Aux1");
}

TEST(EnergyMeters, LowVoltageWithoutOverloadIsUnservedInProportion) {
  const HandLine h;
  auto s = ts::run_dss_case(ts::dss_case_path("meter_line.dss"),
                            {"Line.l1.normamps=400", kDaily[0], kDaily[1], kDaily[2]});
  const double vpu = h.v_load / 1000;
  const double een = (0.95 - vpu) / (0.95 - 0.90);  // TLoadObj.ExceedsNormal
  EXPECT_NEAR(reg(*s, "Load EEN"), 24 * 100 * een, 1e-9 * 2400 * een);
  EXPECT_EQ(reg(*s, "Overload kWh Normal"), 0);
  // Option Total: all of the load counts, not its excess.
  auto t = ts::run_dss_case(
      ts::dss_case_path("meter_line.dss"),
      {"Line.l1.normamps=400", "EnergyMeter.head.option=[T]", kDaily[0], kDaily[1], kDaily[2]});
  EXPECT_NEAR(reg(*t, "Load EEN"), 2400, 1e-9 * 2400);
}

TEST(EnergyMeters, TrapezoidalIntegrationAndResets) {
  const HandLine h;
  // The trapezoid starts at the second sample: 23 intervals of the constant power.
  auto s = ts::run_dss_case(ts::dss_case_path("meter_line.dss"),
                            {kDaily[0], kDaily[1], "Set trapezoidal=yes", "Solve"});
  EXPECT_NEAR(reg(*s, "kWh"), 23 * h.p_in_kw, 1e-9 * 23 * h.p_in_kw);
  // A second Solve continues; Set Mode= resets (drag hands to OpenDSS's -1e50).
  s->interpreter().run_command("Solve", SourceLocation{"test", 0});
  EXPECT_NEAR(reg(*s, "kWh"), 47 * h.p_in_kw, 1e-9 * 47 * h.p_in_kw);
  s->interpreter().run_command("Set mode=daily", SourceLocation{"test", 0});
  EXPECT_EQ(reg(*s, "kWh"), 0);
  EXPECT_EQ(reg(*s, "Max kW"), -1e50);
  // An edit rebuilds the power flow but keeps the registers; Reset and action=clear reset.
  s->interpreter().run_command("Set number=2", SourceLocation{"test", 0});
  s->interpreter().run_command("Solve", SourceLocation{"test", 0});  // Euler again
  s->interpreter().run_command("Load.p.kw=100", SourceLocation{"test", 0});
  s->interpreter().run_command("Solve", SourceLocation{"test", 0});
  EXPECT_NEAR(reg(*s, "kWh"), 4 * h.p_in_kw, 1e-9 * 4 * h.p_in_kw);
  s->interpreter().run_command("EnergyMeter.head.action=clear", SourceLocation{"test", 0});
  EXPECT_EQ(reg(*s, "kWh"), 0);
  s->interpreter().run_command("Solve", SourceLocation{"test", 0});
  s->interpreter().run_command("Reset Meters", SourceLocation{"test", 0});
  EXPECT_EQ(reg(*s, "Zone kWh"), 0);
  // Duty cycles do not sample the meters (TSolutionObj.Set_Mode), unless asked to.
  s->interpreter().run_command("Set mode=duty number=3", SourceLocation{"test", 0});
  s->interpreter().run_command("Solve", SourceLocation{"test", 0});
  EXPECT_EQ(reg(*s, "Zone kWh"), 0);
  s->interpreter().run_command("Set SampleEnergyMeters=yes", SourceLocation{"test", 0});
  s->interpreter().run_command("Solve", SourceLocation{"test", 0});
  EXPECT_NEAR(reg(*s, "Zone kWh"), 3 * 100.0 / 3600, 1e-9);
}

TEST(EnergyMeters, BadMetersAreErrorsNamingFileAndLine) {
  auto error_of = [](const std::vector<std::string>& cmds) {
    return ts::dss_case_error("meter_line.dss", cmds);
  };
  const std::string missing = error_of({"New EnergyMeter.m element=Line.nope"});
  EXPECT_NE(missing.find("x.dss:100"), std::string::npos) << missing;
  EXPECT_NE(missing.find("'Line.nope' does not exist"), std::string::npos) << missing;
  const std::string load = error_of({"New EnergyMeter.m element=Load.p"});
  EXPECT_NE(load.find("x.dss:100"), std::string::npos) << load;
  EXPECT_NE(load.find("is not supported"), std::string::npos) << load;
  const std::string terminal =
      error_of({"New EnergyMeter.m element=Line.l1 terminal=3", "Set mode=daily", "Solve"});
  EXPECT_NE(terminal.find("x.dss:100"), std::string::npos) << terminal;
  EXPECT_NE(terminal.find("has no terminal 3"), std::string::npos) << terminal;
  const std::string zone = error_of({"New EnergyMeter.m element=Line.l1 zonelist=[Line.l1]"});
  EXPECT_NE(zone.find("zonelist is not supported"), std::string::npos) << zone;
  const std::string action = error_of({"EnergyMeter.head.action=save"});
  EXPECT_NE(action.find("action=save"), std::string::npos) << action;
  const std::string sample = error_of({"Solve", "Sample"});
  EXPECT_NE(sample.find("x.dss:101"), std::string::npos) << sample;
  const std::string series =
      error_of({"New Capacitor.c phases=1 bus1=load.1 bus2=far.1 kvar=10 kv=1",
                "New Load.far phases=1 bus1=far.1 kv=1 kw=1", "Set mode=daily", "Solve"});
  EXPECT_NE(series.find("Capacitor.c (a series capacitor or reactor)"), std::string::npos)
      << series;
  // A snapshot study never samples, so it does not trace the zones.
  EXPECT_EQ(error_of({"New EnergyMeter.m element=Line.l1 terminal=3", "Solve"}), "");
}

// ---- against OpenDSS ----

struct Reference {
  std::vector<std::string> meters, names;  // per row
  std::vector<double> values;
  std::vector<std::string> export_lines;
  bool ran = false;
  std::string why;  // skipped or failed
};

Reference opendss_meters(const std::string& script, const std::vector<std::string>& cmds,
                         const std::string& dir, const std::string& export_file) {
  Reference ref;
  std::filesystem::remove_all(dir);
  const int rc = ts::run_opendss_reference("meters_reference.py", script, cmds,
                                           "--out " + ts::shell_quote(dir), dir + ".err");
  ref.why = ts::joined_lines(dir + ".err", " ");
  std::filesystem::remove(dir + ".err");
  if (rc == 3) return ref;
  if (rc != 0) {
    ADD_FAILURE() << "meters_reference.py failed: " << ref.why;
    return ref;
  }
  for (const std::string& line : ts::read_lines(dir + "/registers.csv")) {
    const std::vector<std::string> c = ts::split(line, ',');
    if (c.size() < 4) continue;
    ref.meters.push_back(c[0]);
    ref.names.push_back(c[2]);
    ref.values.push_back(std::stod(c[3]));
  }
  ref.export_lines = ts::read_lines(dir + "/" + export_file);
  std::filesystem::remove_all(dir);
  ref.ran = true;
  return ref;
}

struct Agreement {
  double max_rel = 0;
  std::string worst;
  int registers = 0;
  bool skipped = false;
};

// Every register of every meter, relative to its magnitude. A loss is the difference of the
// powers at a branch's terminals, so its rounding is relative to what flows through: the IEEE
// 123 regulators' 0.000592 kWh of losses (60,000 kWh through the meter) differ by 1.4e-8 kWh,
// 2e-13 of the energy they are the difference of, between two solutions that agree to 1e-10
// pu. Registers are therefore compared relative to max(|value|, 1e-6 x the meter's |kWh|,
// 1e-3): a difference below 1e-12 of the metered energy counts as agreement.
Agreement compare_meters(const std::string& script, const std::vector<std::string>& cmds) {
  Agreement a;
  const std::string dir = ::testing::TempDir() + "/gridrl_meters_" + std::to_string(::getpid());
  auto s = ts::run_dss_case(script, cmds);
  const EnergyMeterRecorder* m = s->meters();
  if (m == nullptr) {
    ADD_FAILURE() << "gridrl sampled no meter";
    return a;
  }
  const model::Circuit& c = s->circuit();
  const std::string file = EnergyMeterRecorder::file_name(c.name_as_written);
  const Reference ref = opendss_meters(script, cmds, dir, file);
  if (!ref.ran) {
    a.skipped = true;
    a.worst = ref.why;
    return a;
  }
  size_t row = 0;
  for (size_t k = 0; k < m->size(); ++k) {
    for (size_t r = 0; r < m->register_names(k).size(); ++r, ++row) {
      if (row >= ref.values.size()) {
        ADD_FAILURE() << "OpenDSS has fewer registers";
        return a;
      }
      EXPECT_EQ(ts::lower(ref.meters[row]), m->name(k));
      EXPECT_EQ(ref.names[row], m->register_names(k)[r]) << "register " << r + 1;
      const double x = ref.values[row], y = m->registers(k)[r];
      const double through = 1e-6 * std::fabs(m->registers(k)[0]);
      const double rel = std::fabs(y - x) / std::max({std::fabs(x), through, 1e-3});
      ++a.registers;
      if (rel > a.max_rel) {
        a.max_rel = rel;
        a.worst = m->name(k) + " '" + m->register_names(k)[r] + "' gridrl " + std::to_string(y) +
                  " OpenDSS " + std::to_string(x);
      }
    }
  }
  EXPECT_EQ(row, ref.values.size());
  // The export: the same header, the same rows to OpenDSS's whole units.
  const std::vector<std::string> got = ts::split(m->export_csv(c), '\n');
  EXPECT_GE(got.size(), ref.export_lines.size());
  for (size_t k = 0; k < ref.export_lines.size() && k < got.size(); ++k) {
    if (k == 0) {
      EXPECT_EQ(got[0], ref.export_lines[0]);
      continue;
    }
    const std::vector<std::string> x = ts::split(ref.export_lines[k], ',');
    const std::vector<std::string> y = ts::split(got[k], ',');
    EXPECT_EQ(x.size(), y.size());
    if (x.size() != y.size()) continue;
    for (size_t j = 0; j < x.size(); ++j) {
      if (j < 4) {
        EXPECT_EQ(y[j], x[j]) << "export row " << k << " column " << j;
      } else {  // a whole number either side of a half may round the other way
        EXPECT_NEAR(std::stod(y[j]), std::stod(x[j]), 1.0) << "export column " << j;
      }
    }
  }
  return a;
}

const char* const kDay =
    "New LoadShape.day npts=24 interval=1 mult=[0.45 0.42 0.40 0.40 0.42 0.50 0.62 0.72 0.80 "
    "0.85 0.88 0.90 0.91 0.92 0.94 0.97 1.00 1.05 1.10 1.08 1.00 0.85 0.65 0.52]";

void report(const char* label, const Agreement& a) {
  std::printf("%s: %d registers, max relative difference %.3g (%s)\n", label, a.registers,
              a.max_rel, a.worst.c_str());
}

TEST(EnergyMetersOpenDSS, HandMadeLineMatchesOpenDSS) {
  const Agreement a = compare_meters(ts::dss_case_path("meter_line.dss"), kDaily);
  if (a.skipped) GRIDRL_SKIP_DATA_TEST("OpenDSS (dss-python) is absent: " << a.worst);
  EXPECT_LE(a.max_rel, 1e-6) << a.worst;
  report("meter_line", a);
}

TEST(EnergyMetersOpenDSS, Ieee13DailyStaticAndTimeEveryRegisterMatchesOpenDSS) {
  const std::string feeder = ts::shared_path("feeders/13Bus/IEEE13Nodeckt.dss");
  if (feeder.empty()) GRIDRL_SKIP_DATA_TEST("../shared/feeders/13Bus is absent in this checkout");
  const std::vector<std::string> common = {
      kDay, "BatchEdit Load..* daily=day",
      // No-load losses in the zone, and one load rated to be served at a tighter voltage.
      "Transformer.XFM1.%noloadloss=0.6", "Transformer.XFM1.%imag=1.5", "Load.671.vminnorm=0.99",
      "Set tolerance=1e-10 maxiterations=500"};
  struct Case {
    const char* label;
    std::vector<std::string> cmds;
  };
  const Case cases[] = {
      {"IEEE 13 daily static, a meter at the feeder head",
       {"New EnergyMeter.feeder element=Line.650632 terminal=1", "Set mode=daily stepsize=1h",
        "Set controlmode=static", "Solve"}},
      {"IEEE 13 daily time, two meters (the second's zone cut out of the first), trapezoidal",
       {"New EnergyMeter.feeder element=Line.650632 terminal=1",
        "New EnergyMeter.branch element=Line.632670 terminal=1 option=[T M] kVAnormal=1500",
        "Set mode=daily stepsize=1h", "Set controlmode=time", "Set trapezoidal=yes", "Solve"}},
      {"IEEE 13 daily at 15 min, a meter on the substation transformer, local only",
       {"New EnergyMeter.sub element=Transformer.Sub terminal=1 localonly=yes",
        "New EnergyMeter.lat element=Line.632645", "Set mode=daily stepsize=15m number=96",
        "Set controlmode=static", "Set normvminpu=0.97", "Solve"}},
  };
  for (const Case& k : cases) {
    std::vector<std::string> cmds = common;
    cmds.insert(cmds.end(), k.cmds.begin(), k.cmds.end());
    const Agreement a = compare_meters(feeder, cmds);
    if (a.skipped) GRIDRL_SKIP_DATA_TEST("OpenDSS (dss-python) is absent: " << a.worst);
    EXPECT_LE(a.max_rel, 1e-6) << k.label << ": " << a.worst;
    report(k.label, a);
  }
}

TEST(EnergyMetersOpenDSS, Ieee123DailyEveryRegisterMatchesOpenDSS) {
  const std::string feeder = ts::shared_path("feeders/123Bus/IEEE123Master.dss");
  if (feeder.empty()) GRIDRL_SKIP_DATA_TEST("../shared/feeders/123Bus is absent in this checkout");
  const Agreement a = compare_meters(
      feeder, {kDay, "BatchEdit Load..* daily=day", "Set tolerance=1e-10 maxiterations=500",
               "New EnergyMeter.feeder element=Line.sw1 terminal=1", "Set mode=daily stepsize=1h",
               "Set controlmode=time", "Solve"});
  if (a.skipped) GRIDRL_SKIP_DATA_TEST("OpenDSS (dss-python) is absent: " << a.worst);
  EXPECT_LE(a.max_rel, 1e-6) << a.worst;
  report("IEEE 123 daily time", a);
}

}  // namespace
}  // namespace gridrl::powerflow
