#include "report/run_settings.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/json_file.h"
#include "report/style.h"

namespace gridrl::report {
namespace {

// The file's object, or an empty one when there is no such file (a run without it).
nlohmann::json read_object_if_present(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return nlohmann::json::object();
  return read_json_object_file(path);
}

std::string number(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? fmt("%.3g", it->get<double>()) : std::string();
}

std::string text(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

std::string mode_of(const nlohmann::json& j) {
  const auto it = j.find("q_only");
  if (it == j.end() || !it->is_boolean()) return "";
  return it->get<bool>() ? "Q only" : "joint P/Q";
}

// The fields in figure order, each with its printed form.
std::vector<std::string> fields(const RunSettings& s) {
  return {s.feeder, s.k.empty() ? "" : "k " + s.k, s.delta.empty() ? "" : "δ " + s.delta,
          s.scenario.empty() ? "" : s.scenario + " scenario", s.mode};
}

std::string join(const std::vector<std::string>& parts) {
  std::string out;
  for (const std::string& p : parts) {
    if (!p.empty()) out += (out.empty() ? "" : ", ") + p;
  }
  return out;
}

}  // namespace

std::string feeder_text(const std::string& model) {
  if (model.empty() || model == "builtin") return "built-in feeder";
  const std::filesystem::path p(model);
  std::string out = p.filename().string();
  // One folder above the file that names the feeder (skipping generic ones).
  for (std::filesystem::path dir = p.parent_path(); !dir.empty() && dir != dir.parent_path();
       dir = dir.parent_path()) {
    const std::string name = dir.filename().string();
    if (name.empty() || name == "." || name == ".." || name == "opendss" || name == "dss") {
      continue;
    }
    return name + "/" + out;
  }
  return out;
}

namespace {

// Feeder, k, delta and scenario from an object with the problem's keys (problem/problem.h).
RunSettings settings_from_problem(const nlohmann::json& problem) {
  RunSettings s;
  if (problem.contains("model")) s.feeder = feeder_text(text(problem, "model"));
  s.k = number(problem, "pv_scale");
  s.delta = number(problem, "delta");
  s.scenario = text(problem, "scenario");
  return s;
}

}  // namespace

RunSettings settings_from_summary(const std::string& path) {
  const nlohmann::json j = read_object_if_present(path);  // the problem's keys at the top
  RunSettings s = settings_from_problem(j);
  if (text(j, "controller").rfind("policy:", 0) == 0) s.mode = mode_of(j);
  return s;
}

RunSettings settings_from_policy(const std::string& path) {
  const nlohmann::json problem =
      read_object_if_present(path).value("problem", nlohmann::json::object());
  RunSettings s = settings_from_problem(problem);
  s.mode = mode_of(problem);
  return s;
}

std::string shared_text(const std::vector<RunSettings>& runs) {
  if (runs.empty()) return "";
  std::vector<std::string> common = fields(runs[0]);
  for (const RunSettings& r : runs) {
    const std::vector<std::string> f = fields(r);
    for (size_t i = 0; i < f.size(); ++i) {
      if (f[i] != common[i]) common[i].clear();
    }
  }
  return join(common);
}

std::string own_text(const std::vector<RunSettings>& runs, size_t i) {
  const std::vector<std::string> mine = fields(runs[i]);
  std::vector<std::string> out(mine.size());
  for (const RunSettings& r : runs) {
    const std::vector<std::string> f = fields(r);
    for (size_t k = 0; k < f.size(); ++k) {
      if (f[k] != mine[k]) out[k] = mine[k];
    }
  }
  return join(out);
}

std::string display_name(const std::string& controller) {
  return controller == "none" ? "MPPT (none)" : controller;
}

}  // namespace gridrl::report
