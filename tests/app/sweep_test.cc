// gridrl sweep JOBS in one process: every job runs, its output lands in its log, a failed job
// makes the sweep fail and is named; a bad jobs file is a one-line error naming file and line.
// (Over MPI processes: tests/rl/distributed_training_test.cc.)
#include <gtest/gtest.h>

#include <string>

#include "cli_run.h"

namespace {

using gridrl::testing::CliRun;
using gridrl::testing::one_line_error;
using gridrl::testing::run_cli;
using gridrl::testing::ScriptDir;
using gridrl::testing::slurp;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(CliSweep, RunsEveryJobAndNamesTheFailedOnes) {
  ScriptDir d;
  d.write("jobs.txt",
          "# two evaluations and a typo\n"
          "evaluate --episodes 1 --json\n"
          "\n"
          "gridrl evaluate --episodes 1 --controller 'voltvar-integral' --json\n"
          "evaluate --controller nosuch\n");
  const CliRun r = run_cli(d, "sweep jobs.txt --logs logs --parallel 2");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, "1 of 3 jobs failed: 3")) << r.err;
  EXPECT_TRUE(has(slurp(d.path("logs/job-1.log")), "\"violation"))
      << slurp(d.path("logs/job-1.log"));
  EXPECT_TRUE(has(slurp(d.path("logs/job-2.log")), "voltvar-integral"));
  EXPECT_TRUE(has(slurp(d.path("logs/job-3.log")), "error: "));
}

TEST(CliSweep, BadJobsFilesAreOneLineErrors) {
  ScriptDir d;
  d.write("quote.txt", "evaluate --episodes 1\nevaluate --controller 'voltvar\n");
  CliRun r = run_cli(d, "sweep quote.txt");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "quote.txt:2: unterminated ' quote")) << r.err;
  d.write("empty.txt", "# nothing\n\n");
  r = run_cli(d, "sweep empty.txt");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "empty.txt holds no jobs")) << r.err;
  d.write("nested.txt", "sweep other.txt\n");
  r = run_cli(d, "sweep nested.txt");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "nested.txt:1: a job cannot be another sweep")) << r.err;
  r = run_cli(d, "sweep missing.txt");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "missing.txt")) << r.err;
}

}  // namespace
