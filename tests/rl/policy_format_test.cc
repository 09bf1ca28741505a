// Saved policies stay readable: a policy written in format version 1 (tests/data/policy-v1)
// loads and acts as it did when it was saved; a policy.json from before a field existed reads
// with the value the field had then; a newer format version is refused with a clear message.
#include <ATen/Parallel.h>
#include <gtest/gtest.h>

#include <string>

#include "common/error.h"
#include "control/evaluate.h"
#include "rl/policy_controller.h"
#include "rl/settings.h"

namespace gridrl::rl {
namespace {

const std::string kPolicyV1 = std::string(GRIDRL_SOURCE_DIR) + "/tests/data/policy-v1";

TEST(PolicyFormat, PolicySavedInVersion1LoadsAndActsAsWhenSaved) {
  at::set_num_threads(1);
  PolicyController policy(kPolicyV1);
  const TrainSettings& s = policy.settings();
  EXPECT_EQ(s.policy, PolicyKind::kDeadband);
  EXPECT_EQ(s.ppo.reward, RewardMode::kLocal);
  EXPECT_EQ(s.problem.config.hours, env::HourSet::kTrain);
  EXPECT_EQ(s.problem.config.pv_scale, 6);
  EXPECT_EQ(s.problem.config.inverter_ratio, env::kDefaultInverterRatio);  // no key: S = k Pmax/0.9
  EXPECT_EQ(s.problem.config.episode_steps, 8);
  EXPECT_TRUE(s.problem.feeder.builtin());
  ASSERT_EQ(policy.load_names().size(), 6u);
  EXPECT_EQ(policy.load_names()[1], "load_026");

  env::PvEnv e(s.problem.feeder, problem::load_problem_data(s.problem), s.problem.config);
  control::EvaluationOptions o;
  o.episodes = 2;
  o.seed = 5;
  const control::EvaluationResult r = control::evaluate(&e, &policy, o);
  // What `gridrl evaluate --controller policy:tests/data/policy-v1 --episodes 2 --seed 5
  // --hours train --json` printed when the policy was saved (the policy's own hours).
  EXPECT_NEAR(r.mean_episode_reward, 0.14129775194843244, 1e-12);
  EXPECT_NEAR(r.mean_q_over_s, -0.014270265120224697, 1e-12);
}

TEST(PolicyFormat, FieldsAbsentFromOlderFilesReadAsTheyWereThen) {
  TrainSettings s;
  s.ppo.reward = RewardMode::kLocal;
  s.ppo.neighbor_weight = 0.5;
  s.ppo.autograd_update = true;
  s.ppo.bootstrap_truncated = true;
  s.ppo.gain_caps = GainCapShape::kPerAgent;
  s.problem.config.hours = env::HourSet::kTrain;
  s.problem.config.inverter_ratio = 1.05;
  s.target_iterations = 40;
  nlohmann::json j = to_json(s, PolicyFacts{});
  // The fields added after the first policies were written.
  j.erase("target_iterations");
  j["problem"].erase("hours");
  j["problem"].erase("inverter_ratio");
  for (const char* key :
       {"reward", "neighbor_weight", "autograd_update", "bootstrap_truncated", "gain_caps"}) {
    j["ppo"].erase(key);
  }
  const TrainSettings old = settings_from_json(j, "old/policy.json");
  EXPECT_EQ(old.target_iterations, 0);
  EXPECT_EQ(old.problem.config.hours, env::HourSet::kAll);
  EXPECT_EQ(old.problem.config.inverter_ratio, 1.0 / 0.9);
  EXPECT_EQ(old.ppo.reward, RewardMode::kGlobal);  // the only reward there was
  EXPECT_EQ(old.ppo.neighbor_weight, 0.0);
  EXPECT_FALSE(old.ppo.autograd_update);
  EXPECT_FALSE(old.ppo.bootstrap_truncated);             // the last step was terminal
  EXPECT_EQ(old.ppo.gain_caps, GainCapShape::kUniform);  // one cap for every agent
  // And today's values are read back as written.
  const TrainSettings now = settings_from_json(to_json(s, PolicyFacts{}), "new/policy.json");
  EXPECT_TRUE(now.ppo.bootstrap_truncated);
  EXPECT_EQ(now.ppo.gain_caps, GainCapShape::kPerAgent);
}

TEST(PolicyFormat, NewerVersionAndBadValuesAreErrorsNamingTheFile) {
  const TrainSettings defaults;
  const PolicyFacts facts;
  nlohmann::json j = to_json(defaults, facts);
  j["version"] = kPolicyVersion + 1;
  try {
    settings_from_json(j, "new/policy.json");
    FAIL() << "a newer version was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("new/policy.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("newer"), std::string::npos) << e.what();
  }
  nlohmann::json bad = to_json(defaults, facts);
  bad["problem"]["delta"] = "wide";
  EXPECT_THROW(settings_from_json(bad, "bad/policy.json"), Error);
  bad = to_json(defaults, facts);
  bad["problem"]["scenario"] = "lunar";
  EXPECT_THROW(settings_from_json(bad, "bad/policy.json"), Error);
}

}  // namespace
}  // namespace gridrl::rl
