// A non-finite action is found and named by environment, agent, load and component
// (env/action_check.h), as Python's step refuses it.
#include "env/action_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "builtin_data.h"

namespace gridrl::env {
namespace {

TEST(ActionCheck, NamesTheEnvironmentAgentLoadAndComponent) {
  EnvConfig c;
  c.agents = gridrl::env::AgentChoice::evenly_spread(5);
  c.episode_steps = 4;
  VectorEnv venv(make_instance(FeederSpec{}, testing::builtin_load_data(28), c), 2, 1);
  const int n = venv.num_agents();
  ASSERT_EQ(n, 5);
  std::vector<double> a(static_cast<size_t>(2 * 2 * n), 0.5);
  EXPECT_EQ(non_finite_action(venv, a.data()), "");

  const std::string load = venv.env(1).agents()[3].load_name;
  a[static_cast<size_t>(2 * n + 2 * 3 + 1)] = std::nan("");  // environment 1, agent 3, Q
  EXPECT_EQ(non_finite_action(venv, a.data()),
            "environment 1, agent 3 (load '" + load + "'), action component Q is NaN");
  // The first one is named: environment 0's P of agent 4 comes before it.
  a[2 * 4] = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(non_finite_action(venv, a.data()), "environment 0, agent 4 (load '" +
                                                   venv.env(0).agents()[4].load_name +
                                                   "'), action component P is -inf");
  // One environment's actions: no environment to name.
  a[2 * 4] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(
      non_finite_action(venv.env(0), a.data()),
      "agent 4 (load '" + venv.env(0).agents()[4].load_name + "'), action component P is inf");
}

}  // namespace
}  // namespace gridrl::env
