// gridrl compare: every controller on the same episodes, the optimality gap against the oracle
// (docs/oracle.md), its CSV, and bad entries.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cli_run.h"

namespace {

using gridrl::testing::CliRun;
using gridrl::testing::run_cli;
using gridrl::testing::ScriptDir;

// The --json line: the last one of stdout.
nlohmann::json last_line_json(const std::string& out) {
  const size_t end = out.find_last_not_of('\n');
  const size_t start = out.rfind('\n', end);
  return nlohmann::json::parse(out.substr(start == std::string::npos ? 0 : start + 1));
}

TEST(CompareCli, GapIsZeroAtTheOracleAndOneAtMppt) {
  ScriptDir d;
  const CliRun r = run_cli(d,
                           "compare --agents 10 --pv-scale 4 --delta 0.02 --episodes 2 "
                           "--episode-steps 20 --controllers none,voltvar-integral,"
                           "voltvar-voltwatt/active,oracle/q-only,oracle --json --out cmp");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = last_line_json(r.out);
  const nlohmann::json& c = j.at("controllers");
  ASSERT_EQ(c.size(), 5u);
  EXPECT_EQ(c[0].at("controller"), "none");
  EXPECT_DOUBLE_EQ(c[0].at("optimality_gap").get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(c[4].at("optimality_gap").get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(c[4].at("energy_vs_oracle").get<double>(), 1.0);
  EXPECT_EQ(c[3].at("q_only"), true) << "the /q-only entry ran with P at MPPT";
  EXPECT_EQ(c[3].at("curtailment_fraction").get<double>(), 0.0);
  for (const nlohmann::json& e : c) {
    EXPECT_GE(e.at("optimality_gap").get<double>(), -1e-9) << e.at("controller");
    EXPECT_EQ(e.at("episodes"), 2);
  }
  EXPECT_TRUE(c[4].contains("oracle")) << "the oracle's cost";
  const std::string csv = gridrl::testing::slurp(d.path("cmp/compare.csv"));
  EXPECT_EQ(csv.rfind("controller,mean_episode_reward,optimality_gap,", 0), 0u) << csv;
  EXPECT_NE(csv.find("\nvoltvar-voltwatt/active,"), std::string::npos) << csv;
}

TEST(CompareCli, WithoutMpptOrOracleTheGapIsNull) {
  ScriptDir d;
  const CliRun r = run_cli(d,
                           "compare --agents 5 --episodes 1 --episode-steps 5 "
                           "--controllers voltvar,voltwatt --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = last_line_json(r.out);
  EXPECT_TRUE(j.at("controllers")[0].at("optimality_gap").is_null());
  EXPECT_NE(r.out.find(" - "), std::string::npos) << "the table shows '-' for no gap";
}

TEST(CompareCli, AnUnknownSuffixOrControllerIsAClearError) {
  ScriptDir d;
  CliRun r = run_cli(d, "compare --controllers none,voltvar/passive --episodes 1");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("unknown suffix '/passive'"), std::string::npos) << r.err;
  r = run_cli(d, "compare --controllers none,orcale --episodes 1");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("did you mean oracle?"), std::string::npos) << r.err;
}

}  // namespace
