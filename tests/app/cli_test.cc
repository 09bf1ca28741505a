// The CLI on bad input: a non-zero exit, one "error: file:line: ..." line on stderr and
// nothing on stdout (so --csv output is never half-written); and a clean run of --builtin.
#include <gtest/gtest.h>

#include <string>

#include "cli_run.h"

namespace {

using gridrl::testing::CliRun;
using gridrl::testing::ScriptDir;

void expect_clean_failure(const ScriptDir& d, const std::string& name, const std::string& text,
                          const std::string& token) {
  const std::string path = d.write(name, text);
  const CliRun r = run_cli(d, "solve '" + path + "' --csv");
  EXPECT_GT(r.status, 0) << name;
  EXPECT_EQ(r.out, "") << name;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line expected: " << r.err;
  EXPECT_NE(r.err.find(name + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(token), std::string::npos) << r.err;
}

TEST(Cli, BadScriptsFailCleanly) {
  ScriptDir d;
  const std::string c = "New Circuit.c basekv=12.47\n";
  expect_clean_failure(d, "unterm.dss", c + "New Line.l bus1=a r1=[1 2\n", "unterm.dss:2:");
  expect_clean_failure(d, "cmd.dss", c + "Frobnicate\n", "cmd.dss:2: unknown command 'Frobnicate'");
  expect_clean_failure(d, "prop.dss", c + "New Line.l bus1=a flarp=1\n", "flarp");
  expect_clean_failure(d, "num.dss", c + "New Load.l bus1=a kw=1x\n", "num.dss:2:");
  expect_clean_failure(d, "self.dss", "Redirect self.dss\n", "self.dss:1:");
  expect_clean_failure(d, "nocirc.dss", "Solve\n", "nocirc.dss:1:");
  expect_clean_failure(d, "iso.dss", c + "New Load.l bus1=b9\nSolve\n", "iso.dss:3:");
  std::string garbage = "\x01\x02";
  garbage += std::string(3, '\0');
  expect_clean_failure(d, "bin.dss", garbage, "bin.dss:1:");
}

TEST(Cli, MissingScriptFailsCleanly) {
  ScriptDir d;
  const CliRun r = run_cli(d, "solve '" + d.path("nope.dss") + "' --csv");
  EXPECT_GT(r.status, 0);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("nope.dss"), std::string::npos) << r.err;
}

TEST(Cli, BuiltinFeederSolves) {
  ScriptDir d;
  const CliRun r = run_cli(d, "solve --builtin");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("converged"), std::string::npos) << r.out;
}

}  // namespace
