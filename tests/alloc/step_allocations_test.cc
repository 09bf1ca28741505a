// The RL step allocates nothing: setting every load's P and Q and re-solving, and the
// environment's step (docs/benchmarks.md). Counted by counting_new.cc's operator new, which only
// this executable links; in a sanitizer build there is no count and every test skips.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "allocation_count.h"
#include "builtin_data.h"
#include "env/pv_env.h"
#include "env/vector_env.h"
#include "session/feeder.h"
#include "session/session.h"
#include "test_support.h"

namespace gridrl {
namespace {

#define SKIP_UNLESS_COUNTING()                                                            \
  if (!alloc_test::counting())                                                            \
  GTEST_SKIP() << "a sanitizer build: AddressSanitizer replaces operator new itself, so " \
                  "allocations are counted only in the other builds"

constexpr int kSteps = 200;

// U(lo, hi) from the raw draws (no distribution object: the draws themselves must not allocate,
// and std::mt19937_64 does not).
double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

// After the script and its first solve (controls act there, then are frozen): kSteps times every
// enabled load's kW and kvar at base x U(0.8, 1.2), then a warm solve to 1e-4, as
// `gridrl bench powerflow` times it. Returns the allocations of all those steps together.
std::uint64_t powerflow_step_allocations(const session::FeederSpec& feeder, int* failures) {
  session::Session session;
  session::load_feeder(&session, feeder);
  session.ensure_solved();
  EXPECT_TRUE(session.last().last.converged()) << session.last().last.report();
  powerflow::PowerFlow& pf = session.powerflow();
  powerflow::SolveOptions options = session.options();
  options.tolerance = 1e-4;
  struct Base {
    int injection;
    double p_kw, q_kvar;
  };
  std::vector<Base> loads;
  for (size_t i = 0; i < session.circuit().loads.size(); ++i) {
    const int k = pf.load_injection(i);
    if (k >= 0) loads.push_back({k, pf.injection_p_kw(k), pf.injection_q_kvar(k)});
  }
  EXPECT_FALSE(loads.empty());
  std::mt19937_64 rng(1);
  *failures = 0;
  const std::uint64_t before = alloc_test::allocations();
  for (int s = 0; s < kSteps; ++s) {
    for (const Base& l : loads) {
      pf.set_injection_power(l.injection, l.p_kw * uniform(rng, 0.8, 1.2),
                             l.q_kvar * uniform(rng, 0.8, 1.2));
    }
    if (!pf.solve(options).converged()) ++*failures;
  }
  return alloc_test::allocations() - before;
}

TEST(StepAllocations, TheCountSeesAnAllocation) {
  SKIP_UNLESS_COUNTING();
  const std::uint64_t before = alloc_test::allocations();
  auto p = std::make_unique<std::vector<double>>(100);
  EXPECT_EQ(alloc_test::allocations() - before, 2u) << "the vector object and its storage";
}

TEST(StepAllocations, PowerFlowStepOnTheBuiltinFeeder) {
  SKIP_UNLESS_COUNTING();
  int failures = 0;
  EXPECT_EQ(powerflow_step_allocations(session::FeederSpec{"", 1}, &failures), 0u);
  EXPECT_EQ(failures, 0);
}

TEST(StepAllocations, PowerFlowStepOnTheSharedFeeders) {
  SKIP_UNLESS_COUNTING();
  const std::vector<std::string> scripts = {
      "data/iowa240/opendss/Master.dss", "feeders/123Bus/IEEE123Master.dss",
      "feeders/13Bus/IEEE13Nodeckt.dss", "feeders/8500-Node/Run_8500Node.dss"};
  int found = 0;
  for (const std::string& relative : scripts) {
    const std::string script = test_support::shared_path(relative);
    if (script.empty()) continue;
    ++found;
    int failures = 0;
    EXPECT_EQ(powerflow_step_allocations(session::FeederSpec{script, 1}, &failures), 0u)
        << relative;
    EXPECT_EQ(failures, 0) << relative;
  }
  if (found == 0) {
    if (!test_support::data_skips_allowed()) FAIL() << "../shared is present but has no feeder";
    GTEST_SKIP() << "no ../shared feeders (the built-in feeder's test still runs)";
  }
}

env::EnvConfig env_config() {
  env::EnvConfig c;
  c.agents = gridrl::env::AgentChoice{};
  c.episode_steps = kSteps + 1;  // the counted steps stay inside one episode
  return c;
}

// Random actions in [-1, 1] for every agent, one row per environment.
std::vector<double> random_actions(std::mt19937_64& rng, size_t size) {
  std::vector<double> a(size);
  for (double& x : a) x = uniform(rng, -1, 1);
  return a;
}

// One environment's step (reset is not a step: it draws a new row of data and may allocate).
TEST(StepAllocations, EnvStep) {
  SKIP_UNLESS_COUNTING();
  env::PvEnv env(
      env::make_instance(session::FeederSpec{}, testing::builtin_load_data(28), env_config()));
  env.reset(7);
  std::mt19937_64 rng(2);
  const std::vector<double> actions =
      random_actions(rng, static_cast<size_t>(2 * env.num_agents() * kSteps));
  const std::uint64_t before = alloc_test::allocations();
  bool ended = false;
  for (int s = 0; s < kSteps; ++s) {
    const bool done = env.step(actions.data() + 2 * env.num_agents() * s).done;
    ended = ended || done;
  }
  EXPECT_EQ(alloc_test::allocations() - before, 0u);
  EXPECT_FALSE(ended) << "an episode ended inside the counted steps";
}

// K environments stepped together on the pool, as training and Python step them.
void expect_vector_steps_allocate_nothing(int threads) {
  constexpr int kEnvs = 3;
  env::VectorEnv venv(
      env::make_instance(session::FeederSpec{}, testing::builtin_load_data(28), env_config()),
      kEnvs, threads);
  const size_t n = static_cast<size_t>(venv.num_agents());
  std::vector<double> obs(kEnvs * static_cast<size_t>(venv.observation_size()));
  std::vector<double> rewards(kEnvs);
  bool dones[kEnvs] = {}, failed[kEnvs] = {};
  venv.reset(7, obs.data());
  std::mt19937_64 rng(3);
  const std::vector<double> actions = random_actions(rng, kEnvs * 2 * n * kSteps);
  const std::uint64_t before = alloc_test::allocations();
  int ended = 0;
  for (int s = 0; s < kSteps; ++s) {
    venv.step(actions.data() + kEnvs * 2 * n * static_cast<size_t>(s), obs.data(), rewards.data(),
              dones, failed);
    for (bool d : dones) ended += d ? 1 : 0;
  }
  EXPECT_EQ(alloc_test::allocations() - before, 0u) << threads << " thread(s)";
  EXPECT_EQ(ended, 0) << "an episode ended inside the counted steps";
}

TEST(StepAllocations, VectorEnvStepOnOneThread) {
  SKIP_UNLESS_COUNTING();
  expect_vector_steps_allocate_nothing(1);
}

TEST(StepAllocations, VectorEnvStepOnTwoThreads) {
  SKIP_UNLESS_COUNTING();
  expect_vector_steps_allocate_nothing(2);
}

}  // namespace
}  // namespace gridrl
