#include "rl/state_metrics.h"

namespace gridrl::rl {

void StateTally::record(env::VectorEnv& venv) {
  const int n = venv.num_agents();
  for (int k = 0; k < venv.num_envs(); ++k) {
    const env::PvEnv& e = venv.env(k);
    for (int i = 0; i < n; ++i) {
      violations += e.violates(i) ? 1 : 0;
      const double penv = e.p_env_kw(i);
      if (penv > 0) {
        p_over_penv_sum += e.p_kw(i) / penv;
        ++penv_steps;
      }
      q_over_s_sum += e.q_kvar(i) / e.s_kva(i);
    }
    agent_steps += n;
  }
}

double StateTally::violation_fraction() const {
  return agent_steps > 0 ? static_cast<double>(violations) / agent_steps : 0;
}

double StateTally::mean_p_over_penv() const {
  return penv_steps > 0 ? p_over_penv_sum / penv_steps : 1.0;
}

double StateTally::mean_q_over_s() const {
  return agent_steps > 0 ? q_over_s_sum / agent_steps : 0;
}

}  // namespace gridrl::rl
