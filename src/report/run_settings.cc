#include "report/run_settings.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.h"
#include "report/style.h"

namespace gridrl::report {
namespace {

nlohmann::json read_object(const std::string& path, bool* exists) {
  std::error_code ec;
  *exists = std::filesystem::exists(path, ec);
  if (!*exists) return nlohmann::json::object();
  std::ifstream in(path);
  if (!in) throw Error(SourceLocation{path, 0}, "cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(SourceLocation{path, 0}, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw Error(SourceLocation{path, 0}, "expected a JSON object");
  return j;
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

RunSettings settings_from_summary(const std::string& path) {
  bool exists = false;
  const nlohmann::json j = read_object(path, &exists);
  RunSettings s;
  if (!exists) return s;
  if (j.contains("model")) s.feeder = feeder_text(text(j, "model"));
  s.k = number(j, "pv_scale");
  s.delta = number(j, "delta");
  s.scenario = text(j, "scenario");
  if (text(j, "controller").rfind("policy:", 0) == 0) s.mode = mode_of(j);
  return s;
}

RunSettings settings_from_policy(const std::string& path) {
  bool exists = false;
  const nlohmann::json j = read_object(path, &exists);
  RunSettings s;
  if (!exists) return s;
  const nlohmann::json problem = j.value("problem", nlohmann::json::object());
  if (problem.contains("model")) s.feeder = feeder_text(text(problem, "model"));
  s.k = number(problem, "pv_scale");
  s.delta = number(problem, "delta");
  s.scenario = text(problem, "scenario");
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
