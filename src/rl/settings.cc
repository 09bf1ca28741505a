#include "rl/settings.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "problem/json_fields.h"

namespace gridrl::rl {

void to_json(nlohmann::json& j, const RewardMode& mode) { j = reward_mode_name(mode); }
void from_json(const nlohmann::json& j, RewardMode& mode) {
  mode = parse_reward_mode(j.get<std::string>());
}

void to_json(nlohmann::json& j, const GainCapShape& shape) { j = gain_cap_shape_name(shape); }
void from_json(const nlohmann::json& j, GainCapShape& shape) {
  shape = parse_gain_cap_shape(j.get<std::string>());
}

namespace {

constexpr const char* kPolicyFormat = "gridrl-policy";

nlohmann::json ppo_json(const PpoOptions& o) {
  nlohmann::json j = nlohmann::json::object();
  problem::write_fields(&j, o,
                        [](PpoOptions& p, auto f) { visit_ppo_options(p, problem::by_key(f)); });
  return j;
}

PpoOptions ppo_from_json(const nlohmann::json& j) {
  PpoOptions o;  // a field absent from an older file keeps its value of then (settings.h)
  problem::read_fields(j, &o,
                       [](PpoOptions& p, auto f) { visit_ppo_options(p, problem::by_key(f)); });
  return o;
}

void check_format(const nlohmann::json& j) {
  if (j.at("format").get<std::string>() != kPolicyFormat) {
    throw Error("not a gridrl policy file (format is not gridrl-policy)");
  }
  const int version = j.value("version", 1);
  if (version > kPolicyVersion) {
    throw Error("policy format version " + std::to_string(version) + " is newer than this " +
                "gridrl reads (" + std::to_string(kPolicyVersion) + "): update gridrl");
  }
}

}  // namespace

nlohmann::json to_json(const TrainSettings& s, const PolicyFacts& facts) {
  nlohmann::json j;
  j["format"] = kPolicyFormat;
  j["version"] = kPolicyVersion;
  j["policy"] = policy_kind_name(s.policy);
  j["agents"] = facts.load_names.size();
  j["load_names"] = facts.load_names;
  j["architecture"] = facts.architecture;
  j["actor_parameters"] = facts.actor_parameters;
  j["critic_parameters"] = facts.critic_parameters;
  j["iteration"] = facts.iteration;
  j["env_steps"] = facts.env_steps;
  j["seed"] = s.seed;
  j["target_iterations"] = s.target_iterations;
  j["problem"] = problem::to_json(s.problem);
  j["ppo"] = ppo_json(s.ppo);
  return j;
}

TrainSettings settings_from_json(const nlohmann::json& j, const std::string& path) {
  try {
    check_format(j);
    TrainSettings s;
    s.policy = parse_policy_kind(j.at("policy").get<std::string>());
    s.seed = j.at("seed").get<std::uint64_t>();
    s.target_iterations = j.value("target_iterations", 0);  // absent before it was recorded
    s.problem = problem::problem_from_json(j.at("problem"));
    s.ppo = ppo_from_json(j.at("ppo"));
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": bad policy settings: " + e.what());
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
}

std::vector<std::string> load_names_from_json(const nlohmann::json& j, const std::string& path) {
  try {
    return j.at("load_names").get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": bad policy settings: " + e.what());
  }
}

nlohmann::json read_policy_json(const std::string& dir) {
  if (dir.empty()) {
    throw Error("policy: needs the directory of a training run, e.g. policy:out/demo/train");
  }
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw Error(dir + ": no such directory (a trained policy is the --out DIR of gridrl train)");
  }
  const std::string path = dir + "/policy.json";
  if (!std::filesystem::exists(path, ec)) {
    throw Error(dir + ": no trained policy here (no policy.json; gridrl train --out " + dir +
                " writes one)");
  }
  return read_json_file(path);
}

}  // namespace gridrl::rl
