// The options every command that builds the control problem shares (evaluate, bench env,
// train): which feeder and load data, which agents, and the problem's settings, bound straight
// to the one description of a problem (problem/problem.h).
#pragma once

#include <CLI/CLI.hpp>

#include "problem/problem.h"

namespace gridrl::app {

// Binds --model, --loads, --load-profiles, --profile-seed, --feeder-seed, --agents, --mu, --delta,
// --pv-scale, --scenario,
// --hours, --episode-steps and --q-only to `p`; its present values are the defaults shown.
void add_problem_options(CLI::App* cmd, problem::ProblemSettings* p);

}  // namespace gridrl::app
