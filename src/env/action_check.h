// Finding a non-finite action before it reaches an environment. PvEnv::step reads a non-finite
// action component as 0 (no NaN ever enters the power flow); a front end that takes actions
// from outside (Python) refuses them instead, naming where the first one is.
#pragma once

#include <string>

#include "env/pv_env.h"
#include "env/vector_env.h"

namespace gridrl::env {

// The first non-finite component of one environment's actions ([aP_0, aQ_0, aP_1, ...]),
// described: "agent 17 (load 'load_026'), action component Q is NaN"; "" when all are finite.
std::string non_finite_action(const PvEnv& env, const double* actions);

// The same over a vector env's actions (num_envs x 2 n), with the environment first:
// "environment 3, agent 17 (load 'load_026'), action component Q is -inf".
std::string non_finite_action(const VectorEnv& venv, const double* actions);

}  // namespace gridrl::env
