// The oracle (src/oracle): on a two-bus circuit against the optimum found by hand from the
// problem's structure, on two agents against a brute-force grid, and on the built-in feeder
// against seeded feasible perturbations (each solved exactly through probe()); its voltages and
// reward re-checked by the environment's own step; never below a baseline on the same episodes;
// the environment left as it was by its probes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "builtin_data.h"
#include "control/baselines.h"
#include "control/evaluate.h"
#include "data/load_data.h"
#include "dss/script_dir.h"
#include "env/feeder_probe.h"
#include "env/pv_env.h"
#include "oracle/oracle_controller.h"
#include "oracle/step_optimum.h"
#include "test_support.h"

namespace gridrl::oracle {
namespace {

using env::EnvConfig;
using env::PvEnv;

// A source, a line and one load with a PV inverter behind it.
std::string two_bus_script(double source_pu, double r_ohm, double x_ohm) {
  const std::string r = std::to_string(r_ohm), x = std::to_string(x_ohm);
  return "Clear\nNew Circuit.twobus basekV=12.47 pu=" + std::to_string(source_pu) +
         " phases=3 bus1=src MVAsc3=200000 MVAsc1=200000\n"
         "New Line.cable bus1=src bus2=house phases=3 R1=" +
         r + " X1=" + x + " R0=" + r + " X0=" + x +
         " length=1 units=none\n"
         "New Load.house bus1=house phases=3 kV=12.47 kW=100 kvar=20 model=1\n"
         "Set VoltageBases=[12.47]\nCalcVoltageBases\nSolve\n";
}

// Where reactive power alone holds the voltage (R/X 1, source at 1.03 pu, k 3), and where it
// cannot (a cable of R/X 4, k 6): P must be curtailed, on the circle.
const std::string kQSuffices = two_bus_script(1.03, 10, 10);
const std::string kCurtails = two_bus_script(1.0, 30, 7.5);

std::shared_ptr<const data::LoadData> constant_load_data() {
  return testing::constant_load_data({{"house", 100, 20}});
}

EnvConfig two_bus_config(double pv_scale) {
  EnvConfig c;
  c.agents = gridrl::env::AgentChoice{};
  c.pv_scale = pv_scale;
  c.episode_steps = 5;
  c.delta = 0.03;
  return c;
}

// The one-agent optimum by hand. For a given P the best Q is the one that brings V to the
// band's edge (V falls as Q is absorbed), or all the absorption the circle leaves; the reward
// is then a function of P alone, maximized by a fine scan refined by golden sections.
struct HandOptimum {
  double p_kw, q_kvar, merit;
};

HandOptimum hand_optimum(PvEnv* env, double band_pu) {
  const double s = env->s_kva(0), p_env = env->p_env_kw(0);
  auto voltage = [&](double p, double q) {
    double v = 0, r = 0;
    EXPECT_TRUE(env::FeederProbe(env).probe(&p, &q, 1e-11, &v, &r));
    return v;
  };
  auto best_q = [&](double p) {
    const double q_room = std::sqrt(std::max(0.0, s * s - p * p));
    if (voltage(p, -q_room) > 1 + band_pu) return -q_room;  // every kvar absorbed
    if (voltage(p, 0.0) <= 1 + band_pu) return 0.0;
    double lo = -q_room, hi = 0.0;  // V(lo) <= edge < V(hi)
    for (int k = 0; k < 80; ++k) {
      const double mid = 0.5 * (lo + hi);
      (voltage(p, mid) > 1 + band_pu ? hi : lo) = mid;
    }
    return lo;
  };
  auto merit = [&](double p) {
    const double v = voltage(p, best_q(p));
    return std::min(band_pu - std::fabs(1 - v), 0.0) / 0.05 + env->solar_term_per_kw(0) * p;
  };
  double best_p = 0, best = -1e300;
  for (int k = 0; k <= 200; ++k) {
    const double p = p_env * k / 200.0;
    if (merit(p) > best) best = merit(p), best_p = p;
  }
  double lo = std::max(0.0, best_p - p_env / 200), hi = std::min(p_env, best_p + p_env / 200);
  for (int k = 0; k < 60; ++k) {
    const double a = hi - 0.618 * (hi - lo), b = lo + 0.618 * (hi - lo);
    (merit(a) >= merit(b) ? hi : lo) = merit(a) >= merit(b) ? b : a;
  }
  const double p = 0.5 * (lo + hi);
  return {p, best_q(p), merit(p)};
}

TEST(Oracle, TwoBusOptimumMatchesTheHandSolvedOne) {
  testing::ScriptDir d;
  for (bool curtails : {false, true}) {
    SCOPED_TRACE(curtails ? "P curtailed" : "Q suffices");
    const std::string script = d.write("twobus.dss", curtails ? kCurtails : kQSuffices);
    PvEnv env(env::FeederSpec{script}, constant_load_data(), two_bus_config(curtails ? 6 : 3));
    ASSERT_EQ(env.num_agents(), 1);
    std::uint64_t seed = 3;  // an episode of strong sun (p_env ~ U[0, k x])
    env.reset(seed);
    while (env.p_env_kw(0) < 0.9 * env.p_rated_kw(0)) env.reset(++seed);
    OracleOptions o;
    const StepOptimum opt = optimize_step(&env, o);
    EXPECT_TRUE(opt.stationary) << opt.stop_reason;
    const double band = env.config().delta - o.band_margin_pu;
    const HandOptimum hand = hand_optimum(&env, band);
    const double s = env.s_kva(0);
    EXPECT_NEAR(opt.p_kw[0], hand.p_kw, 1e-6 * s);
    // Inside the band the reward and the search's merit agree.
    EXPECT_NEAR(opt.reward, hand.merit, 1e-9);
    EXPECT_LE(opt.v_pu[0], 1 + band + 1e-9);
    EXPECT_LT(opt.start_reward, 0.0) << "MPPT is outside the band";
    EXPECT_LE(opt.p_kw[0] * opt.p_kw[0] + opt.q_kvar[0] * opt.q_kvar[0], s * s * (1 + 1e-12));
    if (curtails) {
      EXPECT_LT(opt.p_kw[0], 0.99 * env.p_env_kw(0)) << "this case needs curtailment";
      EXPECT_NEAR(std::hypot(opt.p_kw[0], opt.q_kvar[0]), s, 1e-6 * s) << "on the circle";
      EXPECT_NEAR(opt.v_pu[0], 1 + band, 1e-7) << "at the band's edge";
    } else {
      EXPECT_EQ(opt.p_kw[0], env.p_env_kw(0)) << "no curtailment where Q suffices";
    }
  }
}

TEST(Oracle, ItsVoltagesAndRewardAreTheEnvironmentsOwn) {
  testing::ScriptDir d;
  PvEnv env(env::FeederSpec{d.write("twobus.dss", kCurtails)}, constant_load_data(),
            two_bus_config(6.0));
  env.reset(5);
  OracleController oracle(&env);
  oracle.reset(env);
  const StepOptimum& opt = oracle.last_optimum();
  double p = 0, q = 0;
  oracle.act(env, &p, &q);
  for (int t = 0; t < 3; ++t) {
    const env::StepResult r = env.step_setpoints(&p, &q);
    ASSERT_FALSE(r.powerflow_failed);
    EXPECT_NEAR(env.v_pu(0), opt.v_pu[0], 1e-6);
    EXPECT_NEAR(r.reward, opt.reward, 1e-6);
    EXPECT_FALSE(env.violates(0));
  }
}

TEST(Oracle, ProbesLeaveTheEnvironmentAsItWas) {
  EnvConfig c;
  c.agents = gridrl::env::AgentChoice::evenly_spread(6);
  c.episode_steps = 10;
  c.pv_scale = 4;
  PvEnv probed(env::FeederSpec{}, testing::builtin_load_data(28), c);
  PvEnv plain(env::FeederSpec{}, testing::builtin_load_data(28), c);
  probed.reset(11);
  plain.reset(11);
  (void)optimize_step(&probed);
  std::vector<double> actions(12, 0.3);
  for (int t = 0; t < 4; ++t) {
    const env::StepResult a = probed.step(actions.data()), b = plain.step(actions.data());
    EXPECT_EQ(a.reward, b.reward);
    EXPECT_EQ(probed.observation(), plain.observation());
  }
}

TEST(Oracle, NoBaselineBeatsItOnTheSameEpisodes) {
  EnvConfig c;
  c.agents = gridrl::env::AgentChoice::evenly_spread(12);
  c.episode_steps = 30;
  c.pv_scale = 4;
  c.delta = 0.02;
  PvEnv env(env::FeederSpec{}, testing::builtin_load_data(28), c);
  control::EvaluationOptions eo;
  eo.episodes = 3;
  eo.seed = 7;
  OracleController oracle(&env);
  const control::EvaluationResult best = control::evaluate(&env, &oracle, eo);
  EXPECT_EQ(best.violation_fraction, 0.0);
  EXPECT_EQ(oracle.stats().stationary, eo.episodes);
  for (const std::string& name : control::baseline_names()) {
    for (control::Priority pr : {control::Priority::kReactive, control::Priority::kActive}) {
      control::BaselineOptions bo;
      bo.priority = pr;
      auto baseline = control::make_baseline(name, bo);
      const control::EvaluationResult r = control::evaluate(&env, baseline.get(), eo);
      EXPECT_GE(best.mean_episode_reward, r.mean_episode_reward - 1e-9) << name;
    }
  }
}

// The oracle's objective written out here: the mean over agents of the voltage term on the
// band it keeps (delta less its margin) plus the solar term, at setpoints (p, q) solved by
// probe(). False when the power flow fails.
bool merit_by_hand(PvEnv* env, double band_pu, const std::vector<double>& p,
                   const std::vector<double>& q, double* merit) {
  const int n = env->num_agents();
  std::vector<double> v(static_cast<size_t>(n));
  double reward = 0;
  if (!env::FeederProbe(env).probe(p.data(), q.data(), 1e-11, v.data(), &reward)) return false;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double vi = v[static_cast<size_t>(i)];
    sum += std::min(band_pu - std::fabs(1 - vi), 0.0) / 0.05 +
           env->solar_term_per_kw(i) * p[static_cast<size_t>(i)];
  }
  *merit = sum / n;
  return true;
}

// (p, q) moved into the inverter's limits: 0 <= P <= p_env, P^2 + Q^2 <= S^2 (Q shortened).
void into_limits(const PvEnv& env, int i, double* p, double* q) {
  const double s = env.s_kva(i);
  *p = std::clamp(*p, 0.0, env.p_env_kw(i));
  const double room = std::sqrt(std::max(0.0, s * s - (*p) * (*p)));
  *q = std::clamp(*q, -room, room);
}

// No feasible move nearby does better: seeded random perturbations of a few agents' setpoints
// (up to 1% and 5% of S), each solved exactly, never raise the oracle's own objective.
TEST(Oracle, NoFeasiblePerturbationImprovesItsOptimum) {
  EnvConfig c;
  c.agents = gridrl::env::AgentChoice::evenly_spread(10);
  c.pv_scale = 4;
  c.delta = 0.02;
  PvEnv env(env::FeederSpec{}, testing::builtin_load_data(28), c);
  OracleOptions o;
  const double band = c.delta - o.band_margin_pu;
  std::mt19937_64 rng(19);
  for (std::uint64_t seed : {3u, 8u}) {
    env.reset(seed);
    const StepOptimum opt = optimize_step(&env, o);
    double best = 0;
    ASSERT_TRUE(merit_by_hand(&env, band, opt.p_kw, opt.q_kvar, &best));
    const int n = env.num_agents();
    std::vector<double> mppt_p(static_cast<size_t>(n)), zeros(mppt_p.size(), 0.0);
    for (int i = 0; i < n; ++i) mppt_p[static_cast<size_t>(i)] = env.p_env_kw(i);
    double mppt = 0;
    ASSERT_TRUE(merit_by_hand(&env, band, mppt_p, zeros, &mppt));
    ASSERT_LT(mppt, best - 1e-3) << "the episode needs control: MPPT violates the band";
    int tried = 0;
    for (double size : {0.01, 0.05}) {
      std::uniform_real_distribution<double> move(-size, size);
      std::uniform_int_distribution<int> agent(0, n - 1);
      for (int k = 0; k < 60; ++k) {
        std::vector<double> p = opt.p_kw, q = opt.q_kvar;
        for (int m = 0; m < 3; ++m) {
          const int i = agent(rng);
          const size_t u = static_cast<size_t>(i);
          p[u] += move(rng) * env.s_kva(i);
          q[u] += move(rng) * env.s_kva(i);
          into_limits(env, i, &p[u], &q[u]);
        }
        double m = 0;
        if (!merit_by_hand(&env, band, p, q, &m)) continue;
        ++tried;
        EXPECT_LE(m, best + 1e-6) << "seed " << seed << ", move of " << size << " S, try " << k;
      }
    }
    EXPECT_GT(tried, 100);
  }
}

// Two agents on a resistive cable, one behind the other: every point of a grid over both
// inverters' feasible sets (13 P levels x 13 Q levels each) is no better than the oracle.
TEST(Oracle, NoPointOfABruteForceGridOfTwoAgentsBeatsIt) {
  testing::ScriptDir d;
  const std::string script =
      d.write("two_agents.dss",
              "Clear\nNew Circuit.two basekV=12.47 pu=1.0 phases=3 bus1=src MVAsc3=200000 "
              "MVAsc1=200000\n"
              "New Line.a bus1=src bus2=near phases=3 R1=12 X1=4 R0=12 X0=4 length=1 units=none\n"
              "New Line.b bus1=near bus2=far phases=3 R1=12 X1=4 R0=12 X0=4 length=1 units=none\n"
              "New Load.near bus1=near phases=3 kV=12.47 kW=100 kvar=20 model=1\n"
              "New Load.far bus1=far phases=3 kV=12.47 kW=80 kvar=10 model=1\n"
              "Set VoltageBases=[12.47]\nCalcVoltageBases\nSolve\n");
  EnvConfig c = two_bus_config(6);
  PvEnv env(env::FeederSpec{script},
            testing::constant_load_data({{"near", 100, 20}, {"far", 80, 10}}), c);
  ASSERT_EQ(env.num_agents(), 2);
  std::uint64_t seed = 1;
  env.reset(seed);
  while (env.p_env_kw(0) < 0.7 * env.p_rated_kw(0) || env.p_env_kw(1) < 0.7 * env.p_rated_kw(1)) {
    env.reset(++seed);
  }
  OracleOptions o;
  const double band = c.delta - o.band_margin_pu;
  const StepOptimum opt = optimize_step(&env, o);
  double best = 0;
  ASSERT_TRUE(merit_by_hand(&env, band, opt.p_kw, opt.q_kvar, &best));
  // Each agent's grid: P at 13 levels of [0, p_env], Q at 13 levels across what the circle
  // leaves at that P.
  const int levels = 13;
  auto point = [&](int i, int k, double* p, double* q) {
    const double s = env.s_kva(i);
    *p = env.p_env_kw(i) * (k / levels) / (levels - 1);
    const double room = std::sqrt(std::max(0.0, s * s - (*p) * (*p)));
    *q = -room + 2 * room * (k % levels) / (levels - 1);
  };
  double grid_best = -1e300, mppt = 0;
  ASSERT_TRUE(merit_by_hand(&env, band, {env.p_env_kw(0), env.p_env_kw(1)}, {0, 0}, &mppt));
  std::vector<double> p(2), q(2);
  for (int a = 0; a < levels * levels; ++a) {
    point(0, a, &p[0], &q[0]);
    for (int b = 0; b < levels * levels; ++b) {
      point(1, b, &p[1], &q[1]);
      double m = 0;
      if (merit_by_hand(&env, band, p, q, &m)) grid_best = std::max(grid_best, m);
    }
  }
  EXPECT_GT(grid_best, mppt + 1e-3) << "the grid finds better than MPPT: the case needs control";
  EXPECT_GE(best, grid_best - 1e-9) << "oracle " << best << ", grid " << grid_best;
  std::printf("[ measured ] two agents: oracle %.6f, best of the grid %.6f, MPPT %.6f\n", best,
              grid_best, mppt);
}

// The exact sensitivities (the default) and the finite-difference reference lead the search to
// the same optimum: the same reward to 1e-6 relative, episode by episode.
void expect_exact_equals_finite_differences(PvEnv* env, int episodes) {
  for (int e = 0; e < episodes; ++e) {
    env->reset(static_cast<std::uint64_t>(11 + e));
    OracleOptions exact, fd;
    fd.exact_sensitivities = false;
    const StepOptimum a = optimize_step(env, exact);
    const StepOptimum b = optimize_step(env, fd);
    EXPECT_NEAR(a.reward, b.reward, 1e-6 * std::max(1.0, std::fabs(b.reward))) << "episode " << e;
    EXPECT_LT(a.power_flows, b.power_flows) << "one solve per linearization";
  }
}

TEST(Oracle, ExactSensitivitiesReachTheFiniteDifferenceOptimum) {
  EnvConfig c;
  c.pv_scale = 4;
  PvEnv env(env::FeederSpec{}, testing::builtin_load_data(), c);
  expect_exact_equals_finite_differences(&env, 2);
}

// Starting each linearization's LP from the last basis (with the cuts it held tight) changes the
// search's path, not where it ends: the same reward as from slack bases, where Q suffices and
// where the optimum curtails (circle cuts tight).
TEST(Oracle, ACarriedBasisReachesTheColdStartOptimum) {
  for (const double inverter_ratio : {env::kDefaultInverterRatio, 1.0}) {
    EnvConfig c;
    c.pv_scale = 6;
    c.scenario = env::ScenarioMode::kSolar;
    c.inverter_ratio = inverter_ratio;
    c.delta = 0.01;
    PvEnv env(env::FeederSpec{}, testing::builtin_load_data(), c);
    for (int e = 0; e < 2; ++e) {
      env.reset(static_cast<std::uint64_t>(21 + e));
      OracleOptions warm, cold;
      cold.carry_basis = false;
      const StepOptimum a = optimize_step(&env, warm);
      const StepOptimum b = optimize_step(&env, cold);
      EXPECT_TRUE(a.stationary && b.stationary) << a.stop_reason << " / " << b.stop_reason;
      EXPECT_NEAR(a.reward, b.reward, 1e-6 * std::max(1.0, std::fabs(b.reward)))
          << "R " << inverter_ratio << ", episode " << e;
    }
  }
}

TEST(Oracle, ExactSensitivitiesReachTheFiniteDifferenceOptimumOnIowa) {
  const std::string model = test_support::shared_path("data/iowa240/opendss/Master.dss");
  const std::string index = test_support::shared_path("data/iowa240/loads/csv/load_index.csv");
  if (model.empty() || index.empty()) GRIDRL_SKIP_DATA_TEST("../shared/data/iowa240 is absent");
  EnvConfig c;
  c.pv_scale = 4;
  PvEnv env(env::FeederSpec{model}, std::make_shared<data::LoadData>(data::read_load_index(index)),
            c);
  expect_exact_equals_finite_differences(&env, 2);
}

}  // namespace
}  // namespace gridrl::oracle
