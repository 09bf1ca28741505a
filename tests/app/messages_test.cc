// Messages a person can act on: unknown options with a suggestion, out-of-range values with
// their meaning, a missing or empty policy directory, --version, and warnings on stderr in
// every output mode.
#include <gtest/gtest.h>

#include <string>

#include "cli_run.h"

namespace {

using gridrl::testing::CliRun;
using gridrl::testing::one_line_error;
using gridrl::testing::ScriptDir;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(CliMessages, VersionAndMissingCommand) {
  ScriptDir d;
  CliRun r = run_cli(d, "--version");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.rfind("gridrl ", 0), 0u) << r.out;
  r = run_cli(d, "");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(
      r.err,
      "a command is required (solve, evaluate, compare, simulate, train, export, report, sweep, "
      "shapes, "
      "bench)"))
      << r.err;
  r = run_cli(d, "bench");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "bench needs one of: powerflow, env, qsts, train")) << r.err;
}

TEST(CliMessages, UnknownOptionSuggestsTheClosest) {
  ScriptDir d;
  CliRun r = run_cli(d, "evaluate --episdoes 5");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "evaluate: unknown option '--episdoes' (did you mean --episodes?)"))
      << r.err;
  r = run_cli(d, "train --pv-scael=3 --out x");
  EXPECT_TRUE(has(r.err, "unknown option '--pv-scael' (did you mean --pv-scale?)")) << r.err;
  r = run_cli(d, "evaluate --frobnicate");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "unknown option '--frobnicate'; see gridrl evaluate --help")) << r.err;
  r = run_cli(d, "evlauate --episodes 2");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "unknown command 'evlauate' (did you mean evaluate?)")) << r.err;
  r = run_cli(d, "-q frobnicate");
  EXPECT_TRUE(has(r.err, "unknown command 'frobnicate'; the commands are solve, ")) << r.err;
  r = run_cli(d, "evaluate --controller voltvar-integal");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "unknown controller 'voltvar-integal' (did you mean voltvar-integral?)"))
      << r.err;
  r = run_cli(d, "evaluate --episodes 2 surplus");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "unexpected argument 'surplus'")) << r.err;
}

TEST(CliMessages, GainBudgetSaysItsRangeAndWhichPolicyItCaps) {
  ScriptDir d;
  CliRun r = run_cli(d, "train --gain-budget 1 --iterations 1 --out x");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "must be a number with 0 <= x < 1 (the fraction of the stability edge"))
      << r.err;
  r = run_cli(d, "train --policy decentralized --gain-budget 0.5 --iterations 1 --out x");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err,
                  "--gain-budget caps the dead-band actor's gains: it needs --policy "
                  "deadband"))
      << r.err;
  r = run_cli(d, "train --policy decentralized --gain-caps per-agent --iterations 1 --out x");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "--gain-caps per-agent weights the dead-band actor's gain caps")) << r.err;
  r = run_cli(d, "train --gain-caps even --iterations 1 --out x");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "--gain-caps")) << r.err;
}

TEST(CliMessages, NumbersOutOfRangeSayWhatTheyMean) {
  ScriptDir d;
  const struct {
    std::string args, expect;
  } cases[] = {
      {"train --iterations 0 --out x",
       "--iterations: must be a whole number >= 1 (PPO iterations in total), not '0'"},
      {"evaluate --episodes 0", "--episodes: must be a whole number >= 1 (episodes to run)"},
      {"evaluate --episodes 2.5", "--episodes: must be a whole number >= 1"},
      {"evaluate --delta 0.7", "--delta: must be a number with 0 < x < 0.5"},
      {"evaluate --pv-scale -1", "--pv-scale: must be a number > 0"},
      {"evaluate --mu -0.1", "--mu: must be a number >= 0"},
      {"solve --builtin --tolerance 0", "--tolerance: must be a number with 0 < x < 0.1"},
      {"solve --builtin --tolerance abc", "--tolerance: must be a number"},
      {"train --norm-adv maybe --out x",
       "--norm-adv: 'maybe' is not a valid value (--norm-adv takes true or false)"},
      {"evaluate --seed x", "--seed: 'x' is not a valid value (--seed takes a whole number >= 0)"},
  };
  for (const auto& c : cases) {
    const CliRun r = run_cli(d, c.args);
    EXPECT_TRUE(one_line_error(r)) << c.args;
    EXPECT_TRUE(has(r.err, c.expect)) << c.args << ": " << r.err;
    EXPECT_LT(r.err.size(), 220u) << r.err;  // no 300-digit range
  }
}

TEST(CliMessages, PolicyDirectoryProblemsAreNamed) {
  ScriptDir d;
  CliRun r = run_cli(d, "evaluate --controller policy:");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "policy: needs the directory of a training run")) << r.err;
  r = run_cli(d, "evaluate --controller policy:nowhere");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "nowhere: no such directory")) << r.err;
  d.write("empty/readme.txt", "no policy\n");
  r = run_cli(d, "evaluate --controller policy:empty");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "empty: no trained policy here (no policy.json")) << r.err;
  r = run_cli(d, "train --resume empty");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "empty: no trained policy here")) << r.err;
}

TEST(CliMessages, ImplausibleVoltageWarnsInBothOutputModes) {
  ScriptDir d;
  d.write("low.dss",
          "New Circuit.c basekv=12.47\n"
          "New Line.l bus1=sourcebus bus2=b r1=30 x1=60 r0=30 x0=60 c1=0 c0=0\n"
          "New Load.l bus1=b kv=12.47 kw=20000 kvar=10000\n"
          "Set VoltageBases=[12.47]\nCalcVoltageBases\nSolve\n");
  for (const char* mode : {"", " --csv"}) {
    const CliRun r = run_cli(d, std::string("solve low.dss") + mode);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(has(r.err, "warning: the lowest voltage is 0.0954")) << mode << ": " << r.err;
    EXPECT_TRUE(has(r.err, "implausibly loaded")) << r.err;
  }
}

// A --model without --loads runs on synthesized profiles and writes their mapping; a bad source,
// a bad value (named by file and line) and a feeder without loads are one-line errors.
TEST(CliMessages, LoadProfilesRunWithoutLoadsAndBadInputIsNamed) {
  ScriptDir d;
  const std::string head =
      "Clear\nNew Circuit.c basekv=12.47 pu=1 phases=3 bus1=src\n"
      "New Line.l1 bus1=src bus2=b phases=3 r1=0.1 x1=0.2 length=1\n";
  const std::string tail = "Set VoltageBases=[12.47]\nCalcVoltageBases\n";
  d.write("case.dss", head +
                          "New Load.a bus1=b phases=3 kV=12.47 kW=100 kvar=30\n"
                          "New Load.b bus1=b phases=3 kV=12.47 kW=50 pf=0.95\n" +
                          tail);
  d.write("lv/p1.txt", "1\n2\n");
  d.write("lv/p2.txt", "2\n1\n");
  CliRun r = run_cli(d,
                     "evaluate --model case.dss --load-profiles lv:lv --episodes 1 "
                     "--episode-steps 2 --out o");
  EXPECT_EQ(r.status, 0) << r.err;
  const std::string map = gridrl::testing::slurp(d.path("o/profile_map.csv"));
  EXPECT_EQ(map.rfind("load,profile,profile_peak,peak_kw,peak_kvar,scale\n", 0), 0u) << map;
  EXPECT_TRUE(has(map, "\na,p")) << map;
  r = run_cli(d, "evaluate --model case.dss --load-profiles csv:x");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "--load-profiles csv:x: unknown source")) << r.err;
  d.write("lv/p2.txt", "2\nabc\n");
  r = run_cli(d, "evaluate --model case.dss --load-profiles lv:lv");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "lv/p2.txt:2: 'abc' is not a finite number")) << r.err;
  d.write("empty.dss", head + tail);
  r = run_cli(d, "evaluate --model empty.dss");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "empty.dss: the feeder has no enabled Load")) << r.err;
}

}  // namespace
