#include "app/problem_options.h"

#include <cmath>

#include "app/cli_support.h"

namespace gridrl::app {

void add_problem_options(CLI::App* cmd, problem::ProblemSettings* p) {
  env::EnvConfig* c = &p->config;
  cmd->add_option("--model", p->feeder.script_path,
                  "OpenDSS feeder script (default: the built-in synthetic feeder)");
  cmd->add_option("--loads", p->loads,
                  "Load-index CSV mapping each Load to hourly P (kW) and Q (kvar) files "
                  "(columns load,P_file,column,Q_file), or `shapes`: each Load's own yearly "
                  "(else daily) LoadShape of the script, one row per point (./shapes names a "
                  "file); without it, --model's load data are synthesized (--load-profiles)");
  cmd->add_option("--load-profiles", p->load_profiles,
                  "Synthesized load data for --model (without --loads): each enabled Load "
                  "draws one profile of SOURCE, scaled so that its peak is the Load's kW (Q at "
                  "its kvar/kW): iowa:INDEX.csv (the index's hourly P series), lv:DIR (DIR's "
                  "*.txt files, one value per minute) or builtin (the built-in feeder's hourly "
                  "profiles, of --feeder-seed); default builtin. The mapping is written to "
                  "profile_map.csv in train's DIR and evaluate's --out DIR");
  cmd->add_option("--profile-seed", p->profile_seed,
                  "Seed of the loads' profile draw (--load-profiles)")
      ->capture_default_str();
  cmd->add_option("--feeder-seed", p->feeder.builtin_seed,
                  "Seed of the built-in feeder (and of --load-profiles builtin's profiles)")
      ->capture_default_str();
  cmd->add_option("--agents", c->agents,
                  "Inverter buses: all | N (N loads evenly spread over the feeder's loads with "
                  "data) | load_a,load_b,... | feeder:A (the load index's feeder column)")
      ->capture_default_str();
  cmd->add_option("--mu", c->mu, "Weight of the solar-power reward")
      ->capture_default_str()
      ->check(real_at_least(0, "the weight of the solar-power reward"));
  cmd->add_option("--delta", c->delta, "Voltages inside 1 +- delta (pu) earn no penalty")
      ->capture_default_str()
      ->check(real_between(0, 0.5, "the half-width of the voltage band 1 +- delta, pu"));
  cmd->add_option("--pv-scale", c->pv_scale,
                  "k: p_env ~ U[0, k x load]; the PV's rated power p_rated = k Pmax (Pmax: the "
                  "load's peak)")
      ->capture_default_str()
      ->check(real_between(0, HUGE_VAL, "k, PV size as a multiple of the load"));
  cmd->add_option("--inverter-ratio", c->inverter_ratio,
                  "R: inverters sized S = R p_rated (default 1/0.9: S = k Pmax / 0.9); R >= 1 "
                  "so that S covers the largest p_env")
      ->default_str("1/0.9")
      ->check(real_at_least(1, "R = S / p_rated: S must cover the largest p_env, p_rated"));
  cmd->add_option_function<std::string>(
         "--scenario", [c](const std::string& v) { c->scenario = env::parse_scenario(v); },
         "paper: p_env ~ U[0, k x]; solar: rating x clear-sky irradiance x clouds")
      ->check(CLI::IsMember({"paper", "solar"}))
      ->default_str(env::scenario_name(c->scenario));
  cmd->add_option_function<std::string>(
         "--hours", [c](const std::string& v) { c->hours = env::parse_hour_set(v); },
         "Rows of load data episodes are drawn from: train (4 of every 5 days), test (every "
         "5th day: days 5, 10, ... of the data; data shorter than 5 days: every 5th hour) "
         "or all")
      ->check(CLI::IsMember({"train", "test", "all"}))
      ->default_str(env::hour_set_name(c->hours));
  cmd->add_option("--episode-steps", c->episode_steps, "Steps (10 ms) per episode")
      ->capture_default_str()
      ->check(whole_at_least(1, "steps per episode"));
  cmd->add_flag("--q-only", c->q_only,
                "Hold P at MPPT (p_env) and control Q only (learned policies' a_P is ignored)");
}

}  // namespace gridrl::app
