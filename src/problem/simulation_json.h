// `gridrl simulate --json`'s object and its summary.json (also gridrl.simulate's dict in
// Python): the problem's settings at the top level (problem.h), the run's options, then its
// figures under "figures" (docs/simulate.md, "What it reports").
#pragma once

#include <nlohmann/json.hpp>

#include "control/simulation.h"
#include "problem/problem.h"

namespace gridrl::problem {

nlohmann::json simulation_json(const control::SimulationResult& r, const ProblemSettings& problem,
                               const control::SimulationOptions& options);

}  // namespace gridrl::problem
