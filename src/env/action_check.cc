#include "env/action_check.h"

#include <cmath>

namespace gridrl::env {

std::string non_finite_action(const PvEnv& env, const double* actions) {
  const int n = env.num_agents();
  for (int i = 0; i < 2 * n; ++i) {
    const double a = actions[i];
    if (std::isfinite(a)) continue;
    const int agent = i / 2;
    return "agent " + std::to_string(agent) + " (load '" +
           env.agents()[static_cast<size_t>(agent)].load_name + "'), action component " +
           (i % 2 == 0 ? "P" : "Q") + " is " + (std::isnan(a) ? "NaN" : (a > 0 ? "inf" : "-inf"));
  }
  return "";
}

std::string non_finite_action(const VectorEnv& venv, const double* actions) {
  const int width = 2 * venv.num_agents();
  for (int k = 0; k < venv.num_envs(); ++k) {
    const std::string where = non_finite_action(venv.env(k), actions + k * width);
    if (!where.empty()) return "environment " + std::to_string(k) + ", " + where;
  }
  return "";
}

}  // namespace gridrl::env
