// scripts/doccheck, the check that runs the docs' shell blocks: it runs each ```sh block with
// this build's gridrl, applies its sed and skip directives, and fails naming the block that
// failed.
#include <gtest/gtest.h>

#include <string>

#include "cli_run.h"

namespace {

using gridrl::testing::CliRun;
using gridrl::testing::ScriptDir;
using gridrl::testing::slurp;

CliRun run_doccheck(const ScriptDir& d, const std::string& docs) {
  const std::string cmd = "cd '" + d.str() + "' && DOCCHECK_DOCS='" + docs + "' DOCCHECK_WORK='" +
                          d.path("work") + "' '" GRIDRL_SOURCE_DIR "/scripts/doccheck' '" +
                          GRIDRL_BINARY_DIR "' >out.txt 2>err.txt";
  const int raw = std::system(cmd.c_str());
  CliRun r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(d.path("out.txt"));
  r.err = slurp(d.path("err.txt"));
  return r;
}

TEST(DocCheck, RunsBlocksAppliesDirectivesAndFailsOnAFailingCommand) {
  ScriptDir d;
  const std::string good = d.write(
      "good.md",
      "# Good\n\n```sh\nbuild/gridrl --version > version.txt\ngrep -q gridrl version.txt\n```\n\n"
      "<!-- doccheck: sed s/--episodes 500/--episodes 1/ -->\n"
      "```sh\nbuild/gridrl evaluate --episodes 500 --episode-steps 2 | grep -q '1 episodes'\n```\n"
      "<!-- doccheck: skip not runnable here -->\n```sh\nexit 1\n```\n"
      "```text\nnot a shell block\n```\n");
  CliRun r = run_doccheck(d, good);
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("ok   " + good + ":3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("skip " + good + ":13 (not runnable here)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2 block(s) ran, 1 skipped, 0 failed"), std::string::npos) << r.out;

  const std::string bad = d.write(
      "bad.md",
      "```sh\ntrue\n```\n\n```sh\nbuild/gridrl evaluate --episdoes 5\necho unreached\n```\n");
  r = run_doccheck(d, bad);
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("FAIL " + bad + ":5"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("did you mean --episodes?"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("unreached"), std::string::npos) << r.out;  // set -e stops the block

  const std::string open = d.write("open.md", "```sh\ntrue\n");
  r = run_doccheck(d, open);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("open.md: a ```sh block is not closed"), std::string::npos) << r.err;
}

}  // namespace
