// gridrl shapes (data/shape_export.h) and gridrl bench qsts: load data written as LoadShapes
// gives each load the data's kW and kvar at every step of a yearly solution, and the bench
// runs the same script in gridrl and OpenDSS with the same answer.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../test_support.h"
#include "cli_run.h"
#include "common/error.h"
#include "data/shape_export.h"
#include "session/session.h"

namespace {

using gridrl::testing::CliRun;
using gridrl::testing::ScriptDir;
namespace ts = gridrl::test_support;

gridrl::data::LoadData three_hours() {
  gridrl::data::LoadData d;
  d.rows = 3;
  d.minutes_per_row = 60;
  d.source = "test data";
  gridrl::data::LoadSeries s;
  s.load_name = "pq";
  s.p_kw = {100, 250.5, 40};
  s.q_kvar = {10, -20, 0.125};
  d.loads.push_back(s);
  return d;
}

TEST(ShapeExport, EveryYearlyStepDrawsTheDatasKwAndKvar) {
  ScriptDir dir;
  const gridrl::data::ShapeExport e = gridrl::data::write_load_shapes(three_hours(), dir.path("x"));
  EXPECT_EQ(e.shapes, 1);
  gridrl::session::Session s;
  s.run_file(ts::dss_case_path("held_shape.dss"));
  s.interpreter().run_command("Redirect " + e.script, gridrl::SourceLocation{"t", 1});
  s.interpreter().run_command("Set mode=yearly number=3", gridrl::SourceLocation{"t", 2});
  std::vector<std::complex<double>> drawn;
  s.on_step = [&](const gridrl::powerflow::TimeStep&, gridrl::powerflow::PowerFlow& pf) {
    drawn.push_back(pf.injection_power_kva(pf.load_injection(0)));
  };
  s.interpreter().run_command("Solve", gridrl::SourceLocation{"t", 3});
  ASSERT_EQ(drawn.size(), 3u);
  // Hour h of an hourly shape is its h-th row; constant-PQ (model 1) draws exactly that.
  const std::vector<double> p = {100, 250.5, 40}, q = {10, -20, 0.125};
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(drawn[k].real(), p[k], 1e-9) << "hour " << k + 1;
    EXPECT_NEAR(drawn[k].imag(), q[k], 1e-9) << "hour " << k + 1;
  }
  EXPECT_THROW(gridrl::data::write_load_shapes(three_hours(), dir.path("y"), "weekly"),
               gridrl::Error);
}

TEST(CliShapes, WritesTheIowaYearAndBenchQstsRunsItInBothEngines) {
  const std::string index = ts::shared_path("data/iowa240/loads/csv/load_index.csv");
  const std::string master = ts::shared_path("data/iowa240/opendss/Master.dss");
  if (index.empty() || master.empty()) GRIDRL_SKIP_DATA_TEST("../shared/data/iowa240 is absent");
  ScriptDir d;
  const CliRun w = run_cli(d, "shapes --loads '" + index + "' --out '" + d.path("year") + "'");
  ASSERT_EQ(w.status, 0) << w.err;
  EXPECT_NE(w.out.find("194 LoadShapes of 8760 rows (60 min)"), std::string::npos) << w.out;
  // A week of the year: both engines, the same script and commands.
  const CliRun b = run_cli(d, "bench qsts --json --model '" + master + "' -c 'Redirect " +
                                  d.path("year") + "/loadshapes.dss' -c 'Set mode=yearly " +
                                  "number=168 tolerance=1e-10 maxiterations=500' -c Solve");
  ASSERT_EQ(b.status, 0) << b.err;
  const nlohmann::json j = nlohmann::json::parse(b.out);
  EXPECT_EQ(j["steps"], 168);
  EXPECT_GT(j["gridrl"]["run_s"].get<double>(), 0);
  if (j["opendss"].contains("unavailable")) {
    GRIDRL_SKIP_DATA_TEST("OpenDSS not available: " << j["opendss"]["unavailable"]);
  }
  EXPECT_GT(j["nodes_compared"].get<int>(), 900);
  EXPECT_LE(j["max_dv_pu_last_step"].get<double>(), 1e-6);
}

}  // namespace
