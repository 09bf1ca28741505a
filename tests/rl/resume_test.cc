// The rules of a run's directory and of `train --resume` (rl/resume.h), on the saved run of
// tests/data/policy-v1 (read only) and copies of its policy.json.
#include "rl/resume.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/json_file.h"
#include "problem/problem.h"
#include "test_support.h"

namespace gridrl::rl {
namespace {

namespace fs = std::filesystem;

const std::string kRun = std::string(GRIDRL_SOURCE_DIR) + "/tests/data/policy-v1";

using test_support::error_of;

class ResumeDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() /
            ("gridrl_resume_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
};

TEST(Resume, TheRunDirectoryIsOutOrResume) {
  EXPECT_EQ(run_directory("runs/a", ""), "runs/a");
  EXPECT_EQ(run_directory("", "runs/b"), "runs/b");
  EXPECT_EQ(run_directory("runs/b", "runs/b"), "runs/b");
  EXPECT_EQ(error_of([] { run_directory("", ""); }), "train needs --out DIR (or --resume DIR)");
  EXPECT_EQ(error_of([] { run_directory("runs/a", "runs/b"); }),
            "--resume DIR continues in DIR; --out must be omitted or the same");
}

TEST_F(ResumeDir, ANewRunDoesNotStartOverAnOldOne) {
  EXPECT_EQ(error_of([&] { check_new_run_directory(dir_); }), "");
  EXPECT_EQ(error_of([&] { check_new_run_directory(dir_ + "/not-yet-made"); }), "");
  write_file_atomic(dir_ + "/checkpoint.pt", "x");
  EXPECT_EQ(error_of([&] { check_new_run_directory(dir_); }),
            dir_ + " already holds a training run; use --resume " + dir_ +
                " to continue it or choose another --out");
}

TEST(Resume, TheRunKeepsItsSettingsAndOnlyGivenOnesAreCompared) {
  TrainSettings requested;  // every setting other than the saved ones
  requested.problem.config.pv_scale = 3;
  requested.seed = 9;
  requested.target_iterations = 7;
  const TrainSettings s = resumed_settings(kRun, requested, {});
  EXPECT_EQ(s.problem.config.pv_scale, 6);
  EXPECT_EQ(s.seed, 3u);
  EXPECT_EQ(s.policy, PolicyKind::kDeadband);
  EXPECT_EQ(s.problem.config.episode_steps, 8);
  EXPECT_EQ(s.target_iterations, 1) << "the run's own target";

  // Given, and equal to the saved values: no contradiction.
  requested.problem.config.pv_scale = 6;
  EXPECT_EQ(error_of([&] { resumed_settings(kRun, requested, {"pv_scale"}); }), "");
  // Given and other: each named by its flag, with both values.
  requested.problem.config.pv_scale = 4;
  EXPECT_EQ(error_of([&] {
              resumed_settings(kRun, requested, {"pv_scale", "seed", "threads"});
            }),
            "--resume " + kRun + " continues with the run's saved settings, and --pv-scale 4.0 " +
                "(saved: 6.0), --seed 9 (saved: 3) contradict(s) them: omit the option(s), or " +
                "start a new run with another --out");
  // The agents spec is compared by load name (check_resumed_agents), not as text.
  requested.problem.config.pv_scale = 6;
  requested.seed = 3;
  requested.problem.config.agents = gridrl::env::AgentChoice{};
  EXPECT_EQ(error_of([&] { resumed_settings(kRun, requested, {"agents"}); }), "");
}

TEST(Resume, GivenIterationsSetTheTarget) {
  TrainSettings requested;
  requested.target_iterations = 7;
  EXPECT_EQ(resumed_settings(kRun, requested, {"iterations"}).target_iterations, 7);
  EXPECT_EQ(resumed_settings(kRun, requested, {}).target_iterations, 1);
}

TEST_F(ResumeDir, AFileWithoutATargetContinuesToTheRequestedOne) {
  nlohmann::json j = read_json_file(kRun + "/policy.json");
  j.erase("target_iterations");
  write_file_atomic(dir_ + "/policy.json", j.dump());
  TrainSettings requested;
  requested.target_iterations = 5;
  EXPECT_EQ(resumed_settings(dir_, requested, {}).target_iterations, 5);
}

TEST(Resume, GivenAgentsMustSelectTheRunsLoads) {
  // A named object, not a temporary: GCC 12 warns falsely (-Wmaybe-uninitialized) on the
  // temporary's strings.
  const TrainSettings requested;
  const TrainSettings s = resumed_settings(kRun, requested, {});
  const auto instance = problem::build_instance(s.problem);
  const std::vector<std::string> names = {"load_001", "load_026", "load_051",
                                          "load_076", "load_101", "load_126"};
  EXPECT_EQ(
      error_of([&] { check_resumed_agents(kRun, *instance, s.problem.config.agents, names); }), "");
  EXPECT_EQ(error_of([&] {
              check_resumed_agents(kRun, *instance, gridrl::env::AgentChoice::evenly_spread(5),
                                   names);
            }),
            "--resume " + kRun + ": --agents 5 selects 5 loads, not the run's 6 (omit --agents " +
                "to continue the run)");
}

}  // namespace
}  // namespace gridrl::rl
