// A training run's saved settings (DIR/policy.json) meeting the options of a later command:
// `evaluate --controller policy:DIR` takes the run's problem settings as its defaults, and
// `train --resume DIR` continues with the run's settings (docs/learning.md, "Determinism and
// resume").
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/problem_options.h"
#include "problem/setting_differences.h"

namespace gridrl::app {

using problem::Difference;

// The JSON keys of the options given to `cmd` (on the command line or by --config), in its
// order: the long name with '_' for '-' ("pv_scale").
std::vector<std::string> given_keys(const CLI::App* cmd);

// problem::differences for the options given to `cmd`.
std::vector<Difference> differences(const CLI::App* cmd, const nlohmann::json& given_json,
                                    const nlohmann::json& saved_json);

// The problem options of `o` become those of `saved`, except the ones given to `cmd`, which keep
// their values; returns those of them that differ from `saved`.
std::vector<Difference> adopt_saved_problem(CLI::App* cmd, const problem::ProblemSettings& saved,
                                            problem::ProblemSettings* o);

}  // namespace gridrl::app
