// `gridrl evaluate --json`'s object (also gridrl.evaluate's dict in Python and each entry of
// `gridrl compare --json`): the problem's settings at the top level (problem.h), then the run
// and its figures (docs/problem.md, "What is reported").
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>

#include "control/evaluate.h"
#include "problem/problem.h"

namespace gridrl::problem {

nlohmann::json evaluation_json(const control::EvaluationResult& r, const ProblemSettings& problem,
                               int episodes, std::uint64_t seed);

}  // namespace gridrl::problem
