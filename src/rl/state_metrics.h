// The per-agent state metrics of a rollout: how often a voltage is out of its band, how much
// of the available solar power the inverters deliver, and how much reactive power they use.
// Counted over the state each action is chosen in, every agent of every environment.
//
// Kept apart from the rest of the rollout's bookkeeping on purpose: this tally is to become
// one shared with src/env, and only this file should then change.
#pragma once

#include "env/vector_env.h"

namespace gridrl::rl {

struct StateTally {
  long long agent_steps = 0, violations = 0, penv_steps = 0;
  double p_over_penv_sum = 0, q_over_s_sum = 0;

  // Adds the present state of every agent of every environment.
  void record(env::VectorEnv& venv);
  double violation_fraction() const;  // agent-steps with |1 - V| > delta
  double mean_p_over_penv() const;    // over agent-steps with p_env > 0 (1 without any)
  double mean_q_over_s() const;
};

}  // namespace gridrl::rl
