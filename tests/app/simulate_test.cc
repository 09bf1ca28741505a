// gridrl simulate from the command line: a day on the built-in feeder written as steps.csv,
// agents.csv and summary.json, the same figures on stdout, and bad options as one-line errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_run.h"

namespace {

using gridrl::testing::CliRun;
using gridrl::testing::one_line_error;
using gridrl::testing::run_cli;
using gridrl::testing::ScriptDir;
using gridrl::testing::slurp;

int lines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n' ? 1 : 0;
  return n;
}

TEST(CliSimulate, WritesTheDaysStepsAgentsAndSummary) {
  ScriptDir d;
  const CliRun r = run_cli(d,
                           "simulate --start 172:6 --days 0.5 --step 30min --agents 5 "
                           "--controller voltvar-integral --out out --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string steps = slurp(d.path("out/steps.csv"));
  const std::string agents = slurp(d.path("out/agents.csv"));
  EXPECT_EQ(lines(steps), 1 + 24);  // 12 hours of 30-minute steps
  EXPECT_EQ(lines(agents), 1 + 24);
  EXPECT_EQ(steps.rfind("step,time_h,day,hour_of_day,failed,", 0), 0u) << steps.substr(0, 80);
  EXPECT_NE(steps.find("\n1,4110.5,172,6.5,0,"), std::string::npos) << steps.substr(0, 300);
  const std::string head = agents.substr(0, agents.find('\n'));
  EXPECT_EQ(std::count(head.begin(), head.end(), ','), 2 + 3 * 5 - 1) << head;
  const nlohmann::json j = nlohmann::json::parse(slurp(d.path("out/summary.json")));
  EXPECT_EQ(j["controller"], "voltvar-integral");
  EXPECT_EQ(j["figures"]["steps"], 24);
  EXPECT_DOUBLE_EQ(j["figures"]["hours"].get<double>(), 12.0);
  EXPECT_GT(j["figures"]["pv_available_kwh"].get<double>(), 0);
  EXPECT_EQ(j["control_steps"], 100);  // 1800 s steps: one per second, at most 100
  const std::string body = r.out.substr(0, r.out.size() - 1);  // without the final newline
  const std::string last = body.substr(body.rfind('\n') + 1);
  EXPECT_EQ(nlohmann::json::parse(last)["figures"], j["figures"]);
  EXPECT_NE(r.out.find("outside Range A"), std::string::npos) << r.out;
}

TEST(CliSimulate, BadOptionsAreOneLineErrors) {
  ScriptDir d;
  for (const char* args :
       {"simulate --step 0s", "simulate --step fast", "simulate --start 0", "simulate --start 3:25",
        "simulate --start 9999", "simulate --days 0.3 --step 1h"}) {
    const CliRun r = run_cli(d, args);
    EXPECT_TRUE(one_line_error(r)) << args;
  }
}

}  // namespace

namespace {

TEST(CliSimulate, ReportDrawsTheControllersSideBySide) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "gnuplot not installed; figures skipped";
  }
  ScriptDir d;
  for (const char* c : {"none", "voltvar-integral"}) {
    const CliRun r = run_cli(
        d, std::string("simulate --start 172 --agents 5 --controller ") + c + " --out day/" + c);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  const CliRun r = run_cli(d, "report day");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"day_voltages", "day_taps", "day_pv"}) {
    EXPECT_FALSE(slurp(d.path(std::string("day/figures/") + f + ".png")).empty()) << f;
    const std::string gp = slurp(d.path(std::string("day/figures/") + f + ".gp"));
    EXPECT_NE(gp.find("voltvar-integral/steps.csv"), std::string::npos) << f;
  }
  // A steps.csv without the columns the figures draw is named.
  std::system(("mkdir -p '" + d.path("bad/x") + "' && echo 'step,time_h' > '" +
               d.path("bad/x/steps.csv") + "'")
                  .c_str());
  const CliRun bad = run_cli(d, "report bad");
  EXPECT_TRUE(one_line_error(bad));
  EXPECT_NE(bad.err.find("steps.csv:1: no column 'v_min_pu'"), std::string::npos) << bad.err;
}

}  // namespace
