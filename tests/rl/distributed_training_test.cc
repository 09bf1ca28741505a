// `mpirun -np 2 gridrl train` against one process with the same number of environments: the
// metrics and the networks are bitwise the same, a run resumes with another number of
// processes, and a split that does not divide is a clear error (docs/distributed.md).
// Trainings are tiny (the built-in feeder, 4 environments, 12-step episodes cut by the
// 32-step rollouts, so completed and cut episodes both count).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <string>
#include <vector>

#include "app/cli_run.h"
#include "test_support.h"

namespace {

using gridrl::testing::CliRun;
using gridrl::testing::run_cli;
using gridrl::testing::ScriptDir;
using gridrl::testing::slurp;

const std::string kTiny =
    " --minibatch-size 16 --epochs 2 --episode-steps 12 --seed 7 --threads 1 --quiet ";
const std::string kFourEnvs = " --steps-per-update 128 --num-envs 4 ";

#ifdef GRIDRL_MPIEXEC
// Open MPI refuses root unless told; CI's containers run as root. --oversubscribe: 2 ranks
// even where fewer cores are counted.
const std::string kMpirun = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 '" +
                            std::string(GRIDRL_MPIEXEC) + "' --oversubscribe -np 2 ";
#endif

// `gridrl ARGS` in 2 processes (mpirun), as run_cli does it in one.
CliRun run_two_processes(const ScriptDir& d, const std::string& args) {
  CliRun r;
#ifdef GRIDRL_MPIEXEC
  const std::string cmd = "cd '" + d.str() + "' && " + kMpirun + "'" GRIDRL_BINARY_DIR "/gridrl' " +
                          args + " >'" + d.path("stdout.txt") + "' 2>'" + d.path("stderr.txt") +
                          "'";
  const int raw = std::system(cmd.c_str());
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(d.path("stdout.txt"));
  r.err = slurp(d.path("stderr.txt"));
#else
  (void)d;
  (void)args;
#endif
  return r;
}

// `gridrl train ARGS` (tiny) in `processes` processes.
CliRun train(const ScriptDir& d, int processes, const std::string& args) {
  const std::string all = "train " + args + kTiny;
  return processes == 1 ? run_cli(d, all) : run_two_processes(d, all);
}

torch::Tensor checkpoint_tensor(const std::string& path, const std::string& key) {
  torch::serialize::InputArchive a;
  a.load_from(path);
  torch::Tensor t;
  a.read(key, t);
  return t;
}

void expect_same_run(const ScriptDir& d, const std::string& a, const std::string& b) {
  const std::vector<std::string> ma =
      gridrl::test_support::metrics_without_timings(slurp(d.path(a + "/metrics.csv")));
  ASSERT_GT(ma.size(), 1u);
  EXPECT_EQ(ma, gridrl::test_support::metrics_without_timings(slurp(d.path(b + "/metrics.csv"))));
  for (const char* key : {"actor", "critic"}) {
    EXPECT_TRUE(torch::equal(checkpoint_tensor(d.path(a + "/checkpoint.pt"), key),
                             checkpoint_tensor(d.path(b + "/checkpoint.pt"), key)))
        << key << " of " << a << " and " << b;
  }
}

class DistributedTraining : public ::testing::Test {
 protected:
  void SetUp() override {
#ifndef GRIDRL_MPIEXEC
    GTEST_SKIP() << "built without MPI (-DGRIDRL_MPI=ON, Debian libopenmpi-dev): no mpirun test";
#endif
  }
  ScriptDir d_;
};

TEST_F(DistributedTraining, TwoProcessesEqualOneBitwise) {
  CliRun r = train(d_, 1, "--iterations 3 --out one" + kFourEnvs);
  ASSERT_EQ(r.status, 0) << r.err;
  r = train(d_, 2, "--iterations 3 --out two" + kFourEnvs);
  ASSERT_EQ(r.status, 0) << r.err;
  expect_same_run(d_, "one", "two");
}

TEST_F(DistributedTraining, SplitUpdateGivesTheNumbersOfOneProcessWithTheSameParts) {
  // --update-shards 4: each process computes 2 of the 4 parts of every minibatch's gradient.
  const std::string args = "--iterations 3 --update-shards 4" + kFourEnvs;
  CliRun r = train(d_, 1, args + " --out one");
  ASSERT_EQ(r.status, 0) << r.err;
  r = train(d_, 2, args + " --out two");
  ASSERT_EQ(r.status, 0) << r.err;
  expect_same_run(d_, "one", "two");
  // The parts change the sums' order, so the run is another (close) one.
  r = train(d_, 1, "--iterations 3 --out whole" + kFourEnvs);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(torch::equal(checkpoint_tensor(d_.path("one/checkpoint.pt"), "critic"),
                            checkpoint_tensor(d_.path("whole/checkpoint.pt"), "critic")));
}

TEST_F(DistributedTraining, PartsThatDoNotSplitAreAnError) {
  const CliRun r = train(d_, 2, "--iterations 1 --out odd --update-shards 3" + kFourEnvs);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("--update-shards 3 must be a multiple of the 2 processes"),
            std::string::npos)
      << r.err;
}

TEST_F(DistributedTraining, ResumesWithAnotherNumberOfProcesses) {
  CliRun r = train(d_, 1, "--iterations 3 --out whole" + kFourEnvs);
  ASSERT_EQ(r.status, 0) << r.err;
  // 2 processes to iteration 2, then 1 process to 3; and the other way round.
  r = train(d_, 2, "--iterations 2 --out a" + kFourEnvs);
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_cli(d_, "train --resume a --iterations 3 --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  expect_same_run(d_, "whole", "a");
  r = train(d_, 1, "--iterations 2 --out b" + kFourEnvs);
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_two_processes(d_, "train --resume b --iterations 3 --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  expect_same_run(d_, "whole", "b");
}

TEST_F(DistributedTraining, EnvironmentsThatDoNotSplitAreAnError) {
  const CliRun r = train(d_, 2, "--iterations 1 --out odd --steps-per-update 126 --num-envs 3");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("--num-envs 3 must be divisible by the 2 processes"), std::string::npos)
      << r.err;
}

TEST_F(DistributedTraining, SweepSpreadsIndependentJobsOverProcesses) {
  d_.write("jobs.txt", "train --iterations 2 --out s1" + kFourEnvs + kTiny + "\n" +
                           "train --iterations 2 --out s2 --seed 8" + kFourEnvs +
                           " --minibatch-size 16 --epochs 2 --episode-steps 12 --quiet\n");
  CliRun r = run_two_processes(d_, "sweep jobs.txt --logs logs");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("sweep[0]: job 1/2 done"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sweep[1]: job 2/2 done"), std::string::npos) << r.err;
  // Each job was a run of its own: the same as started alone.
  r = train(d_, 1, "--iterations 2 --out alone" + kFourEnvs);
  ASSERT_EQ(r.status, 0) << r.err;
  expect_same_run(d_, "alone", "s1");
}

}  // namespace
