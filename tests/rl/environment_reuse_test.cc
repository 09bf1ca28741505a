// The trainer builds its environments once and resets them every iteration: that is only
// deterministic if a reset environment with a history steps exactly as a freshly built one.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "builtin_data.h"
#include "env/vector_env.h"

namespace gridrl::rl {
namespace {

constexpr int kEnvs = 2;

env::EnvConfig small_config() {
  env::EnvConfig c;
  c.agents = gridrl::env::AgentChoice::evenly_spread(6);
  c.episode_steps = 20;
  return c;
}

// Everything the trainer reads of a rollout, step after step.
struct Trace {
  std::vector<double> observations, rewards, agent_rewards, voltage_terms, states;
  std::vector<bool> dones, failed;
};

// `steps` steps from reset(seed) with large, varied actions (episodes end and restart).
Trace run(env::VectorEnv& venv, std::uint64_t seed, int steps) {
  const int n = venv.num_agents(), d = 2 * n;
  std::vector<double> obs(kEnvs * d), act(kEnvs * d), rew(kEnvs), agent_rew(kEnvs * n),
      voltage(kEnvs * n);
  bool done[kEnvs], failed[kEnvs];
  Trace t;
  venv.reset(seed, obs.data());
  for (int s = 0; s < steps; ++s) {
    for (int j = 0; j < kEnvs * d; ++j) act[j] = std::sin(0.7 * s + 1.3 * j + seed);
    env::StepExtras extras;
    extras.agent_rewards = agent_rew.data();
    extras.agent_voltage_terms = voltage.data();
    venv.step(act.data(), obs.data(), rew.data(), done, failed, extras);
    t.observations.insert(t.observations.end(), obs.begin(), obs.end());
    t.rewards.insert(t.rewards.end(), rew.begin(), rew.end());
    t.agent_rewards.insert(t.agent_rewards.end(), agent_rew.begin(), agent_rew.end());
    t.voltage_terms.insert(t.voltage_terms.end(), voltage.begin(), voltage.end());
    for (int k = 0; k < kEnvs; ++k) {
      t.dones.push_back(done[k]);
      t.failed.push_back(failed[k]);
      for (int i = 0; i < n; ++i) {
        const env::PvEnv& e = venv.env(k);
        t.states.insert(t.states.end(), {e.v_pu(i), e.p_kw(i), e.q_kvar(i), e.p_env_kw(i)});
      }
    }
  }
  return t;
}

TEST(EnvironmentReuse, AResetVectorEnvStepsBitForBitAsAFreshlyBuiltOne) {
  const auto instance =
      env::make_instance(env::FeederSpec{}, testing::builtin_load_data(28), small_config());
  env::VectorEnv used(instance, kEnvs, 1);
  (void)run(used, 5, 70);  // a history: several episodes, other hours and setpoints
  env::VectorEnv fresh(instance, kEnvs, 1);
  const Trace a = run(used, 9, 70), b = run(fresh, 9, 70);
  EXPECT_EQ(a.observations, b.observations);
  EXPECT_EQ(a.rewards, b.rewards);
  EXPECT_EQ(a.agent_rewards, b.agent_rewards);
  EXPECT_EQ(a.voltage_terms, b.voltage_terms);
  EXPECT_EQ(a.states, b.states);
  EXPECT_EQ(a.dones, b.dones);
  EXPECT_EQ(a.failed, b.failed);
}

}  // namespace
}  // namespace gridrl::rl
