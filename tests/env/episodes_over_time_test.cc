// Episodes that move through time (EnvConfig::episode_time_step_s > 0): the loads follow the
// data and the PV the sun step by step, deterministically; 0 keeps the frozen hour.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "builtin_data.h"
#include "control/baselines.h"
#include "control/evaluate.h"
#include "control/simulation.h"
#include "env/pv_env.h"

namespace gridrl::env {
namespace {

EnvConfig moving(double step_s) {
  EnvConfig c;
  c.agents = gridrl::env::AgentChoice::evenly_spread(6);
  c.episode_steps = 12;
  c.episode_time_step_s = step_s;
  return c;
}

struct Trace {
  std::vector<double> load, p_env, v;
};

Trace run(PvEnv* env, std::uint64_t seed) {
  env->reset(seed);
  Trace t;
  const std::vector<double> zero(static_cast<size_t>(2 * env->num_agents()), 0.0);
  for (int k = 0; k < env->config().episode_steps; ++k) {
    const StepResult r = env->step(zero.data());
    EXPECT_FALSE(r.powerflow_failed);
    t.load.push_back(env->load_p_kw(0));
    t.p_env.push_back(env->p_env_kw(0));
    t.v.push_back(env->v_pu(0));
  }
  return t;
}

TEST(EpisodesOverTime, LoadsAndSunMoveUnderTheEpisodeAndTheSeedDecides) {
  PvEnv env(FeederSpec{}, testing::builtin_load_data(7), moving(600));  // 10-minute steps
  const Trace a = run(&env, 5);
  int load_moves = 0;
  for (size_t k = 1; k < a.load.size(); ++k) {
    load_moves += a.load[k] != a.load[k - 1] ? 1 : 0;
  }
  EXPECT_GE(load_moves, 10);  // 2 hours of steps: every step but those on a row's point
  const Trace b = run(&env, 5);
  EXPECT_EQ(a.load, b.load);
  EXPECT_EQ(a.p_env, b.p_env);
  EXPECT_EQ(a.v, b.v);
  // In daylight the sun moves every step (an episode at night has none to move).
  bool daylight_found = false;
  for (std::uint64_t seed = 1; seed < 40 && !daylight_found; ++seed) {
    const Trace t = run(&env, seed);
    if (t.p_env.front() <= 0) continue;
    daylight_found = true;
    for (size_t k = 1; k < t.p_env.size(); ++k) EXPECT_NE(t.p_env[k], t.p_env[k - 1]) << k;
  }
  EXPECT_TRUE(daylight_found);
}

TEST(EpisodesOverTime, ZeroHoldsTheHourAsTheFrozenProblemDoes) {
  PvEnv frozen(FeederSpec{}, testing::builtin_load_data(7), moving(0));
  const Trace t = run(&frozen, 3);
  for (size_t k = 1; k < t.load.size(); ++k) {
    EXPECT_EQ(t.load[k], t.load[0]);
    EXPECT_EQ(t.p_env[k], t.p_env[0]);
  }
}

TEST(EpisodesOverTime, EveryBaselineEvaluatesWithoutFailure) {
  PvEnv env(FeederSpec{}, testing::builtin_load_data(7), moving(60));
  for (const std::string& name : control::baseline_names()) {
    auto c = control::make_baseline(name, control::BaselineOptions{});
    control::EvaluationOptions o;
    o.episodes = 4;
    o.certificate_episodes = 0;
    const control::EvaluationResult r = control::evaluate(&env, c.get(), o);
    EXPECT_EQ(r.powerflow_failures, 0) << name;
    EXPECT_TRUE(std::isfinite(r.mean_episode_reward)) << name;
  }
}

// gridrl simulate drives the clock itself: a policy trained on episodes over time runs there on
// the run's loads and sky, not on its own episode clock.
TEST(EpisodesOverTime, ARunOverTimeKeepsItsOwnClock) {
  PvEnv frozen(FeederSpec{}, testing::builtin_load_data(7), moving(0));
  PvEnv timed(FeederSpec{}, testing::builtin_load_data(7), moving(60));
  auto c = control::make_baseline("voltvar-integral", control::BaselineOptions{});
  control::SimulationOptions o;
  o.start_hours = 24 * 2;
  o.hours = 24;
  o.control_steps = 10;
  const control::SeriesFigures a = control::simulate(&frozen, c.get(), o).figures;
  const control::SeriesFigures b = control::simulate(&timed, c.get(), o).figures;
  EXPECT_EQ(a.pv_available_kwh, b.pv_available_kwh);
  EXPECT_EQ(a.q_absorbed_kvarh, b.q_absorbed_kvarh);
  EXPECT_EQ(a.v_max_pu, b.v_max_pu);
  // And episodes move again after the run.
  const Trace t = run(&timed, 5);
  EXPECT_NE(t.load.front(), t.load.back());
}

}  // namespace
}  // namespace gridrl::env
