// Training on the built-in feeder: a two-iteration smoke test, checkpoint round trip,
// resume == uninterrupted run, clear errors for corrupt checkpoints, and the trained policy
// as an evaluate controller, whose figures are training's.
#include "rl/trainer.h"

#include <ATen/Parallel.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "builtin_data.h"
#include "common/error.h"
#include "control/evaluate.h"
#include "data/load_data.h"
#include "feeders/builtin_feeder.h"
#include "rl/policy_controller.h"
#include "test_support.h"

namespace gridrl::rl {
namespace {

std::shared_ptr<const data::LoadData> builtin_data() { return testing::builtin_load_data(28); }
std::shared_ptr<const env::Instance> instance_of(const TrainSettings& s) {
  return env::make_instance(env::FeederSpec{}, builtin_data(), s.problem.config);
}

// Small and fast: 6 agents, 20-step episodes, 256 steps per update on 2 envs, 2 epochs.
TrainSettings small_settings(PolicyKind kind = PolicyKind::kDecentralized) {
  TrainSettings s;
  s.problem.config.agents = gridrl::env::AgentChoice::evenly_spread(6);
  s.problem.config.episode_steps = 20;
  s.policy = kind;
  s.ppo.steps_per_update = 256;
  s.ppo.num_envs = 2;
  s.ppo.minibatch_size = 32;
  s.ppo.epochs = 2;
  s.seed = 11;
  return s;
}

std::string temp_dir(const std::string& name) {
  const std::string dir = std::string(GRIDRL_BINARY_DIR) + "/test-rl-" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class TrainerTest : public ::testing::Test {
 protected:
  void SetUp() override { at::set_num_threads(1); }
};

TEST_F(TrainerTest, TwoIterationSmokeRun) {
  const std::string dir = temp_dir("smoke");
  Trainer t(small_settings(), instance_of(small_settings()), 2);
  t.train(2, dir, /*quiet=*/true);
  ASSERT_EQ(t.history().size(), 2u);
  for (const IterationMetrics& m : t.history()) {
    EXPECT_TRUE(std::isfinite(m.mean_episode_reward));
    EXPECT_TRUE(std::isfinite(m.policy_loss));
    EXPECT_TRUE(std::isfinite(m.value_loss));
    EXPECT_GT(m.episodes_completed, 0);
    EXPECT_GE(m.violation_fraction, 0);
    EXPECT_LE(m.violation_fraction, 1);
    EXPECT_GT(m.mean_p_over_penv, 0);
  }
  EXPECT_EQ(t.history().back().env_steps, 512);
  const std::vector<std::string> rows =
      gridrl::test_support::metrics_without_timings(read(dir + "/metrics.csv"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].rfind("iteration,env_steps,mean_episode_reward", 0), 0u);
  const nlohmann::json j = read_json_file(dir + "/policy.json");
  EXPECT_EQ(j.at("policy"), "decentralized");
  EXPECT_EQ(j.at("actor_parameters"), 6 * 42);
  EXPECT_EQ(j.at("load_names").size(), 6u);
  EXPECT_EQ(j.at("problem").at("episode_steps"), 20);
}

TEST_F(TrainerTest, SameSeedSameMetricsAndResumeEqualsUninterrupted) {
  const std::string full = temp_dir("full"), part = temp_dir("part");
  {
    Trainer t(small_settings(), instance_of(small_settings()), 1);
    t.train(3, full, true);
  }
  {
    Trainer t(small_settings(), instance_of(small_settings()), 2);
    t.train(1, part, true);
  }
  {
    // A fresh process would do this: new trainer (different init is overwritten), resume.
    TrainSettings other = small_settings();
    Trainer t(other, instance_of(other), 2);
    t.load_checkpoint(part + "/checkpoint.pt");
    EXPECT_EQ(t.iteration(), 1);
    t.train(3, part, true);
  }
  EXPECT_EQ(gridrl::test_support::metrics_without_timings(read(full + "/metrics.csv")),
            gridrl::test_support::metrics_without_timings(read(part + "/metrics.csv")));
  // The networks too, bit for bit.
  Trainer a(small_settings(), instance_of(small_settings()), 1);
  Trainer b(small_settings(), instance_of(small_settings()), 1);
  a.load_checkpoint(full + "/checkpoint.pt");
  b.load_checkpoint(part + "/checkpoint.pt");
  EXPECT_TRUE(torch::equal(a.actor().block().flat(), b.actor().block().flat()));
  EXPECT_TRUE(torch::equal(a.critic().block().flat(), b.critic().block().flat()));
}

TEST_F(TrainerTest, AutogradAndClosedFormUpdatesTrainAlike) {
  // One iteration from the same start: the two gradient paths differ only in float rounding.
  struct Case {
    PolicyKind kind;
    RewardMode reward;
  };
  for (const Case c : {Case{PolicyKind::kDecentralized, RewardMode::kGlobal},
                       Case{PolicyKind::kCentralized, RewardMode::kGlobal},
                       Case{PolicyKind::kDeadband, RewardMode::kGlobal},
                       Case{PolicyKind::kDeadband, RewardMode::kLocal},
                       Case{PolicyKind::kDecentralized, RewardMode::kLocal}}) {
    const PolicyKind kind = c.kind;
    TrainSettings closed = small_settings(kind);
    closed.ppo.reward = c.reward;
    TrainSettings autograd = closed;
    autograd.ppo.autograd_update = true;
    Trainer a(closed, instance_of(closed), 1);
    Trainer b(autograd, instance_of(autograd), 1);
    const IterationMetrics ma = a.run_iteration(), mb = b.run_iteration();
    EXPECT_DOUBLE_EQ(ma.mean_episode_reward, mb.mean_episode_reward);  // same rollout
    EXPECT_NEAR(ma.policy_loss, mb.policy_loss, 1e-4);
    EXPECT_NEAR(ma.value_loss, mb.value_loss, 1e-4 * std::abs(mb.value_loss) + 1e-6);
    const torch::Tensor da = a.actor().block().flat(), db = b.actor().block().flat();
    EXPECT_LT((da - db).abs().max().item<double>(), 1e-4)
        << policy_kind_name(kind) << " " << reward_mode_name(c.reward);
    EXPECT_GT((da - Trainer(closed, instance_of(closed), 1).actor().block().flat())
                  .abs()
                  .max()
                  .item<double>(),
              1e-3);  // and both did learn something
  }
}

TEST_F(TrainerTest, DeadbandWithPerAgentRewardsResumesExactly) {
  TrainSettings s = small_settings(PolicyKind::kDeadband);
  s.ppo.reward = RewardMode::kLocal;
  s.ppo.init_log_std = default_init_log_std(PolicyKind::kDeadband);
  const std::string full = temp_dir("deadband-full"), part = temp_dir("deadband-part");
  {
    Trainer t(s, instance_of(s), 1);
    EXPECT_EQ(t.critic().heads(), 6);
    t.train(2, full, true);
  }
  {
    Trainer t(s, instance_of(s), 2);
    t.train(1, part, true);
  }
  {
    Trainer t(s, instance_of(s), 2);
    t.load_checkpoint(part + "/checkpoint.pt");
    t.train(2, part, true);
  }
  EXPECT_EQ(gridrl::test_support::metrics_without_timings(read(full + "/metrics.csv")),
            gridrl::test_support::metrics_without_timings(read(part + "/metrics.csv")));
  const nlohmann::json j = read_json_file(full + "/policy.json");
  EXPECT_EQ(j.at("policy"), "deadband");
  EXPECT_EQ(j.at("ppo").at("reward"), "local");
  EXPECT_EQ(j.at("actor_parameters"), 6 * 7);
  // Read back as written.
  const TrainSettings back = settings_from_json(j, "policy.json");
  EXPECT_EQ(back.policy, PolicyKind::kDeadband);
  EXPECT_EQ(back.ppo.reward, RewardMode::kLocal);
  EXPECT_EQ(back.ppo.init_log_std, s.ppo.init_log_std);
  TrainSettings other = s;
  other.ppo.neighbor_weight = 0.25;
  other.problem.config.hours = env::HourSet::kTest;
  const TrainSettings round = settings_from_json(to_json(other, PolicyFacts{}), "p.json");
  EXPECT_EQ(round.ppo.neighbor_weight, 0.25);
  EXPECT_EQ(round.problem.config.hours, env::HourSet::kTest);
  // A global-reward trainer cannot load the per-agent critic.
  Trainer global(small_settings(PolicyKind::kDeadband),
                 instance_of(small_settings(PolicyKind::kDeadband)), 1);
  EXPECT_THROW(global.load_checkpoint(full + "/checkpoint.pt"), Error);
}

TEST_F(TrainerTest, CheckpointRoundTrip) {
  const std::string dir = temp_dir("roundtrip");
  Trainer t(small_settings(PolicyKind::kCentralized),
            instance_of(small_settings(PolicyKind::kCentralized)), 2);
  t.run_iteration();
  t.save_checkpoint(dir + "/checkpoint.pt");
  Trainer u(small_settings(PolicyKind::kCentralized),
            instance_of(small_settings(PolicyKind::kCentralized)), 2);
  EXPECT_FALSE(torch::equal(t.critic().block().flat(), u.critic().block().flat()) &&
               u.iteration() == 1);
  u.load_checkpoint(dir + "/checkpoint.pt");
  EXPECT_EQ(u.iteration(), 1);
  EXPECT_EQ(u.env_steps(), 256);
  EXPECT_TRUE(torch::equal(t.actor().block().flat(), u.actor().block().flat()));
  EXPECT_TRUE(torch::equal(t.critic().block().flat(), u.critic().block().flat()));
  EXPECT_EQ(t.metrics_csv(), u.metrics_csv());
  // Both continue identically (optimizer state restored).
  const IterationMetrics mt = t.run_iteration(), mu = u.run_iteration();
  EXPECT_EQ(mt.policy_loss, mu.policy_loss);
  EXPECT_EQ(mt.mean_episode_reward, mu.mean_episode_reward);
}

TEST_F(TrainerTest, CorruptOrMismatchedCheckpointIsAClearError) {
  const std::string dir = temp_dir("corrupt");
  Trainer t(small_settings(), instance_of(small_settings()), 2);
  t.save_checkpoint(dir + "/good.pt");
  const std::string good = read(dir + "/good.pt");
  {
    std::ofstream(dir + "/truncated.pt", std::ios::binary) << good.substr(0, good.size() / 2);
    std::ofstream(dir + "/garbage.pt", std::ios::binary) << "this is not a checkpoint\n";
  }
  for (const std::string name : {"truncated.pt", "garbage.pt", "missing.pt"}) {
    try {
      t.load_checkpoint(dir + "/" + name);
      ADD_FAILURE() << name << " loaded";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
  // Another policy kind on the same agents.
  Trainer c(small_settings(PolicyKind::kCentralized),
            instance_of(small_settings(PolicyKind::kCentralized)), 2);
  try {
    c.load_checkpoint(dir + "/good.pt");
    ADD_FAILURE() << "a decentralized checkpoint loaded into a centralized trainer";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("good.pt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("decentralized"), std::string::npos) << e.what();
  }
}

TEST_F(TrainerTest, TrainedPolicyEvaluatesDeterministicallyAndChecksAgents) {
  const std::string dir = temp_dir("policy");
  Trainer t(small_settings(), instance_of(small_settings()), 2);
  t.train(1, dir, true);
  PolicyController policy(dir);
  EXPECT_EQ(policy.load_names().size(), 6u);
  env::EnvConfig config = t.settings().problem.config;
  env::PvEnv env(env::FeederSpec{}, builtin_data(), config);
  control::EvaluationOptions eo;
  eo.episodes = 2;
  const control::EvaluationResult r1 = control::evaluate(&env, &policy, eo);
  const control::EvaluationResult r2 = control::evaluate(&env, &policy, eo);
  // Mean actions: deterministic (up to the env's warm start from its previous episode).
  EXPECT_NEAR(r1.mean_episode_reward, r2.mean_episode_reward, 1e-4);
  // Mean action = the actor's mean on the observation.
  env.reset(3);
  std::vector<double> a(12);
  policy.act_incremental(env, a.data());
  std::vector<float> obs(env.observation().begin(), env.observation().end());
  torch::NoGradGuard g;
  const torch::Tensor m = t.actor().mean(torch::from_blob(obs.data(), {1, 12}).clone());
  for (int i = 0; i < 12; ++i) EXPECT_FLOAT_EQ(static_cast<float>(a[i]), m[0][i].item<float>());

  config.agents = gridrl::env::AgentChoice::evenly_spread(5);
  env::PvEnv other(env::FeederSpec{}, builtin_data(), config);
  EXPECT_THROW(control::evaluate(&other, &policy, eo), Error);
}

}  // namespace
}  // namespace gridrl::rl

namespace gridrl::rl {
namespace {

TEST(NeighbourCoupling, RowsAreNormalizedPositiveSensitivityRatios) {
  // dV_j / dQ_i: agent 0 moves agent 1 by half its own, agent 2 the wrong way (ignored);
  // agent 1 moves agent 0 by a quarter; agent 2 moves nobody, itself included.
  const std::vector<double> m = {2, 1, -0.5, 1, 4, 0, 0, 0, 0};
  const std::vector<double> w = neighbour_coupling(m, 3);
  const std::vector<double> expected = {0, 1, 0, 1, 0, 0, 0, 0, 0};
  ASSERT_EQ(w.size(), expected.size());
  for (size_t i = 0; i < w.size(); ++i) EXPECT_DOUBLE_EQ(w[i], expected[i]) << i;
  const std::vector<double> m2 = {1, 0.5, 0.25, 0.5, 1, 0.5, 0.25, 0.5, 1};
  const std::vector<double> w2 = neighbour_coupling(m2, 3);
  EXPECT_NEAR(w2[1], 2.0 / 3, 1e-12);  // 0.5 / (0.5 + 0.25)
  EXPECT_NEAR(w2[2], 1.0 / 3, 1e-12);
  EXPECT_ANY_THROW(neighbour_coupling(m2, 2));
}

TEST_F(TrainerTest, NeighbourRewardTermTrainsDeterministically) {
  TrainSettings s = small_settings(PolicyKind::kDeadband);
  s.ppo.reward = RewardMode::kLocal;
  s.ppo.neighbor_weight = 0.5;
  Trainer a(s, instance_of(s), 1);
  Trainer b(s, instance_of(s), 2);
  const IterationMetrics ma = a.run_iteration(), mb = b.run_iteration();
  EXPECT_TRUE(std::isfinite(ma.value_loss));
  EXPECT_EQ(ma.value_loss, mb.value_loss);
  EXPECT_EQ(ma.mean_episode_reward, mb.mean_episode_reward);
  // The neighbour term changes what the critic is fitted to, not the rollout.
  TrainSettings own = s;
  own.ppo.neighbor_weight = 0;
  Trainer c(own, instance_of(own), 1);
  const IterationMetrics mc = c.run_iteration();
  EXPECT_EQ(ma.mean_episode_reward, mc.mean_episode_reward);
  EXPECT_NE(ma.value_loss, mc.value_loss);
  // It needs the local reward.
  TrainSettings global = small_settings(PolicyKind::kDeadband);
  global.ppo.neighbor_weight = 0.5;
  EXPECT_THROW(Trainer(global, instance_of(global), 1), Error);
}

// metrics.csv and evaluate's summary use one definition of each figure (env/step_metrics.h):
// a rollout of one episode with (almost) no action noise and an evaluation of the same policy
// on the same episode report the same numbers.
TEST_F(TrainerTest, TrainingAndEvaluationFiguresAgreeOnTheSameEpisode) {
  TrainSettings s = small_settings(PolicyKind::kDecentralized);
  s.ppo.num_envs = 1;
  s.ppo.steps_per_update = s.problem.config.episode_steps;  // exactly one episode
  s.ppo.minibatch_size = s.ppo.steps_per_update;
  s.ppo.init_log_std = -30;  // std 1e-13: the sampled actions are the mean's
  const std::string dir = temp_dir("metrics-agree");
  Trainer t(s, instance_of(s), 1);
  t.train(0, dir, true);  // writes the untrained policy the first rollout acts with
  const IterationMetrics m = t.run_iteration();

  PolicyController policy(dir);
  env::PvEnv e(env::FeederSpec{}, builtin_data(), t.settings().problem.config);
  control::EvaluationOptions o;
  o.episodes = 1;
  o.seed = s.seed * 1000003ULL + 7919ULL;  // iteration 1's (trainer.h): env 0 is reset with it
  const control::EvaluationResult r = control::evaluate(&e, &policy, o);

  ASSERT_EQ(m.episodes_completed, 1);
  // The random untrained policy moves P and Q, so the figures are not trivially equal.
  EXPECT_LT(m.mean_p_over_penv, 0.999);
  EXPECT_GT(std::abs(m.mean_q_over_s), 1e-3);
  EXPECT_NEAR(m.mean_episode_reward, r.mean_episode_reward, 1e-9);
  EXPECT_NEAR(m.violation_fraction, r.violation_fraction, 1e-12);
  EXPECT_NEAR(m.mean_p_over_penv, r.mean_p_over_penv, 1e-9);
  EXPECT_NEAR(m.mean_q_over_s, r.mean_q_over_s, 1e-9);
}

}  // namespace
}  // namespace gridrl::rl
