#include "problem/problem.h"

#include "common/error.h"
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

}  // namespace gridrl::env

namespace gridrl::problem {
namespace {

// The fields of a problem and their keys (policy.json's "problem" object since version 1).
template <class Field>
void visit_problem(ProblemSettings& p, Field field) {
  env::EnvConfig& c = p.config;
  field("model", p.feeder.script_path);
  field("loads", p.loads);
  field("feeder_seed", p.feeder.builtin_seed);
  field("agents", c.agents);
  field("mu", c.mu);
  field("mu_per_load", c.mu_per_load);
  field("delta", c.delta);
  field("pv_scale", c.pv_scale);
  field("inverter_ratio", c.inverter_ratio);  // absent before it was an option: the default
  field("scenario", c.scenario);
  field("q_only", c.q_only);
  field("episode_steps", c.episode_steps);
  field("dp_max_frac", c.dp_max_frac);
  field("dq_max_frac", c.dq_max_frac);
  field("failure_penalty", c.failure_penalty);
  field("settle_regulators", c.settle_regulators);
  field("latitude_deg", c.latitude_deg);
  field("cloud_min", c.cloud_min);
  field("tolerance_pu", c.tolerance_pu);
  field("max_iterations", c.max_iterations);
  field("hours", c.hours);
}

}  // namespace

nlohmann::json to_json(const ProblemSettings& p) {
  nlohmann::json j = nlohmann::json::object();
  write_fields(&j, p, [](ProblemSettings& s, auto f) { visit_problem(s, f); });
  return j;
}

ProblemSettings problem_from_json(const nlohmann::json& j, ProblemSettings defaults) {
  read_fields(j, &defaults, [](ProblemSettings& s, auto f) { visit_problem(s, f); });
  return defaults;
}

void check(const ProblemSettings& p) {
  if (p.feeder.builtin() && !p.loads.empty()) {
    throw Error("--loads needs --model (the built-in feeder has its own)");
  }
  if (!p.feeder.builtin() && p.loads.empty()) {
    throw Error("--model needs --loads INDEX.csv, or --loads " +
                std::string(data::kLoadShapesKeyword) +
                " for the script's own LoadShapes (the feeder's load data)");
  }
  std::string why;
  if (!p.config.IsValid(&why)) throw Error(why);
}

std::shared_ptr<const data::LoadData> load_problem_data(const ProblemSettings& p) {
  check(p);
  if (p.feeder.builtin()) {
    feeders::BuiltinFeederOptions fo;
    fo.seed = p.feeder.builtin_seed;
    return std::make_shared<data::LoadData>(
        data::from_builtin_profiles(feeders::make_builtin_feeder(fo).profiles));
  }
  if (p.loads == data::kLoadShapesKeyword) {
    session::Session session;  // the script run once more, for its LoadShapes
    session::load_feeder(&session, p.feeder);
    return std::make_shared<data::LoadData>(
        data::from_load_shapes(session.circuit(), p.feeder.script_path));
  }
  return std::make_shared<data::LoadData>(data::read_load_index(p.loads));
}

}  // namespace gridrl::problem
