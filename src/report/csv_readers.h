// Readers for the CSV and JSON files that `gridrl train` and `gridrl evaluate` write, as the
// report needs them. Columns are found by header name, so added or reordered columns are fine;
// a missing column, a non-number or a ragged row is an Error naming the file and line.
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace gridrl::report {

// One row of metrics.csv (training). Only the columns the figures use are kept.
struct MetricsRow {
  int iteration = 0;
  double mean_episode_reward = 0;
  double violation_fraction = 0;  // NaN when the file has no such column
  double mean_p_over_penv = 0;    // NaN when the file has no such column
};

// Requires columns iteration and mean_episode_reward and at least one data row.
std::vector<MetricsRow> read_metrics_csv(const std::string& path);

// One row of final_states.csv: one bus at the last step of one episode.
struct FinalStateRow {
  int episode = 0;
  std::string load;
  double v_pu = 0, p_over_penv = 0, q_over_s = 0;
};

// Requires columns episode, load, v_pu, p_over_penv, q_over_s and at least one data row.
std::vector<FinalStateRow> read_final_states_csv(const std::string& path);

// One row of the joint-vs-Q study's sensitivity.csv: one controller on one case.
struct SensitivityRow {
  std::string scenario, delta, k, controller;  // as written (they label the figure)
  std::string model;           // the feeder script, when the file has a model column (else empty)
  std::string inverter_ratio;  // R, when the file has the column (the sizing study)
  double mean_episode_reward = 0, violation_fraction = 0, curtailment_fraction = 0;
  // Against the oracle (gridrl compare), when the file has the column; NaN in an empty cell.
  double optimality_gap = std::numeric_limits<double>::quiet_NaN();
};

// Requires columns scenario, delta, k, controller, mean_episode_reward, violation_fraction,
// curtailment_fraction and at least one data row; reads model, inverter_ratio and
// optimality_gap when present.
std::vector<SensitivityRow> read_sensitivity_csv(const std::string& path);

// The number under `key` in a JSON object file (summary.json; "figures/v_min_pu" reaches into
// an object), or `fallback` when the file does not exist or has no such key (or it is null).
// Malformed JSON or a non-number value is an Error.
double read_json_number(const std::string& path, const std::string& key, double fallback);
// The same for a string value.
std::string read_json_string(const std::string& path, const std::string& key,
                             const std::string& fallback);

}  // namespace gridrl::report
