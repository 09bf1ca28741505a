// The controllers `gridrl evaluate` and `gridrl compare` run, by name: the IEEE 1547 baselines,
// the oracle (src/oracle) and policy:DIR (a trained policy).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "control/baselines.h"
#include "control/evaluate.h"
#include "env/pv_env.h"
#include "problem/problem.h"

namespace gridrl::app {

inline constexpr const char* kOracleName = "oracle";

// What makes a controller from its name before the environment exists. A policy:DIR's saved
// problem settings become the defaults of the options not given to `cmd` when `adopt` is set
// (the problem is then changed); otherwise, and for the options given, a difference from them
// is warned about. Returns null for the oracle, which is made with make_oracle once the
// environment exists. Throws Error for an unknown name (suggesting the closest).
std::unique_ptr<control::Controller> make_controller(const std::string& name,
                                                     control::Priority priority, CLI::App* cmd,
                                                     bool adopt, problem::ProblemSettings* problem);
std::unique_ptr<control::Controller> make_oracle(env::PvEnv* env);
// True for a policy:DIR trained with --q-only (P held at MPPT).
bool policy_q_only(const control::Controller& controller);

// Says on stderr (a warning) when the stability certificate finds the controller's loop unstable.
void warn_if_unstable(const control::EvaluationResult& r);

// evaluate --json's object: the problem's settings at the top level (problem/problem.h), then
// the run and its figures (docs/problem.md, "What is reported"), and the oracle's cost when
// the controller was the oracle.
nlohmann::json evaluation_json(const control::EvaluationResult& r,
                               const problem::ProblemSettings& problem, int episodes,
                               std::uint64_t seed, const control::Controller& controller);

}  // namespace gridrl::app
