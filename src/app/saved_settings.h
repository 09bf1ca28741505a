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

namespace gridrl::app {

// An option given to a command (on the command line or by --config) whose value is not the
// saved one.
struct Difference {
  std::string option;  // "--pv-scale"
  std::string given, saved;
};

// The options of `cmd` that were given and whose key (the long name, '-' as '_') has a
// different value in `given_json` than in `saved_json`. Keys are looked up at the top level and
// in the "problem" and "ppo" objects; options without a saved key, and --agents (a spec such as
// "all" against the saved load names: the caller compares the agents), are not compared.
// Paths (--model, --loads) are equal when they name the same file.
std::vector<Difference> differences(const CLI::App* cmd, const nlohmann::json& given_json,
                                    const nlohmann::json& saved_json);

// "--pv-scale 4 (saved: 2), --delta 0.05 (saved: 0.03)".
std::string describe(const std::vector<Difference>& d);

// The problem options of `o` become those of `saved`, except the ones given to `cmd`, which keep
// their values; returns those of them that differ from `saved`.
std::vector<Difference> adopt_saved_problem(CLI::App* cmd, const problem::ProblemSettings& saved,
                                            problem::ProblemSettings* o);

}  // namespace gridrl::app
