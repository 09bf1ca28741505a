#include "app/saved_settings.h"

#include <filesystem>

namespace gridrl::app {
namespace {

const nlohmann::json* find_key(const nlohmann::json& j, const std::string& key) {
  if (j.contains(key)) return &j[key];
  for (const char* section : {"problem", "ppo"}) {
    if (j.contains(section) && j[section].is_object() && j[section].contains(key)) {
      return &j[section][key];
    }
  }
  return nullptr;
}

std::string text_of(const nlohmann::json& v) {
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    return s.empty() ? std::string("(none)") : s;
  }
  return v.dump();
}

bool same_value(const std::string& key, const nlohmann::json& a, const nlohmann::json& b) {
  if ((key == "model" || key == "loads") && a.is_string() && b.is_string()) {
    const std::string pa = a.get<std::string>(), pb = b.get<std::string>();
    if (pa == pb) return true;
    std::error_code ec;
    return !pa.empty() && !pb.empty() && std::filesystem::equivalent(pa, pb, ec) && !ec;
  }
  if (a.is_number() && b.is_number()) return a.get<double>() == b.get<double>();
  return a == b;
}

}  // namespace

std::vector<Difference> differences(const CLI::App* cmd, const nlohmann::json& given_json,
                                    const nlohmann::json& saved_json) {
  std::vector<Difference> out;
  for (const CLI::Option* opt : cmd->get_options()) {
    if (opt->count() == 0 || opt->get_lnames().empty()) continue;
    std::string key = opt->get_lnames()[0];
    for (char& c : key) c = c == '-' ? '_' : c;
    if (key == "agents") continue;
    const nlohmann::json* saved = find_key(saved_json, key);
    const nlohmann::json* given = find_key(given_json, key);
    if (saved == nullptr || given == nullptr) continue;
    if (!same_value(key, *given, *saved)) {
      out.push_back({"--" + opt->get_lnames()[0], text_of(*given), text_of(*saved)});
    }
  }
  return out;
}

std::string describe(const std::vector<Difference>& d) {
  std::string text;
  for (const Difference& x : d) {
    text += (text.empty() ? "" : ", ") + x.option + " " + x.given + " (saved: " + x.saved + ")";
  }
  return text;
}

std::vector<Difference> adopt_saved_problem(CLI::App* cmd, const problem::ProblemSettings& saved,
                                            problem::ProblemSettings* o) {
  // Not the hours: a policy trained on --hours train is judged on the command's own --hours
  // (evaluate: all unless told test).
  const env::HourSet own_hours = o->config.hours;
  *o = saved;
  o->config.hours = own_hours;
  // The given options store their parsed values again (CLI11 reruns the option's callback,
  // which writes the bound variable), over the saved ones.
  const nlohmann::json saved_json = problem::to_json(saved);
  for (CLI::Option* opt : cmd->get_options()) {
    if (opt->count() == 0 || opt->get_lnames().empty()) continue;
    std::string key = opt->get_lnames()[0];
    for (char& c : key) c = c == '-' ? '_' : c;
    if (saved_json.contains(key)) opt->run_callback();
  }
  return differences(cmd, problem::to_json(*o), saved_json);
}

}  // namespace gridrl::app
