// What a collection stores for the update where an episode is truncated: by default its last
// step is terminal; with bootstrap_truncated its last reward also carries gamma times the
// critic's value of the state it ended in, replayed here on lone environments, and nothing
// else changes.
#include "rl/rollout_collector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "builtin_data.h"
#include "env/vector_env.h"
#include "rl/deadband_actor.h"

namespace gridrl::rl {
namespace {

// 6 dead-band agents with the local reward (6 heads), 20-step episodes, 2 environments of 50
// steps: two truncations each and an episode the collection's end cuts.
TrainSettings settings(bool bootstrap) {
  TrainSettings s;
  s.problem.config.agents = gridrl::env::AgentChoice::evenly_spread(6);
  s.problem.config.episode_steps = 20;
  s.policy = PolicyKind::kDeadband;
  s.ppo.reward = RewardMode::kLocal;
  s.ppo.steps_per_update = 100;
  s.ppo.num_envs = 2;
  s.ppo.init_log_std = -1;
  s.ppo.bootstrap_truncated = bootstrap;
  return s;
}

TEST(RolloutCollector, TruncatedEpisodesBootstrapTheirLastStateOnlyWhenAsked) {
  const TrainSettings off_settings = settings(false), on_settings = settings(true);
  const auto instance = env::make_instance(env::FeederSpec{}, testing::builtin_load_data(28),
                                           off_settings.problem.config);
  torch::manual_seed(3);
  const DeadbandInit init =
      deadband_init_for(off_settings.problem.config.dq_max_frac, off_settings.problem.config.delta);
  const auto actor = make_actor(PolicyKind::kDeadband, 6, -1, &init);
  Critic critic(6, 6);
  RolloutCollector off(off_settings, instance, 1), on(on_settings, instance, 1);
  const int steps = off.steps_per_env(), envs = 2, heads = 6;
  RolloutBuffer a(steps, envs, 6, heads), b(steps, envs, 6, heads);
  constexpr std::uint64_t kSeed = 77;
  off.collect(kSeed, *actor, critic, &a);
  on.collect(kSeed, *actor, critic, &b);
  EXPECT_TRUE(torch::equal(a.obs, b.obs));
  EXPECT_TRUE(torch::equal(a.actions, b.actions));
  EXPECT_TRUE(torch::equal(a.dones, b.dones));
  EXPECT_TRUE(torch::equal(a.values, b.values));
  EXPECT_TRUE(torch::equal(a.next_value, b.next_value));

  const double gamma = on_settings.ppo.gamma;
  auto ra = a.rewards.accessor<float, 3>(), rb = b.rewards.accessor<float, 3>();
  auto actions = a.actions.accessor<float, 3>();
  int truncations = 0;
  for (int k = 0; k < envs; ++k) {
    // The same episodes on a lone environment, reset where the vector env resets it.
    env::PvEnv e(instance);
    e.reset(kSeed + static_cast<std::uint64_t>(k));
    for (int t = 0; t < steps; ++t) {
      std::vector<double> act(12);
      for (int j = 0; j < 12; ++j) act[static_cast<size_t>(j)] = actions[t][k][j];
      const env::StepResult r = e.step(act.data());
      std::vector<float> expected(static_cast<size_t>(heads), 0.0f);
      if (r.done) {
        ASSERT_FALSE(r.powerflow_failed);
        const std::vector<float> last(e.observation().begin(), e.observation().end());
        std::vector<float> value(static_cast<size_t>(heads));
        KernelScratch scratch;
        critic.forward_rows(last.data(), 12, 1, value.data(), &scratch);
        for (int h = 0; h < heads; ++h) {
          expected[static_cast<size_t>(h)] =
              static_cast<float>(gamma * value[static_cast<size_t>(h)]);
        }
        ++truncations;
        e.reset();
      }
      for (int h = 0; h < heads; ++h) {
        EXPECT_FLOAT_EQ(rb[t][k][h], ra[t][k][h] + expected[static_cast<size_t>(h)])
            << "env " << k << " step " << t << " head " << h;
        if (!r.done) {
          EXPECT_EQ(rb[t][k][h], ra[t][k][h]);
        }
      }
    }
  }
  EXPECT_EQ(truncations, 4);
}

TEST(VectorEnvFinalObservation, IsTheObservationTheNextStepResetReturns) {
  const env::EnvConfig c = settings(false).problem.config;
  const auto instance = env::make_instance(env::FeederSpec{}, testing::builtin_load_data(28), c);
  env::VectorEnv same(instance, 2, 1, env::Autoreset::kSameStep);
  env::VectorEnv next(instance, 2, 1, env::Autoreset::kNextStep);
  const int d = 12;
  std::vector<double> obs_s(2 * d), obs_n(2 * d), final_obs(2 * d, -7.0), act(2 * d, 0.3);
  std::vector<double> rew(2);
  bool done[2], failed[2];
  same.reset(5, obs_s.data());
  next.reset(5, obs_n.data());
  env::StepExtras extras;
  extras.final_observations = final_obs.data();
  for (int t = 0; t < 20; ++t) {
    same.step(act.data(), obs_s.data(), rew.data(), done, failed, extras);
    next.step(act.data(), obs_n.data(), rew.data(), done, failed);
  }
  ASSERT_TRUE(done[0] && done[1]);
  EXPECT_EQ(final_obs, obs_n) << "the 20th step ends both episodes";
  EXPECT_NE(obs_s, obs_n) << "the same-step env returns the next episode's first observation";
}

}  // namespace
}  // namespace gridrl::rl
