#include "app/problem_options.h"

#include <cmath>

#include "app/cli_support.h"
#include "common/error.h"
#include "feeders/builtin_feeder.h"

namespace gridrl::app {

void add_problem_options(CLI::App* cmd, ProblemOptions* o) {
  cmd->add_option("--model", o->model,
                  "OpenDSS feeder script (default: the built-in synthetic feeder)");
  cmd->add_option("--loads", o->loads,
                  "Load-index CSV mapping each Load to hourly P (kW) and Q (kvar) files "
                  "(columns load,P_file,column,Q_file); required with --model");
  cmd->add_option("--feeder-seed", o->feeder_seed, "Seed of the built-in feeder")
      ->capture_default_str();
  cmd->add_option("--agents", o->config.agents,
                  "Inverter buses: all | N (N loads evenly spread over the feeder's loads with "
                  "data) | load_a,load_b,... | feeder:A (the load index's feeder column)")
      ->capture_default_str();
  cmd->add_option("--mu", o->config.mu, "Weight of the solar-power reward")
      ->capture_default_str()
      ->check(real_at_least(0, "the weight of the solar-power reward"));
  cmd->add_option("--delta", o->config.delta, "Voltages inside 1 +- delta (pu) earn no penalty")
      ->capture_default_str()
      ->check(real_between(0, 0.5, "the half-width of the voltage band 1 +- delta, pu"));
  cmd->add_option("--pv-scale", o->config.pv_scale,
                  "k: p_env ~ U[0, k x load]; inverters sized S = k Pmax / 0.9")
      ->capture_default_str()
      ->check(real_between(0, HUGE_VAL, "k, PV size as a multiple of the load"));
  cmd->add_option("--scenario", o->scenario,
                  "paper: p_env ~ U[0, k x]; solar: rating x clear-sky irradiance x clouds")
      ->check(CLI::IsMember({"paper", "solar"}))
      ->capture_default_str();
  cmd->add_option("--hours", o->hours,
                  "Hours episodes are drawn from: train (4 of every 5 days), test (every 5th "
                  "day: days 5, 10, ... of the data) or all")
      ->check(CLI::IsMember({"train", "test", "all"}))
      ->capture_default_str();
  cmd->add_option("--episode-steps", o->config.episode_steps, "Steps (10 ms) per episode")
      ->capture_default_str()
      ->check(whole_at_least(1, "steps per episode"));
  cmd->add_flag("--q-only", o->config.q_only,
                "Hold P at MPPT (p_env) and control Q only (learned policies' a_P is ignored)");
}

env::EnvConfig problem_config(const ProblemOptions& o) {
  env::EnvConfig c = o.config;
  c.scenario = env::parse_scenario(o.scenario);
  c.hours = env::parse_hour_set(o.hours);
  std::string why;
  if (!c.IsValid(&why)) throw Error(why);
  return c;
}

std::shared_ptr<const data::LoadData> load_problem_data(const ProblemOptions& o) {
  if (o.model.empty()) {
    if (!o.loads.empty()) throw Error("--loads needs --model (the built-in feeder has its own)");
    feeders::BuiltinFeederOptions fo;
    fo.seed = o.feeder_seed;
    return std::make_shared<data::LoadData>(
        data::from_builtin_profiles(feeders::make_builtin_feeder(fo).profiles));
  }
  if (o.loads.empty()) throw Error("--model needs --loads INDEX.csv (the feeder's load data)");
  return std::make_shared<data::LoadData>(data::read_load_index(o.loads));
}

env::FeederSpec feeder_spec(const ProblemOptions& o) {
  env::FeederSpec f;
  f.script_path = o.model;
  f.builtin_seed = o.feeder_seed;
  return f;
}

}  // namespace gridrl::app
