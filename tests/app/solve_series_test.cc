// gridrl solve --csv-series: one row per time step (step, hour, sec, every node in pu), the
// same numbers as the engine in-process, and no file at all when the run fails; --taps: the
// regulators' taps after a day (the file's lines against OpenDSS: powerflow/tap_export_test.cc).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "../test_support.h"
#include "cli_run.h"
#include "common/error.h"
#include "session/session.h"

namespace {

using gridrl::testing::CliRun;
using gridrl::testing::ScriptDir;
namespace ts = gridrl::test_support;

TEST(SolveSeries, WritesEveryNodeAtEveryStepAsTheEngineSolvesIt) {
  ScriptDir d;
  const std::string out = d.path("series.csv");
  const std::string script = ts::dss_case_path("held_shape.dss");
  const CliRun r = run_cli(d, "solve '" + script +
                                  "' -c 'Set mode=daily stepsize=15m number=6' -c Solve "
                                  "-c 'Solve number=2' --csv-series '" +
                                  out + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = ts::read_lines(out);
  ASSERT_EQ(lines.size(), 9u) << "header + 8 steps";
  EXPECT_EQ(lines[0].rfind("step,hour,sec,src.1,src.2,src.3,load.1", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind("1,0,900.000000,", 0), 0u) << lines[1];
  EXPECT_EQ(lines[4].rfind("4,1,0.000000,", 0), 0u) << lines[4];
  EXPECT_EQ(lines[8].rfind("8,2,0.000000,", 0), 0u) << "the second Solve continues: " << lines[8];
  EXPECT_NE(r.out.find("time series  daily: 2 step(s)"), std::string::npos) << r.out;

  gridrl::session::Session s;
  s.run_file(script);
  s.interpreter().run_command("Set mode=daily stepsize=15m number=6",
                              gridrl::SourceLocation{"t", 1});
  std::vector<std::string> rows;
  s.on_step = [&rows](const gridrl::powerflow::TimeStep&, gridrl::powerflow::PowerFlow& pf) {
    std::string row;
    char cell[32];
    for (int n = 0; n < pf.network().num_nodes(); ++n) {
      std::snprintf(cell, sizeof cell, ",%.9f", pf.vmag_pu(n));
      row += cell;
    }
    rows.push_back(row);
  };
  s.interpreter().run_command("Solve", gridrl::SourceLocation{"t", 2});
  ASSERT_EQ(rows.size(), 6u);
  for (size_t k = 0; k < rows.size(); ++k) {
    const std::string& line = lines[k + 1];
    EXPECT_EQ(line.substr(line.find(',', line.find(',', line.find(',') + 1) + 1)), rows[k])
        << "step " << k + 1;
  }
}

TEST(SolveSeries, ARunWithoutTimeStepsWritesItsSnapshotAsStepZero) {
  ScriptDir d;
  const std::string out = d.path("series.csv");
  const CliRun r =
      run_cli(d, "solve '" + ts::dss_case_path("held_shape.dss") + "' --csv-series '" + out + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = ts::read_lines(out);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1].rfind("0,0,0.000000,", 0), 0u) << lines[1];
}

TEST(SolveSeries, TapsAfterADayAreWrittenAsExportTapsNamesThem) {
  ScriptDir d;
  const std::string dir = d.path("taps");
  const CliRun r = run_cli(d, "solve '" + ts::dss_case_path("reverse_regulator.dss") +
                                  "' -c 'Set mode=daily stepsize=1h controlmode=time' -c Solve "
                                  "--taps '" +
                                  dir + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = ts::read_lines(dir + "/revreg_EXP_Taps.csv");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0],
            "Name, RegControl, Tap, Min, Max, Step, Position, Winding, Direction, "
            "CogenMode");
  EXPECT_EQ(lines[1].rfind("reg, reg , ", 0), 0u) << lines[1];
  EXPECT_NE(r.err.find("wrote the taps of 1 RegControl(s)"), std::string::npos) << r.err;
}

TEST(SolveSeries, AFailedRunLeavesNoFile) {
  ScriptDir d;
  const std::string out = d.path("series.csv");
  const CliRun r = run_cli(d, "solve '" + ts::dss_case_path("held_shape.dss") +
                                  "' -c 'Set mode=daily number=3' -c Solve -c 'Set mode=dynamic' "
                                  "--csv-series '" +
                                  out + "'");
  EXPECT_TRUE(gridrl::testing::one_line_error(r)) << r.err;
  EXPECT_NE(r.err.find("Mode=dynamic is not supported"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  for (const auto& e : std::filesystem::directory_iterator(d.str())) {
    EXPECT_EQ(e.path().filename().string().find("series.csv.tmp"), std::string::npos)
        << "temporary file left: " << e.path();
  }
}

}  // namespace
