// A control problem as every command and file describes it: which feeder, which load data,
// and the settings of docs/problem.md. `train`, `evaluate` and `bench` take it from their
// options; DIR/policy.json records it ("problem") and evaluate's summary.json carries it; all
// through the one JSON mapping here.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "data/load_data.h"
#include "env/config.h"
#include "session/feeder.h"

namespace gridrl::env {
// The enums as JSON strings (their CLI names); an unknown name is an Error.
void to_json(nlohmann::json& j, const ScenarioMode& mode);
void from_json(const nlohmann::json& j, ScenarioMode& mode);
void to_json(nlohmann::json& j, const HourSet& set);
void from_json(const nlohmann::json& j, HourSet& set);
}  // namespace gridrl::env

namespace gridrl::problem {

struct ProblemSettings {
  session::FeederSpec feeder;  // the OpenDSS script (empty: the built-in feeder and its seed)
  std::string loads;      // load-index CSV, "shapes" (the script's LoadShapes), empty (built-in)
  env::EnvConfig config;  // agents, mu, delta, k, scenario, hours, ...
};

// {"model", "loads", "feeder_seed", "agents", "mu", ..., "hours"}.
nlohmann::json to_json(const ProblemSettings& p);
// The fields `j` has, over `defaults` (a file from before a field existed keeps the default's
// value). Throws nlohmann::json::exception or Error on a bad value.
ProblemSettings problem_from_json(const nlohmann::json& j, ProblemSettings defaults = {});

// Checks the settings (Error saying what is wrong): the config's ranges, and that the built-in
// feeder comes without --loads and a script with them.
void check(const ProblemSettings& p);
// The load data: the index's files, the script's LoadShapes (loads == "shapes"), or the
// built-in feeder's profiles.
std::shared_ptr<const data::LoadData> load_problem_data(const ProblemSettings& p);

}  // namespace gridrl::problem
