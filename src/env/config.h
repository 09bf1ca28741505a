// Settings of the PV-inverter control problem (docs/problem.md). Every field has the
// paper's default or ours (docs/problem.md says which); the CLI exposes them as --mu, ...
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "common/setting.h"
#include "env/agent_choice.h"

namespace gridrl::env {

enum class ScenarioMode {
  kPaper,  // p_env ~ U[0, k x] with x the bus's load that hour (the paper)
  kSolar,  // p_env = p_rated x clear-sky irradiance(hour, day) x cloud factor (beyond the paper)
};

// Which rows of the load data episodes are drawn from (a row is an hour of the ISU data, a
// minute of the European LV case's). The data's days (day d = hours 24d .. 24d + 23, d from 0)
// are split once and for all: every fifth day (d % 5 == 4: the 5th, 10th, ... day of the
// data) is a test day, the others are training days. Every season and weekday is in both; a
// policy judged on test hours never saw them in training. Data spanning fewer than five days
// are split by their hours the same way instead: hour h is a test hour when h % 5 == 4.
enum class HourSet { kAll, kTrain, kTest };

// S / p_rated before --inverter-ratio existed (S = k Pmax / 0.9): the default.
constexpr double kDefaultInverterRatio = 1.0 / 0.9;

struct EnvConfig {
  AgentChoice agents;                         // which loads carry an inverter (env/agent_choice.h)
  double mu = 0.1;                            // weight of the solar-power reward R_P
  std::map<std::string, double> mu_per_load;  // overrides of mu by load name (lower case)
  double delta = 0.03;                        // voltages inside 1 +- delta earn no penalty, pu
  double pv_scale = 2.0;  // k: p_env ~ U[0, k x]; the PV's rated power p_rated = k Pmax
  // R: inverters sized S = R p_rated; R >= 1 so that S covers the largest p_env (= p_rated).
  double inverter_ratio = kDefaultInverterRatio;
  ScenarioMode scenario = ScenarioMode::kPaper;
  int episode_steps = 100;  // 10 ms steps: one second per episode
  // Seconds the clock moves at each step of an episode (0: the hour is frozen, the paper's
  // problem). Above 0 the loads follow the data and the PV the sun under the episode.
  double episode_time_step_s = 0;
  double dp_max_frac = 0.09;       // largest P setpoint change per step, fraction of S
  double dq_max_frac = 0.2;        // largest Q setpoint change per step, fraction of S
  double failure_penalty = -20.0;  // reward of a step whose power flow fails (episode ends)
  bool settle_regulators = true;   // at reset: the hour's regulator states (hourly_controls.h)
  double latitude_deg = 42.0;      // solar mode: the Iowa feeder's latitude
  double cloud_min = 0.2;          // solar mode: cloud factor ~ U[cloud_min, 1]
  bool q_only = false;             // P held at MPPT (p_env); only Q is controlled (a_P ignored)
  double tolerance_pu = 1e-4;      // power-flow tolerance per step
  int max_iterations = 30;         // power-flow iteration limit per step
  HourSet hours = HourSet::kAll;   // hours episodes are drawn from (train for `gridrl train`)

  // Every field in its range (visit_config), every mu_per_load >= 0; else why not.
  bool IsValid(std::string* error) const;
  double mu_for(const std::string& load_name) const;
};

// Each field of EnvConfig once: field(Setting, member) in the order --help lists them. The
// JSON keys (policy.json's "problem"), the CLI options, IsValid's ranges and Python's
// settings all come from here. Config is EnvConfig or const EnvConfig (members read-only).
template <class Config, class Field>
void visit_config(Config& c, Field&& field) {
  static_assert(std::is_same_v<std::remove_const_t<Config>, EnvConfig>);
  field(Setting("agents").cli("--agents",
                              "Inverter buses: all | N (N loads evenly spread over the feeder's "
                              "loads with data) | load_a,load_b,... | feeder:A (the load index's "
                              "feeder column)"),
        c.agents);
  field(Setting("mu")
            .cli("--mu", "Weight of the solar-power reward")
            .at_least(0, "the weight of the solar-power reward"),
        c.mu);
  field(Setting("mu_per_load").described("mu of named loads (lower-case name -> weight >= 0)"),
        c.mu_per_load);
  field(Setting("delta")
            .cli("--delta", "Voltages inside 1 +- delta (pu) earn no penalty")
            .inside(0, 0.5, "the half-width of the voltage band 1 +- delta, pu"),
        c.delta);
  field(Setting("pv_scale")
            .cli("--pv-scale",
                 "k: p_env ~ U[0, k x load]; the PV's rated power p_rated = k Pmax (Pmax: the "
                 "load's peak)")
            .above(0, "k, PV size as a multiple of the load"),
        c.pv_scale);
  field(Setting("inverter_ratio")
            .cli("--inverter-ratio",
                 "R: inverters sized S = R p_rated (default 1/0.9: S = k Pmax / 0.9); R >= 1 so "
                 "that S covers the largest p_env")
            .at_least(1, "R = S / p_rated: S must cover the largest p_env, p_rated")
            .default_shown_as("1/0.9"),
        c.inverter_ratio);
  field(Setting("scenario")
            .cli("--scenario",
                 "paper: p_env ~ U[0, k x]; solar: rating x clear-sky irradiance "
                 "x clouds"),
        c.scenario);
  field(Setting("hours").cli("--hours",
                             "Rows of load data episodes are drawn from: train (4 of every 5 "
                             "days), test (every 5th day: days 5, 10, ... of the data; data "
                             "shorter than 5 days: every 5th hour) or all"),
        c.hours);
  field(Setting("episode_steps")
            .cli("--episode-steps", "Steps (10 ms) per episode")
            .at_least(1, "steps per episode"),
        c.episode_steps);
  field(Setting("episode_time_step_s")
            .cli("--episode-time-step",
                 "Seconds the clock moves at each step of an episode: 0 holds the row's load and "
                 "sun (the paper's problem); above 0 the loads follow the data (linear between "
                 "rows) and the PV the sun and passing clouds from the drawn row's start, "
                 "whatever --scenario says; regulators hold")
            .at_least(0, "the clock's step in an episode, seconds"),
        c.episode_time_step_s);
  field(Setting("q_only").cli("--q-only",
                              "Hold P at MPPT (p_env) and control Q only (learned policies' a_P "
                              "is ignored)"),
        c.q_only);
  field(Setting("dp_max_frac")
            .described("Largest P setpoint change per step, fraction of S")
            .above(0, "the largest P change per step, fraction of S"),
        c.dp_max_frac);
  field(Setting("dq_max_frac")
            .described("Largest Q setpoint change per step, fraction of S")
            .above(0, "the largest Q change per step, fraction of S"),
        c.dq_max_frac);
  field(Setting("failure_penalty")
            .described("Reward of a step whose power flow fails (the episode ends)"),
        c.failure_penalty);
  field(Setting("settle_regulators")
            .described("Resets put the regulators where the pass through the data's rows left "
                       "them (else the script's own state)"),
        c.settle_regulators);
  field(Setting("latitude_deg")
            .described("Solar mode: the feeder's latitude, degrees")
            .within(-90, 90, "latitude, degrees"),
        c.latitude_deg);
  field(Setting("cloud_min")
            .described("Solar mode: the cloud factor is drawn from U[cloud_min, 1]")
            .within(0, 1, "the smallest cloud factor"),
        c.cloud_min);
  field(Setting("tolerance_pu")
            .described("Power-flow tolerance per step, pu")
            .above(0, "the power-flow tolerance, pu"),
        c.tolerance_pu);
  field(Setting("max_iterations")
            .described("Power-flow iteration limit per step")
            .at_least(1, "the power-flow iteration limit"),
        c.max_iterations);
}

ScenarioMode parse_scenario(const std::string& text);
HourSet parse_hour_set(const std::string& text);  // all | train | test; throws Error
const char* hour_set_name(HourSet set);
// The rows of `set` among `rows` rows of `minutes_per_row` minutes each, ascending. kAll:
// every row. A row belongs to the day (hour) its first minute is in.
std::vector<int> hours_in_set(HourSet set, int rows, double minutes_per_row = 60);
constexpr int kTestDayPeriod = 5;  // day d is a test day when d % 5 == 4
const char* scenario_name(ScenarioMode mode);

// The enums' names, for the options that take them.
inline std::vector<std::string> names_of(ScenarioMode) { return {"paper", "solar"}; }
inline std::vector<std::string> names_of(HourSet) { return {"train", "test", "all"}; }
inline const char* name_of(ScenarioMode mode) { return scenario_name(mode); }
inline const char* name_of(HourSet set) { return hour_set_name(set); }
inline void parse_name(const std::string& text, ScenarioMode* mode) {
  *mode = parse_scenario(text);
}
inline void parse_name(const std::string& text, HourSet* set) { *set = parse_hour_set(text); }

}  // namespace gridrl::env
