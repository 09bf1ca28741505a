#include "problem/problem.h"

#include "common/error.h"
#include "data/load_profiles.h"
#include "data/load_shapes.h"
#include "feeders/builtin_feeder.h"
#include "problem/json_fields.h"

namespace gridrl::env {

void to_json(nlohmann::json& j, const ScenarioMode& mode) { j = scenario_name(mode); }
void from_json(const nlohmann::json& j, ScenarioMode& mode) {
  mode = parse_scenario(j.get<std::string>());
}
void to_json(nlohmann::json& j, const HourSet& set) { j = hour_set_name(set); }
void from_json(const nlohmann::json& j, HourSet& set) {
  set = parse_hour_set(j.get<std::string>());
}
void to_json(nlohmann::json& j, const AgentChoice& choice) { j = text_of(choice); }
void from_json(const nlohmann::json& j, AgentChoice& choice) {
  choice = parse_agent_choice(j.is_number() ? j.dump() : j.get<std::string>());
}

}  // namespace gridrl::env

namespace gridrl::data {

void to_json(nlohmann::json& j, const LoadSource& source) { j = text_of(source); }
void from_json(const nlohmann::json& j, LoadSource& source) {
  source = parse_load_source(j.get<std::string>());
}
void to_json(nlohmann::json& j, const ProfileSource& source) { j = text_of(source); }
void from_json(const nlohmann::json& j, ProfileSource& source) {
  source = parse_profile_source(j.get<std::string>());
}

}  // namespace gridrl::data

namespace gridrl::problem {

data::ProfileSource profile_source(const ProblemSettings& p) {
  if (p.load_profiles.given()) return p.load_profiles;
  return !p.feeder.builtin() && !p.loads.given() ? data::ProfileSource::builtin()
                                                 : data::ProfileSource{};
}

nlohmann::json to_json(const ProblemSettings& p) {
  ProblemSettings resolved = p;
  resolved.load_profiles = profile_source(p);
  nlohmann::json j = nlohmann::json::object();
  write_fields(&j, resolved, [](ProblemSettings& s, auto f) { visit_problem(s, by_key(f)); });
  if (!resolved.load_profiles.given()) {
    j.erase("load_profiles");
    j.erase("profile_seed");
  }
  return j;
}

nlohmann::json settings_schema() {
  const ProblemSettings defaults;
  nlohmann::json out = nlohmann::json::array();
  visit_problem(defaults, [&out](const Setting& s, const auto& value) {
    nlohmann::json f = {{"key", s.key}, {"default", value}, {"help", s.help}};
    if (s.flag != nullptr) f["flag"] = s.flag;
    out.push_back(f);
  });
  return out;
}

ProblemSettings problem_from_json(const nlohmann::json& j, ProblemSettings defaults) {
  read_fields(j, &defaults, [](ProblemSettings& s, auto f) { visit_problem(s, by_key(f)); });
  return defaults;
}

void check(const ProblemSettings& p) {
  if (p.feeder.builtin() && p.loads.given()) {
    throw Error("--loads needs --model (the built-in feeder has its own)");
  }
  if (p.feeder.builtin() && p.load_profiles.given()) {
    throw Error("--load-profiles needs --model (the built-in feeder has its own profiles)");
  }
  if (p.loads.given() && p.load_profiles.given()) {
    throw Error("--loads " + data::text_of(p.loads) + " and --load-profiles " +
                data::text_of(p.load_profiles) + " both give the load data; choose one");
  }
  std::string why;
  if (!p.config.IsValid(&why)) throw Error(why);
}

std::shared_ptr<const data::LoadData> load_problem_data(
    const ProblemSettings& p, std::vector<data::ProfileAssignment>* profile_map) {
  check(p);
  if (p.feeder.builtin()) {
    feeders::BuiltinFeederOptions fo;
    fo.seed = p.feeder.builtin_seed;
    return std::make_shared<data::LoadData>(
        data::from_builtin_profiles(feeders::make_builtin_feeder(fo).profiles));
  }
  const data::ProfileSource profiles = profile_source(p);
  if (profiles.given()) {
    // The pool first: a bad source is reported before the script is read.
    const data::ProfilePool pool = data::read_profile_pool(profiles, p.feeder.builtin_seed);
    session::Session session;
    session::load_feeder(&session, p.feeder);
    return std::make_shared<data::LoadData>(data::synthesize_load_data(
        session.circuit(), pool, p.profile_seed, p.feeder.script_path, profile_map));
  }
  if (p.loads.kind == data::LoadSource::Kind::kShapes) {
    session::Session session;  // the script run once more, for its LoadShapes
    session::load_feeder(&session, p.feeder);
    return std::make_shared<data::LoadData>(
        data::from_load_shapes(session.circuit(), p.feeder.script_path));
  }
  return std::make_shared<data::LoadData>(data::read_load_index(p.loads.index_csv));
}

std::shared_ptr<const env::Instance> build_instance(
    const ProblemSettings& p, std::vector<data::ProfileAssignment>* profile_map) {
  return env::make_instance(p.feeder, load_problem_data(p, profile_map), p.config);
}

}  // namespace gridrl::problem
