// What multiplies a Load's kW and kvar besides its shape (model::load_nominal_factor, as
// TLoadObj.SetNominalLoad): Set LoadMult, which status=fixed loads never take and
// status=exempt loads take in yearly solutions only, and the growth of Set Year (a GrowthShape,
// else Set %Growth's default rate). By hand on tests/dss_cases/load_growth.dss, and every node
// against OpenDSS itself, in snapshots and daily and yearly runs (skipped, saying why, when
// dss-python is absent).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "../session_support.h"
#include "../test_support.h"
#include "model/circuit.h"
#include "powerflow/opendss_series.h"
#include "session/session.h"

namespace gridrl::powerflow {
namespace {

namespace ts = test_support;
using opendss_series::Comparison;
using session::Session;

double factor_of(const std::vector<std::string>& cmds, const std::string& load) {
  Session s;
  s.run_file(ts::dss_case_path("load_growth.dss"));
  for (const std::string& c : cmds) s.interpreter().run_command(c, SourceLocation{"test", 0});
  return model::load_nominal_factor(s.circuit(), *s.circuit().loads.find(load));
}

TEST(LoadGrowth, AGrowthShapeCompoundsEachYearsMultiplierFromItsFirstYear) {
  model::GrowthShape g;
  g.years = {2001, 2004, 2010};
  g.mults = {1.10, 1.05, 1.02};
  EXPECT_EQ(model::growth_multiplier(g, 2001), 1.0) << "the base year";
  EXPECT_EQ(model::growth_multiplier(g, 1990), 1.0);
  EXPECT_DOUBLE_EQ(model::growth_multiplier(g, 2002), 1.10);
  EXPECT_DOUBLE_EQ(model::growth_multiplier(g, 2004), 1.10 * 1.10 * 1.10);
  EXPECT_DOUBLE_EQ(model::growth_multiplier(g, 2005), 1.10 * 1.10 * 1.10 * 1.05);
  EXPECT_DOUBLE_EQ(model::growth_multiplier(g, 2012),
                   std::pow(1.10, 3) * std::pow(1.05, 6) * std::pow(1.02, 2));
}

TEST(LoadGrowth, StatusDecidesWhichLoadsTakeLoadMult) {
  const std::vector<std::string> snap = {"Set loadmult=2"};
  EXPECT_EQ(factor_of(snap, "variable"), 2.0);
  EXPECT_EQ(factor_of(snap, "fixed"), 1.0);
  EXPECT_EQ(factor_of(snap, "exempt"), 1.0) << "exempt loads take LoadMult in yearly runs only";
  EXPECT_EQ(factor_of({"Set loadmult=2", "Set mode=daily"}, "exempt"), 1.0);
  EXPECT_EQ(factor_of({"Set loadmult=2", "Set mode=yearly"}, "exempt"), 2.0);
}

TEST(LoadGrowth, TheYearGrowsEveryLoadByItsShapeOrTheDefaultRate) {
  EXPECT_EQ(factor_of({"Set year=0"}, "variable"), 1.0);
  EXPECT_EQ(factor_of({"Set year=1"}, "variable"), 1.0) << "the default rate from year 2";
  EXPECT_DOUBLE_EQ(factor_of({"Set year=3"}, "variable"), 1.025 * 1.025);
  EXPECT_DOUBLE_EQ(factor_of({"Set %growth=4", "Set year=3"}, "fixed"), 1.04 * 1.04);
  EXPECT_DOUBLE_EQ(factor_of({"Set year=2003", "Set loadmult=0.5"}, "fast"), 0.5 * 1.1 * 1.1);
  EXPECT_DOUBLE_EQ(factor_of({"Set year=5"}, "flat"), 1.03 * 1.03);
  const std::string missing =
      ts::dss_case_error("load_growth.dss", {"Load.fast.growth=nope", "Set year=2", "Solve"});
  EXPECT_NE(missing.find("GrowthShape 'nope' does not exist"), std::string::npos) << missing;
}

// ---- against OpenDSS ----

const char* const kTight = "Set tolerance=1e-10 maxiterations=500";

void expect_snapshots_match(const std::vector<std::string>& cmds, int solves,
                            const std::string& label) {
  const Comparison c = opendss_series::compare_snapshots_with_opendss(
      ts::dss_case_path("load_growth.dss"), cmds, solves);
  if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
  EXPECT_EQ(c.steps, solves) << label;
  EXPECT_LE(c.max_dv_pu, 1e-6) << label << ": worst at " << c.worst;
  std::printf("%s: max |dV| %.3g pu (at %s)\n", label.c_str(), c.max_dv_pu, c.worst.c_str());
}

TEST(LoadGrowthOpenDSS, SnapshotsWithLoadMultAndYearsMatchOpenDSS) {
  expect_snapshots_match({kTight, "Set loadmult=1.6"}, 1, "LoadMult 1.6");
  // A calendar year with %growth 0: the loads without a GrowthShape stay at their kW.
  expect_snapshots_match({kTight, "Set %growth=0 year=2006 loadmult=0.8"}, 1,
                         "year 2006, LoadMult 0.8");
  expect_snapshots_match({kTight, "Set %growth=6 year=4"}, 1, "year 4 at 6%");
}

TEST(LoadGrowthOpenDSS, ALoadMultSetAfterASolveAppliesAtTheNextOne) {
  // The script's loads solved once, then LoadMult changed: OpenDSS's second snapshot has it.
  const Comparison c = opendss_series::compare_snapshots_with_opendss(
      ts::dss_case_path("load_growth.dss"), {kTight, "Solve", "Set loadmult=2.2 year=3"}, 1);
  if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
  EXPECT_LE(c.max_dv_pu, 1e-6) << "worst at " << c.worst;
}

TEST(LoadGrowthOpenDSS, DailyAndYearlyRunsInAGrownYearMatchOpenDSS) {
  for (const char* year : {"Set %growth=0 loadmult=1.3 year=2005", "Set %growth=3 year=4"}) {
    for (const char* mode : {"daily", "yearly"}) {
      const std::string set = std::string("Set mode=") + mode + " stepsize=1h number=24";
      const Comparison c = opendss_series::compare_with_opendss(
          ts::dss_case_path("load_growth.dss"), {kTight, year, set}, 24);
      if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
      EXPECT_EQ(c.steps, 24) << mode;
      EXPECT_LE(c.max_dv_pu, 1e-6) << year << ", " << mode << ": worst at " << c.worst;
      std::printf("%s, %s: max |dV| %.3g pu (at %s)\n", year, mode, c.max_dv_pu, c.worst.c_str());
    }
  }
}

}  // namespace
}  // namespace gridrl::powerflow
