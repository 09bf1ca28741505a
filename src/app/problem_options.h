// The options every command that builds the control problem shares (evaluate, bench env,
// train): which feeder and load data, which agents, and the problem's settings, bound straight
// to the one description of a problem (problem/problem.h).
#pragma once

#include <CLI/CLI.hpp>

#include "problem/problem.h"

namespace gridrl::app {

// Binds every setting of problem::visit_problem that has a flag (--model, --loads, ...,
// --q-only) to `p`, with its help and range; its present values are the defaults shown.
void add_problem_options(CLI::App* cmd, problem::ProblemSettings* p);

}  // namespace gridrl::app
