// Monitors (powerflow/monitors.h): modes 0, 1, 2 and 6 sampled after every time step, written as
// OpenDSS's Export Monitors writes them, and compared with OpenDSS's own files (dss-python,
// tests/opendss/monitors_reference.py; skipped, saying why, when it is absent).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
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

std::unique_ptr<Session> run_monitors(const std::vector<std::string>& cmds) {
  auto s = std::make_unique<Session>();
  s->run_file(ts::dss_case_path("timed_regulator.dss"));
  for (const std::string& c : cmds) s->interpreter().run_command(c, SourceLocation{"test", 0});
  return s;
}

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  for (const std::string& c : ts::split(line, ',')) out.push_back(ts::trim(c));
  return out;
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

TEST(Monitors, BadMonitorsAreErrorsNamingTheDefinition) {
  auto error_of = [](const std::vector<std::string>& cmds) {
    return ts::dss_case_error("timed_regulator.dss", cmds);
  };
  const std::string seq = error_of({"New Monitor.m element=Line.l1 mode=16"});
  EXPECT_NE(seq.find("x.dss:100"), std::string::npos) << seq;
  EXPECT_NE(seq.find("mode=16"), std::string::npos) << seq;
  const std::string missing =
      error_of({"New Monitor.m element=Line.nope", "Set mode=daily", "Solve"});
  EXPECT_NE(missing.find("Monitor.m: element 'line.nope' does not exist"), std::string::npos)
      << missing;
  const std::string load =
      error_of({"New Monitor.m element=Load.feeder", "Set mode=daily", "Solve"});
  EXPECT_NE(load.find("is not supported"), std::string::npos) << load;
  // A snapshot study never samples, so a Monitor gridrl cannot record does not stop it.
  EXPECT_EQ(error_of({"New Monitor.m element=Load.feeder", "Solve"}), "");
}

std::string quote(const std::string& s) { return "'" + s + "'"; }

TEST(MonitorsOpenDSS, ExportedFilesMatchOpenDSSsToTheirPrintedDigits) {
  const std::string dir = ::testing::TempDir() + "/gridrl_mon_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::string cmd = std::string(GRIDRL_OPENDSS_PYTHON) + " " +
                    quote(std::string(GRIDRL_SOURCE_DIR) + "/tests/opendss/monitors_reference.py") +
                    " " + quote(ts::dss_case_path("timed_regulator.dss")) + " --out " + quote(dir);
  for (const std::string& c : kMonitors) cmd += " -c " + quote(c);
  const int rc = std::system((cmd + " 2>" + quote(dir + ".err")).c_str());
  if (WIFEXITED(rc) && WEXITSTATUS(rc) == 3)
    GRIDRL_SKIP_DATA_TEST("OpenDSS (dss-python) is absent");
  ASSERT_EQ(rc, 0) << ts::read_lines(dir + ".err").size();
  const auto s = run_monitors(kMonitors);
  const MonitorRecorder* m = s->monitors();
  for (size_t k = 0; k < m->size(); ++k) {
    const std::string file = dir + "/" + m->file_name(s->circuit().name, k);
    const std::vector<std::string> ref = ts::read_lines(file);
    const std::vector<std::string> got = ts::split(m->csv(k), '\n');
    ASSERT_GE(got.size(), ref.size()) << file;
    EXPECT_EQ(got[0], ref[0]) << "header of " << file;
    for (size_t row = 1; row < ref.size(); ++row) {
      const std::vector<std::string> a = cells(ref[row]), b = cells(got[row]);
      ASSERT_EQ(a.size(), b.size()) << file << " row " << row;
      EXPECT_EQ(b[0], a[0]);
      EXPECT_EQ(b[1], a[1]);
      for (size_t c = 2; c < a.size(); ++c) {
        const double x = std::stod(a[c]), y = std::stod(b[c]);
        // Six printed digits of a single-precision value, angles near +-180 aside.
        EXPECT_NEAR(y, x, 2e-5 * std::max(1.0, std::fabs(x)) + 1e-6)
            << file << " row " << row << " channel " << c - 1;
      }
    }
  }
  std::filesystem::remove_all(dir);
  std::filesystem::remove(dir + ".err");
}

}  // namespace
}  // namespace gridrl::powerflow
