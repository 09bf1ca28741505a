// Inverter sizing (--inverter-ratio R, docs/problem.md "Sizing"): the PV's rated power
// p_rated = k Pmax is the largest p_env, the inverter's S = R p_rated; the default R = 1/0.9
// is the sizing from before R was an option (S = k Pmax / 0.9).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "builtin_data.h"
#include "common/error.h"
#include "env/pv_env.h"
#include "problem/problem.h"

namespace gridrl::env {
namespace {

std::shared_ptr<const data::LoadData> builtin_data() { return testing::builtin_load_data(28); }

EnvConfig config_with_ratio(double ratio, ScenarioMode scenario = ScenarioMode::kPaper) {
  EnvConfig c;
  c.agents = gridrl::env::AgentChoice::evenly_spread(8);
  c.episode_steps = 5;
  c.inverter_ratio = ratio;
  c.scenario = scenario;
  return c;
}

TEST(InverterRatio, SIsRTimesTheRatedPowerKPmax) {
  for (double ratio : {1.0, 1.05}) {
    PvEnv env(FeederSpec{}, builtin_data(), config_with_ratio(ratio));
    ASSERT_EQ(env.num_agents(), 8);
    for (int i = 0; i < env.num_agents(); ++i) {
      const double largest_p_env_kw = 2.0 * env.agents()[static_cast<size_t>(i)].peak_load_kw;
      EXPECT_GT(largest_p_env_kw, 0);
      EXPECT_EQ(env.p_rated_kw(i), largest_p_env_kw) << "R " << ratio;
      EXPECT_EQ(env.s_kva(i), ratio * largest_p_env_kw) << "R " << ratio;
    }
  }
}

TEST(InverterRatio, TheDefaultIsTheEarlierSizing) {
  EXPECT_EQ(EnvConfig{}.inverter_ratio, 1.0 / 0.9);
  PvEnv env(FeederSpec{}, builtin_data(), config_with_ratio(kDefaultInverterRatio));
  for (int i = 0; i < env.num_agents(); ++i) {
    const double k_pmax_kw = 2.0 * env.agents()[static_cast<size_t>(i)].peak_load_kw;
    // The arithmetic of the earlier code, to the bit (default runs reproduce earlier ones).
    EXPECT_EQ(env.s_kva(i), k_pmax_kw / 0.9);
    EXPECT_EQ(env.p_rated_kw(i), 0.9 * (k_pmax_kw / 0.9));
    EXPECT_NEAR(env.p_rated_kw(i), k_pmax_kw, 1e-12 * k_pmax_kw);
  }
}

TEST(InverterRatio, PEnvNeverExceedsTheRatedPower) {
  for (ScenarioMode scenario : {ScenarioMode::kPaper, ScenarioMode::kSolar}) {
    EnvConfig c = config_with_ratio(1.0, scenario);
    c.latitude_deg = 0;  // the built-in data are January's: near the equator the sun stands high
    c.cloud_min = 1;     // and no clouds, so that solar p_env comes near p_rated
    PvEnv env(FeederSpec{}, builtin_data(), c);
    double largest_fraction = 0;
    for (std::uint64_t seed = 1; seed <= 40; ++seed) {
      env.reset(seed);
      for (int i = 0; i < env.num_agents(); ++i) {
        EXPECT_LE(env.p_env_kw(i), env.p_rated_kw(i)) << scenario_name(scenario);
        largest_fraction = std::max(largest_fraction, env.p_env_kw(i) / env.p_rated_kw(i));
      }
    }
    EXPECT_GT(largest_fraction, 0.8) << scenario_name(scenario);  // the draws do reach up
  }
}

// Asks every inverter for P = p_env and far more Q than it has: it gets sqrt(S^2 - p_env^2).
std::vector<double> q_room_at_mppt_kvar(PvEnv* env) {
  const int n = env->num_agents();
  std::vector<double> p(n), q(n);
  for (int i = 0; i < n; ++i) {
    p[i] = env->p_env_kw(i);
    q[i] = 10 * env->s_kva(i);
  }
  EXPECT_FALSE(env->step_setpoints(p.data(), q.data()).powerflow_failed);
  std::vector<double> room(n);
  for (int i = 0; i < n; ++i) room[i] = env->q_kvar(i);
  return room;
}

TEST(InverterRatio, WithRatioOneThereIsNoQRoomAtTheLargestPEnv) {
  PvEnv env(FeederSpec{}, builtin_data(), config_with_ratio(1.0));
  env.reset(3);
  const std::vector<double> room = q_room_at_mppt_kvar(&env);
  for (int i = 0; i < env.num_agents(); ++i) {
    const double s = env.s_kva(i), p_rated = env.p_rated_kw(i), p_env = env.p_env_kw(i);
    EXPECT_EQ(s, p_rated);  // so at p_env = p_rated the circle leaves sqrt(S^2 - S^2) = 0
    EXPECT_EQ(std::sqrt(s * s - p_rated * p_rated), 0.0);
    EXPECT_NEAR(room[static_cast<size_t>(i)], std::sqrt(p_rated * p_rated - p_env * p_env),
                1e-9 * s);
  }
  // With R = 1.05 the same p_env leaves more room: sqrt(1.05^2 - 1) = 32% of p_rated at least.
  PvEnv larger(FeederSpec{}, builtin_data(), config_with_ratio(1.05));
  larger.reset(3);
  const std::vector<double> larger_room = q_room_at_mppt_kvar(&larger);
  for (int i = 0; i < larger.num_agents(); ++i) {
    EXPECT_EQ(larger.p_env_kw(i), env.p_env_kw(i));  // R changes S, not the PV
    EXPECT_GE(larger_room[static_cast<size_t>(i)],
              std::sqrt(1.05 * 1.05 - 1) * larger.p_rated_kw(i) * (1 - 1e-12));
  }
}

TEST(InverterRatio, ARatioBelowOneOrNotFiniteIsAnErrorNamingTheOption) {
  for (double bad : {0.9, std::nan(""), std::numeric_limits<double>::infinity()}) {
    std::string why;
    EXPECT_FALSE(config_with_ratio(bad).IsValid(&why)) << bad;
    EXPECT_NE(why.find("inverter-ratio"), std::string::npos) << why;
    EXPECT_NE(why.find("largest p_env"), std::string::npos) << why;
    EXPECT_THROW({ PvEnv env(FeederSpec{}, builtin_data(), config_with_ratio(bad)); }, Error);
  }
  std::string why;
  EXPECT_TRUE(config_with_ratio(1.0).IsValid(&why)) << why;
}

TEST(InverterRatio, SettingsJsonKeepsTheRatioAndAFileWithoutItReadsTheDefault) {
  problem::ProblemSettings p;
  p.config.inverter_ratio = 1.05;
  nlohmann::json j = problem::to_json(p);
  EXPECT_EQ(j["inverter_ratio"], 1.05);
  const problem::ProblemSettings defaults;
  const problem::ProblemSettings read = problem::problem_from_json(j, defaults);
  EXPECT_EQ(read.config.inverter_ratio, 1.05);
  j.erase("inverter_ratio");  // a policy.json written before the option existed
  const problem::ProblemSettings old = problem::problem_from_json(j, defaults);
  EXPECT_EQ(old.config.inverter_ratio, kDefaultInverterRatio);
}

}  // namespace
}  // namespace gridrl::env
