#include "report/csv_readers.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.h"
#include "data/csv_table.h"

namespace gridrl::report {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Column index of `name`, or an Error at the header line listing what the file must hold.
int require_column(const data::CsvTable& t, const std::string& name, const std::string& needs) {
  const int c = t.find_column(name);
  if (c < 0) {
    throw Error(SourceLocation{t.path(), t.header_line()},
                "missing column '" + name + "' (this file needs " + needs + ")");
  }
  return c;
}

// An integer cell (iteration, episode): a number with no fractional part.
int integer_cell(const data::CsvTable& t, int row, int column, const std::string& name) {
  const double v = t.required_number(row, column);
  if (v != std::floor(v) || std::abs(v) > 1e9) {
    throw Error(t.where(row), "column '" + name + "': expected an integer, found " +
                                  std::string(t.cell(row, column)));
  }
  return static_cast<int>(v);
}

double optional_number(const data::CsvTable& t, int row, int column) {
  double v = kNaN;
  if (column >= 0 && !t.number(row, column, &v)) v = kNaN;
  return v;
}

void require_rows(const data::CsvTable& t) {
  if (t.rows() == 0) throw Error(SourceLocation{t.path(), t.header_line()}, "no data rows");
}

}  // namespace

std::vector<MetricsRow> read_metrics_csv(const std::string& path) {
  const data::CsvTable t = data::CsvTable::read_file(path);
  const std::string needs = "iteration and mean_episode_reward";
  const int it = require_column(t, "iteration", needs);
  const int reward = require_column(t, "mean_episode_reward", needs);
  const int viol = t.find_column("violation_fraction");
  const int p = t.find_column("mean_p_over_penv");
  require_rows(t);
  std::vector<MetricsRow> rows;
  rows.reserve(static_cast<size_t>(t.rows()));
  for (int r = 0; r < t.rows(); ++r) {
    MetricsRow m;
    m.iteration = integer_cell(t, r, it, "iteration");
    m.mean_episode_reward = t.required_number(r, reward);
    m.violation_fraction = optional_number(t, r, viol);
    m.mean_p_over_penv = optional_number(t, r, p);
    rows.push_back(m);
  }
  return rows;
}

std::vector<FinalStateRow> read_final_states_csv(const std::string& path) {
  const data::CsvTable t = data::CsvTable::read_file(path);
  const std::string needs = "episode, load, v_pu, p_over_penv and q_over_s";
  const int ep = require_column(t, "episode", needs);
  const int load = require_column(t, "load", needs);
  const int v = require_column(t, "v_pu", needs);
  const int p = require_column(t, "p_over_penv", needs);
  const int q = require_column(t, "q_over_s", needs);
  require_rows(t);
  std::vector<FinalStateRow> rows;
  rows.reserve(static_cast<size_t>(t.rows()));
  for (int r = 0; r < t.rows(); ++r) {
    FinalStateRow f;
    f.episode = integer_cell(t, r, ep, "episode");
    f.load = std::string(t.cell(r, load));
    if (f.load.empty()) throw Error(t.where(r), "column 'load' is empty");
    f.v_pu = t.required_number(r, v);
    f.p_over_penv = t.required_number(r, p);
    f.q_over_s = t.required_number(r, q);
    rows.push_back(f);
  }
  return rows;
}

std::vector<SensitivityRow> read_sensitivity_csv(const std::string& path) {
  const data::CsvTable t = data::CsvTable::read_file(path);
  const std::string needs =
      "scenario, delta, k, controller, mean_episode_reward, violation_fraction and "
      "curtailment_fraction";
  const int scenario = require_column(t, "scenario", needs);
  const int delta = require_column(t, "delta", needs);
  const int k = require_column(t, "k", needs);
  const int controller = require_column(t, "controller", needs);
  const int reward = require_column(t, "mean_episode_reward", needs);
  const int viol = require_column(t, "violation_fraction", needs);
  const int curt = require_column(t, "curtailment_fraction", needs);
  const int model = t.find_column("model");
  const int ratio = t.find_column("inverter_ratio");
  const int gap = t.find_column("optimality_gap");
  require_rows(t);
  std::vector<SensitivityRow> rows;
  for (int r = 0; r < t.rows(); ++r) {
    SensitivityRow row;
    row.scenario = std::string(t.cell(r, scenario));
    row.delta = std::string(t.cell(r, delta));
    row.k = std::string(t.cell(r, k));
    row.controller = std::string(t.cell(r, controller));
    row.mean_episode_reward = t.required_number(r, reward);
    row.violation_fraction = t.required_number(r, viol);
    row.curtailment_fraction = t.required_number(r, curt);
    if (model >= 0) row.model = std::string(t.cell(r, model));
    if (ratio >= 0) row.inverter_ratio = std::string(t.cell(r, ratio));
    if (gap >= 0 && !t.cell(r, gap).empty()) row.optimality_gap = t.required_number(r, gap);
    rows.push_back(row);
  }
  return rows;
}

namespace {

// The JSON object in `path`, or nullptr-like empty when the file does not exist.
bool read_json_object(const std::string& path, nlohmann::json* j) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return false;
  std::ifstream in(path);
  if (!in) throw Error(SourceLocation{path, 0}, "cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    *j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(SourceLocation{path, 0}, std::string("not valid JSON: ") + e.what());
  }
  if (!j->is_object()) throw Error(SourceLocation{path, 0}, "expected a JSON object");
  return true;
}

}  // namespace

double read_json_number(const std::string& path, const std::string& key, double fallback) {
  nlohmann::json j;
  if (!read_json_object(path, &j)) return fallback;
  const nlohmann::json::json_pointer at("/" + key);
  if (!j.contains(at)) return fallback;
  const nlohmann::json& found = j.at(at);
  if (found.is_null()) return fallback;
  if (!found.is_number()) {
    throw Error(SourceLocation{path, 0}, "'" + key + "' is not a number: " + found.dump());
  }
  return found.get<double>();
}

std::string read_json_string(const std::string& path, const std::string& key,
                             const std::string& fallback) {
  nlohmann::json j;
  if (!read_json_object(path, &j)) return fallback;
  const auto found = j.find(key);
  if (found == j.end()) return fallback;
  if (!found->is_string()) {
    throw Error(SourceLocation{path, 0}, "'" + key + "' is not a string: " + found->dump());
  }
  return found->get<std::string>();
}

}  // namespace gridrl::report
