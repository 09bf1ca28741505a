// Settings of the PV-inverter control problem (docs/problem.md). Every field has the
// paper's default or ours (docs/problem.md says which); the CLI exposes them as --mu, ...
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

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
  std::string agents = "all";  // "all", a count ("16": see agents.h), or "load_a,load_b,..."
  double mu = 0.1;             // weight of the solar-power reward R_P
  std::map<std::string, double> mu_per_load;  // overrides of mu by load name (lower case)
  double delta = 0.03;                        // voltages inside 1 +- delta earn no penalty, pu
  double pv_scale = 2.0;  // k: p_env ~ U[0, k x]; the PV's rated power p_rated = k Pmax
  // R: inverters sized S = R p_rated; R >= 1 so that S covers the largest p_env (= p_rated).
  double inverter_ratio = kDefaultInverterRatio;
  ScenarioMode scenario = ScenarioMode::kPaper;
  int episode_steps = 100;         // 10 ms steps: one second per episode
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

  bool IsValid(std::string* error) const;
  double mu_for(const std::string& load_name) const;
};

ScenarioMode parse_scenario(const std::string& text);
HourSet parse_hour_set(const std::string& text);  // all | train | test; throws Error
const char* hour_set_name(HourSet set);
// The rows of `set` among `rows` rows of `minutes_per_row` minutes each, ascending. kAll:
// every row. A row belongs to the day (hour) its first minute is in.
std::vector<int> hours_in_set(HourSet set, int rows, double minutes_per_row = 60);
constexpr int kTestDayPeriod = 5;  // day d is a test day when d % 5 == 4
const char* scenario_name(ScenarioMode mode);

}  // namespace gridrl::env
