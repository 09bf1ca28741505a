// The control problem on the built-in feeder (no external data needed): state, action,
// projection and reward against hand calculations, integral tracking, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "builtin_data.h"
#include "common/error.h"
#include "data/load_data.h"
#include "env/feeder_probe.h"
#include "env/pv_env.h"
#include "env/vector_env.h"
#include "feeders/builtin_feeder.h"

namespace gridrl::env {
namespace {

std::shared_ptr<const data::LoadData> builtin_data() { return testing::builtin_load_data(28); }

EnvConfig small_config(int agents = 8) {
  EnvConfig c;
  c.agents = AgentChoice::evenly_spread(agents);
  c.episode_steps = 20;
  return c;
}

TEST(PvEnv, ObservationAndRewardMatchTheirDefinitions) {
  PvEnv env(FeederSpec{}, builtin_data(), small_config());
  env.reset(7);
  ASSERT_EQ(env.num_agents(), 8);
  double expected_reward = 0;
  for (int i = 0; i < env.num_agents(); ++i) {
    const double s = env.s_kva(i);
    // Inverters start at MPPT, unity power factor.
    EXPECT_DOUBLE_EQ(env.p_kw(i), env.p_env_kw(i));
    EXPECT_DOUBLE_EQ(env.q_kvar(i), 0.0);
    // Default sizing: S = k Pmax / 0.9, rated P = 0.9 S, and p_env <= k x <= 0.9 S.
    const double p_rated = env.p_rated_kw(i);
    EXPECT_NEAR(s, 2.0 * env.agents()[static_cast<size_t>(i)].peak_load_kw / 0.9, 1e-9);
    EXPECT_NEAR(p_rated, 0.9 * s, 1e-9);
    EXPECT_LE(env.p_env_kw(i), p_rated + 1e-9);
    EXPECT_LE(env.p_env_kw(i), 2.0 * env.load_p_kw(i) + 1e-9);
    EXPECT_NEAR(env.observation()[2 * i], env.p_kw(i) / p_rated - 1.0, 1e-12);
    EXPECT_NEAR(env.observation()[2 * i + 1], (1.0 - env.v_pu(i)) / 0.05, 1e-12);
    const double r_v = std::min(0.03 - std::fabs(1.0 - env.v_pu(i)), 0.0) / 0.05;
    expected_reward += r_v + 0.1 * env.p_kw(i) / p_rated;
  }
  EXPECT_NEAR(env.reward_now(), expected_reward / env.num_agents(), 1e-12);
}

TEST(PvEnv, SetpointsAreProjectedOntoTheInverterLimits) {
  PvEnv env(FeederSpec{}, builtin_data(), small_config(3));
  env.reset(3);
  const int n = env.num_agents();
  std::vector<double> p(n), q(n);
  p[0] = env.p_env_kw(0) + 100;  // above p_env -> p_env
  q[0] = 10 * env.s_kva(0);      // outside the circle -> sqrt(S^2 - P^2)
  p[1] = -5;                     // negative -> 0
  q[1] = -10 * env.s_kva(1);     // -> -S
  p[2] = std::nan("");           // not a number -> 0, never NaN downstream
  q[2] = 0.1;
  const StepResult r = env.step_setpoints(p.data(), q.data());
  ASSERT_FALSE(r.powerflow_failed);
  const double s0 = env.s_kva(0);
  EXPECT_DOUBLE_EQ(env.p_kw(0), env.p_env_kw(0));
  EXPECT_NEAR(env.q_kvar(0), std::sqrt(s0 * s0 - env.p_kw(0) * env.p_kw(0)), 1e-9);
  EXPECT_DOUBLE_EQ(env.p_kw(1), 0.0);
  EXPECT_NEAR(env.q_kvar(1), -env.s_kva(1), 1e-9);
  EXPECT_DOUBLE_EQ(env.p_kw(2), 0.0);
  EXPECT_NEAR(env.q_kvar(2), 0.1, 1e-12);
  EXPECT_TRUE(std::isfinite(r.reward));
}

TEST(PvEnv, IncrementalActionsFollowTheIntegralController) {
  PvEnv env(FeederSpec{}, builtin_data(), small_config(4));
  env.reset(11);
  const int n = env.num_agents();
  std::vector<double> before_p(n), before_q(n);
  for (int i = 0; i < n; ++i) {
    before_p[i] = env.p_kw(i);
    before_q[i] = env.q_kvar(i);
  }
  // aP = -1 lowers P by 0.09 S (floored at 0); aQ = +0.5 raises Q by 0.1 S.
  std::vector<double> a(2 * n);
  for (int i = 0; i < n; ++i) {
    a[2 * i] = -1.0;
    a[2 * i + 1] = 0.5;
  }
  env.step(a.data());
  for (int i = 0; i < n; ++i) {
    const double s = env.s_kva(i);
    EXPECT_NEAR(env.p_kw(i), std::max(0.0, before_p[i] - 0.09 * s), 1e-9);
    const double q_max = std::sqrt(s * s - env.p_kw(i) * env.p_kw(i));
    EXPECT_NEAR(env.q_kvar(i), std::min(q_max, before_q[i] + 0.1 * s), 1e-9);
  }
  // Zero actions hold the setpoints (loads are fixed within an episode).
  std::vector<double> zero(2 * n, 0.0);
  std::vector<double> held_p(n);
  for (int i = 0; i < n; ++i) held_p[i] = env.p_kw(i);
  env.step(zero.data());
  for (int i = 0; i < n; ++i) EXPECT_DOUBLE_EQ(env.p_kw(i), held_p[i]);
}

TEST(PvEnv, IntegralControllerTracksStateToZeroWithinResourceLimits) {
  // A policy proportional to the state: at its fixed point every agent has sP = 0 (full
  // power) and either sV = 0 or its reactive power at a limit (resources exhausted).
  EnvConfig c = small_config(6);
  c.episode_steps = 300;
  PvEnv env(FeederSpec{}, builtin_data(), c);
  env.reset(5);
  const int n = env.num_agents();
  std::vector<double> a(2 * n);
  std::vector<double> p(n), q(n, 0.0);
  for (int i = 0; i < n; ++i) p[i] = 0.5 * env.p_env_kw(i);  // start curtailed to half
  env.step_setpoints(p.data(), q.data());
  for (int t = 0; t < 250; ++t) {
    for (int i = 0; i < n; ++i) {
      a[2 * i] = 1.0;                                     // more P while below p_env
      a[2 * i + 1] = 0.5 * env.observation()[2 * i + 1];  // V high -> absorb, low -> inject
    }
    env.step(a.data());
  }
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(env.p_kw(i), env.p_env_kw(i), 1e-9) << "agent " << i;
    const double s = env.s_kva(i);
    const double q_limit = std::sqrt(s * s - env.p_kw(i) * env.p_kw(i));
    const double s_v = env.observation()[2 * i + 1];
    const bool tracked = std::fabs(s_v) < 1e-3;
    const bool saturated = std::fabs(std::fabs(env.q_kvar(i)) - q_limit) < 1e-6 * s &&
                           (s_v < 0) == (env.q_kvar(i) < 0);
    EXPECT_TRUE(tracked || saturated)
        << "agent " << i << ": sV " << s_v << ", Q " << env.q_kvar(i) << " of +-" << q_limit;
  }
}

TEST(PvEnv, SameSeedSameTrajectory) {
  auto run = [](std::uint64_t seed) {
    PvEnv env(FeederSpec{}, builtin_data(), small_config());
    env.reset(seed);
    std::vector<double> trace = env.observation();
    Rng rng(99);
    std::vector<double> a(2 * env.num_agents());
    for (int t = 0; t < 10; ++t) {
      for (double& x : a) x = rng.uniform(-1, 1);
      const StepResult r = env.step(a.data());
      trace.push_back(r.reward);
      trace.insert(trace.end(), env.observation().begin(), env.observation().end());
    }
    return trace;
  };
  EXPECT_EQ(run(42), run(42));
  EXPECT_NE(run(42), run(43));
}

TEST(PvEnv, AnEpisodeDoesNotDependOnTheEpisodesBeforeIt) {
  // reset(seed) puts its hour's regulator state and the initial voltages in place: the same seed
  // gives the same episode whether or not other episodes ran first.
  PvEnv fresh(FeederSpec{}, builtin_data(), small_config());
  fresh.reset(77);
  PvEnv used(FeederSpec{}, builtin_data(), small_config());
  std::vector<double> a(2 * used.num_agents(), 0.7);
  for (std::uint64_t s = 1; s < 4; ++s) {
    used.reset(s);
    for (int t = 0; t < 5; ++t) used.step(a.data());
  }
  used.reset(77);
  EXPECT_EQ(fresh.observation(), used.observation());
  fresh.step(a.data());
  used.step(a.data());
  EXPECT_EQ(fresh.observation(), used.observation());
}

TEST(VectorEnv, ResultsDoNotDependOnTheThreadCount) {
  auto run = [](int threads) {
    VectorEnv venv(make_instance(FeederSpec{}, builtin_data(), small_config(5)), 3, threads);
    const int obs = venv.observation_size();
    std::vector<double> o(3 * obs), r(3);
    bool d[3], f[3];
    venv.reset(10, o.data());
    std::vector<double> trace = o;
    Rng rng(1);
    std::vector<double> a(3 * 2 * venv.num_agents());
    for (int t = 0; t < 45; ++t) {  // past one 20-step episode: auto-reset included
      for (double& x : a) x = rng.uniform(-1, 1);
      venv.step(a.data(), o.data(), r.data(), d, f);
      trace.insert(trace.end(), r.begin(), r.end());
      trace.insert(trace.end(), o.begin(), o.end());
    }
    return trace;
  };
  EXPECT_EQ(run(1), run(2));
}

// The vector env solves its environments' power flows in lockstep (those with the same
// regulator states share passes over their factors): each environment's observations and
// rewards are still bitwise those of the same environment stepped alone, resets included.
TEST(VectorEnv, StepsBitwiseAsItsEnvironmentsAloneWhileSharingSolves) {
  const auto instance = make_instance(FeederSpec{}, builtin_data(), small_config(5));
  const int envs = 4;
  for (int threads : {1, 2}) {
    VectorEnv venv(instance, envs, threads);
    std::vector<std::unique_ptr<PvEnv>> alone;
    const int obs = venv.observation_size(), n = venv.num_agents();
    std::vector<double> o(static_cast<size_t>(envs * obs)), r(envs);
    bool d[envs], f[envs];
    venv.reset(10, o.data());
    for (int k = 0; k < envs; ++k) {
      alone.push_back(std::make_unique<PvEnv>(instance));
      alone.back()->reset(10 + static_cast<std::uint64_t>(k));
    }
    Rng rng(1);
    std::vector<double> a(static_cast<size_t>(envs * 2 * n));
    for (int t = 0; t < 45; ++t) {  // past two 20-step episodes: auto-resets included
      for (double& x : a) x = rng.uniform(-1, 1);
      venv.step(a.data(), o.data(), r.data(), d, f);
      for (int k = 0; k < envs; ++k) {
        PvEnv& e = *alone[static_cast<size_t>(k)];
        const StepResult s = e.step(a.data() + 2 * n * k);
        ASSERT_EQ(r[static_cast<size_t>(k)], s.reward) << "env " << k << ", step " << t;
        ASSERT_EQ(d[k], s.done) << "env " << k << ", step " << t;
        if (s.done) e.reset();
        const std::vector<double> row(o.begin() + k * obs, o.begin() + (k + 1) * obs);
        ASSERT_EQ(row, e.observation()) << "env " << k << ", step " << t;
      }
    }
    // Two environments per thread share passes wherever their hours' regulator states agree.
    EXPECT_GT(venv.shared_solve_fraction(), 0.0) << threads << " threads";
  }
}

TEST(VectorEnv, EnvironmentKIsSeededSeedPlusK) {
  VectorEnv venv(make_instance(FeederSpec{}, builtin_data(), small_config(5)), 2, 1);
  std::vector<double> o(2 * venv.observation_size());
  venv.reset(20, o.data());
  PvEnv single(FeederSpec{}, builtin_data(), small_config(5));
  single.reset(21);
  const std::vector<double> second(o.begin() + venv.observation_size(), o.end());
  EXPECT_EQ(second, single.observation());
}

// The two autoreset conventions on the same instance and actions: with kNextStep the step that
// ends an episode returns its final observation and the next step resets instead of stepping
// (reward 0, neither flag, its action ignored), so each environment meets the same episodes as
// with kSameStep, one step later, bit for bit.
TEST(VectorEnv, NextStepAutoresetMeetsTheSameEpisodesOneStepLater) {
  EnvConfig c = small_config(5);
  c.episode_steps = 4;
  const auto instance = make_instance(FeederSpec{}, builtin_data(), c);
  VectorEnv same(instance, 1, 1, Autoreset::kSameStep), next(instance, 1, 1, Autoreset::kNextStep);
  const int obs = same.observation_size();
  std::vector<double> os(obs), on(obs), a(2 * same.num_agents());
  same.reset(30, os.data());
  next.reset(30, on.data());
  ASSERT_EQ(os, on);
  EnvStep last;
  auto step_next = [&] {
    next.advance([&](int, PvEnv& e) { e.begin_step(a.data()); },
                 [&](int, const PvEnv&, const EnvStep& s) { last = s; }, on.data());
  };
  Rng rng(3);
  std::vector<double> first_of_next_episode;
  int episodes_ended = 0;
  for (int t = 0; t < 14; ++t) {
    for (double& x : a) x = rng.uniform(-1, 1);
    double reward = 0;
    bool done = false, failed = false;
    same.step(a.data(), os.data(), &reward, &done, &failed);
    step_next();
    if (!first_of_next_episode.empty()) {  // the step after an end resets instead
      ASSERT_FALSE(last.stepped);
      EXPECT_FALSE(last.terminated() || last.truncated());
      EXPECT_EQ(on, first_of_next_episode) << "the reset step returns the new episode's start";
      first_of_next_episode.clear();
      step_next();
    }
    ASSERT_TRUE(last.stepped);
    EXPECT_EQ(last.result.reward, reward) << "step " << t;
    EXPECT_EQ(last.terminated(), failed);
    EXPECT_EQ(last.truncated(), done && !failed);
    if (done) {
      ++episodes_ended;
      first_of_next_episode = os;  // same-step: already the next episode's first observation
      EXPECT_NE(on, os) << "next-step returns the final observation";
    } else {
      EXPECT_EQ(on, os) << "step " << t;
    }
  }
  EXPECT_GE(episodes_ended, 2);
}

}  // namespace
}  // namespace gridrl::env

namespace gridrl::env {
namespace {

TEST(HourSets, TrainAndTestAreDisjointAndCoverTheData) {
  const int hours = 8760;
  const std::vector<int> all = hours_in_set(HourSet::kAll, hours);
  const std::vector<int> train = hours_in_set(HourSet::kTrain, hours);
  const std::vector<int> test = hours_in_set(HourSet::kTest, hours);
  ASSERT_EQ(static_cast<int>(all.size()), hours);
  EXPECT_EQ(train.size() + test.size(), all.size());
  EXPECT_EQ(test.size(), 73u * 24u);  // every fifth day of 365
  std::vector<int> seen(hours, 0);
  for (int h : train) ++seen[static_cast<size_t>(h)];
  for (int h : test) {
    ++seen[static_cast<size_t>(h)];
    EXPECT_EQ((h / 24) % 5, 4) << "hour " << h;
  }
  for (int h = 0; h < hours; ++h) EXPECT_EQ(seen[static_cast<size_t>(h)], 1) << "hour " << h;
  // Too short for a test day: every fifth hour is a test hour instead.
  const std::vector<int> short_test = hours_in_set(HourSet::kTest, 24 * 4);
  ASSERT_EQ(short_test.size(), 19u);  // hours 4, 9, ..., 94
  EXPECT_EQ(short_test.front(), 4);
  EXPECT_EQ(short_test.back(), 94);
  EXPECT_EQ(hours_in_set(HourSet::kTrain, 24 * 4).size(), 96u - 19u);
}

// One day of 1-minute rows (the European LV case): test rows are the minutes of hours 4, 9,
// 14 and 19; train and test partition the day.
TEST(HourSets, SubHourlyDataSplitByHours) {
  const int rows = 1440;
  const std::vector<int> train = hours_in_set(HourSet::kTrain, rows, 1.0);
  const std::vector<int> test = hours_in_set(HourSet::kTest, rows, 1.0);
  ASSERT_EQ(test.size(), 4u * 60u);
  ASSERT_FALSE(train.empty());
  EXPECT_EQ(train.size() + test.size(), static_cast<size_t>(rows));
  std::vector<int> seen(rows, 0);
  for (int r : train) ++seen[static_cast<size_t>(r)];
  for (int r : test) {
    ++seen[static_cast<size_t>(r)];
    EXPECT_EQ((r / 60) % 5, 4) << "minute " << r;
  }
  for (int r = 0; r < rows; ++r) EXPECT_EQ(seen[static_cast<size_t>(r)], 1) << "minute " << r;
  // Five days of 15-minute rows are split by days again: day 4 is rows 384..479.
  const std::vector<int> quarter_test = hours_in_set(HourSet::kTest, 5 * 96, 15.0);
  ASSERT_EQ(quarter_test.size(), 96u);
  EXPECT_EQ(quarter_test.front(), 384);
}

TEST(HourSets, EpisodesDrawOnlyFromTheirSet) {
  for (HourSet set : {HourSet::kTrain, HourSet::kTest}) {
    EnvConfig c;
    c.agents = gridrl::env::AgentChoice::evenly_spread(4);
    c.episode_steps = 2;
    c.hours = set;
    PvEnv env(FeederSpec{}, testing::builtin_load_data(28), c);
    for (std::uint64_t seed = 0; seed < 60; ++seed) {
      env.reset(seed);
      const bool test_day = (env.hour() / 24) % 5 == 4;
      EXPECT_EQ(test_day, set == HourSet::kTest) << hour_set_name(set) << " hour " << env.hour();
    }
  }
  // "all" draws exactly as before the split existed: hour = below(hours).
  EnvConfig c;
  c.agents = gridrl::env::AgentChoice::evenly_spread(4);
  PvEnv env(FeederSpec{}, testing::builtin_load_data(28), c);
  env.reset(3);
  Rng rng;
  rng.seed(3);
  EXPECT_EQ(env.hour(), static_cast<int>(rng.below(28 * 24)));
}

// Three days have test hours (every fifth hour); four hours have none, a clear error.
TEST(HourSets, DataWithoutATestHourIsAClearError) {
  EnvConfig c;
  c.agents = gridrl::env::AgentChoice::evenly_spread(4);
  c.hours = HourSet::kTest;
  PvEnv three_days(FeederSpec{}, testing::builtin_load_data(3), c);
  three_days.reset(1);
  EXPECT_EQ(three_days.hour() % 5, 4);
  auto four_hours = std::make_shared<data::LoadData>(*testing::builtin_load_data(1));
  four_hours->rows = 4;
  for (data::LoadSeries& s : four_hours->loads) {
    s.p_kw.resize(4);
    s.q_kvar.resize(4);
  }
  try {
    PvEnv env(FeederSpec{}, four_hours, c);
    ADD_FAILURE() << "no error for four hours of data";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("4 rows of 60 min, too few for a test set"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace gridrl::env

namespace gridrl::env {
namespace {

TEST(PvEnv, VoltageSensitivityLeavesTheStateAndIsPositiveOnTheDiagonal) {
  EnvConfig c;
  c.agents = gridrl::env::AgentChoice::evenly_spread(6);
  PvEnv env(FeederSpec{}, testing::builtin_load_data(28), c);
  env.reset(5);
  const std::vector<double> obs = env.observation();
  const std::vector<double> m = FeederProbe(&env).voltage_sensitivity();
  ASSERT_EQ(m.size(), 36u);
  for (int i = 0; i < 6; ++i) {
    const double own = m[static_cast<size_t>(i * 6 + i)];
    EXPECT_GT(own, 1e-4) << "injecting Q raises the own voltage, agent " << i;
    for (int j = 0; j < 6; ++j) EXPECT_TRUE(std::isfinite(m[static_cast<size_t>(i * 6 + j)]));
  }
  EXPECT_EQ(env.observation(), obs);
  // The environment steps on as before.
  std::vector<double> hold(12, 0.0);
  EXPECT_FALSE(env.step(hold.data()).powerflow_failed);
}

}  // namespace
}  // namespace gridrl::env
