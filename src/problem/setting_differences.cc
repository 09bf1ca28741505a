#include "problem/setting_differences.h"

#include <filesystem>

namespace gridrl::problem {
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

// A key's flag: every flag is "--" and the key with '-' for '_'.
std::string flag_of(std::string key) {
  for (char& c : key) c = c == '_' ? '-' : c;
  return "--" + key;
}

}  // namespace

std::vector<Difference> differences(const std::vector<std::string>& given_keys,
                                    const nlohmann::json& given_json,
                                    const nlohmann::json& saved_json) {
  std::vector<Difference> out;
  for (const std::string& key : given_keys) {
    if (key == "agents") continue;
    const nlohmann::json* saved = find_key(saved_json, key);
    const nlohmann::json* given = find_key(given_json, key);
    if (saved == nullptr || given == nullptr) continue;
    if (!same_value(key, *given, *saved)) {
      out.push_back({flag_of(key), text_of(*given), text_of(*saved)});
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

}  // namespace gridrl::problem
