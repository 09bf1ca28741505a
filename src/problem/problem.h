// A control problem as every command and file describes it: which feeder, which load data,
// and the settings of docs/problem.md. `train`, `evaluate` and `bench` take it from their
// options; DIR/policy.json records it ("problem") and evaluate's summary.json carries it; all
// through the one JSON mapping here.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>

#include "common/setting.h"
#include "data/load_data.h"
#include "data/load_profiles.h"
#include "env/config.h"
#include "env/instance.h"
#include "session/feeder.h"

namespace gridrl::env {
// The enums as JSON strings (their CLI names); an unknown name is an Error.
void to_json(nlohmann::json& j, const ScenarioMode& mode);
void from_json(const nlohmann::json& j, ScenarioMode& mode);
void to_json(nlohmann::json& j, const HourSet& set);
void from_json(const nlohmann::json& j, HourSet& set);
// The agent choice as its text ("all", "16", "a,b"); read from that text or a whole number.
void to_json(nlohmann::json& j, const AgentChoice& choice);
void from_json(const nlohmann::json& j, AgentChoice& choice);
}  // namespace gridrl::env

namespace gridrl::data {
// The load data's sources as their text ("shapes", "lv:DIR"; "" when not given).
void to_json(nlohmann::json& j, const LoadSource& source);
void from_json(const nlohmann::json& j, LoadSource& source);
void to_json(nlohmann::json& j, const ProfileSource& source);
void from_json(const nlohmann::json& j, ProfileSource& source);
}  // namespace gridrl::data

namespace gridrl::problem {

struct ProblemSettings {
  session::FeederSpec feeder;  // the OpenDSS script (empty: the built-in feeder and its seed)
  data::LoadSource loads;      // a load-index CSV, the script's LoadShapes, or none (built-in)
  // Synthesized load data (data/load_profiles.h); not given with a script and no `loads`
  // means builtin (profile_source() resolves it).
  data::ProfileSource load_profiles;
  std::uint64_t profile_seed = 1;  // draws each load's profile
  env::EnvConfig config;           // agents, mu, delta, k, scenario, hours, ...
};

// Each field of a problem once (common/setting.h): where the feeder and its load data come
// from, then the environment's settings (env::visit_config). The JSON mapping below, the CLI
// options (app/problem_options.h) and Python's settings (gridrl.problem_settings) all come
// from this list; a file from before a field existed reads with its default.
template <class Problem, class Field>  // ProblemSettings or const ProblemSettings
void visit_problem(Problem& p, Field&& field) {
  static_assert(std::is_same_v<std::remove_const_t<Problem>, ProblemSettings>);
  field(Setting("model").cli("--model",
                             "OpenDSS feeder script (default: the built-in synthetic feeder)"),
        p.feeder.script_path);
  field(Setting("loads").cli("--loads",
                             "Load-index CSV mapping each Load to hourly P (kW) and Q (kvar) "
                             "files (columns load,P_file,column,Q_file), or `shapes`: each "
                             "Load's own yearly (else daily) LoadShape of the script, one row "
                             "per point (./shapes names a file); without it, --model's load "
                             "data are synthesized (--load-profiles)"),
        p.loads);
  field(Setting("load_profiles")
            .cli("--load-profiles",
                 "Synthesized load data for --model (without --loads): each enabled Load draws "
                 "one profile of SOURCE, scaled so that its peak is the Load's kW (Q at its "
                 "kvar/kW): iowa:INDEX.csv (the index's hourly P series), lv:DIR (DIR's *.txt "
                 "files, one value per minute) or builtin (the built-in feeder's hourly "
                 "profiles, of --feeder-seed); default builtin. The mapping is written to "
                 "profile_map.csv in train's DIR and evaluate's --out DIR"),
        p.load_profiles);
  field(Setting("profile_seed")
            .cli("--profile-seed", "Seed of the loads' profile draw (--load-profiles)"),
        p.profile_seed);
  field(Setting("feeder_seed")
            .cli("--feeder-seed",
                 "Seed of the built-in feeder (and of --load-profiles builtin's profiles)"),
        p.feeder.builtin_seed);
  env::visit_config(p.config, field);
}

// The profile source the data come from: load_profiles, builtin for a script without
// --loads, or none when the data are read (--loads, or the built-in feeder's own).
data::ProfileSource profile_source(const ProblemSettings& p);

// {"model", "loads", "feeder_seed", "agents", "mu", ..., "hours"}, plus "load_profiles" (the
// resolved source) and "profile_seed" only when the data are synthesized, so the JSON of the
// other cases is what it was before they existed (and a file without them reads as before).
nlohmann::json to_json(const ProblemSettings& p);
// The fields `j` has, over `defaults` (a file from before a field existed keeps the default's
// value). Throws nlohmann::json::exception or Error on a bad value.
ProblemSettings problem_from_json(const nlohmann::json& j, ProblemSettings defaults = {});

// Every setting of visit_problem with its default (a ProblemSettings{}'s value): a JSON array
// of {"key", "default", "help", and "flag" when it has one}, for Python's list of settings.
nlohmann::json settings_schema();

// Checks the settings (Error saying what is wrong): the config's ranges, that the built-in
// feeder comes without --loads and --load-profiles, and a script with at most one of them.
void check(const ProblemSettings& p);
// The load data: the index's files, the script's LoadShapes (--loads shapes), profiles
// synthesized for the script's loads (profile_source() not empty; how each load got its series
// into `profile_map` when not null, else left empty), or the built-in feeder's profiles.
std::shared_ptr<const data::LoadData> load_problem_data(
    const ProblemSettings& p, std::vector<data::ProfileAssignment>* profile_map = nullptr);
// The problem made ready to run (env/instance.h): its load data, then the regulator pass.
std::shared_ptr<const env::Instance> build_instance(
    const ProblemSettings& p, std::vector<data::ProfileAssignment>* profile_map = nullptr);

}  // namespace gridrl::problem
