// What a training run was set up with, as DIR/policy.json records it: the control problem
// (feeder, load data, agents by load name, mu, delta, k, scenario, ...), the policy, the PPO
// options and the seed. `train --resume` and `evaluate --controller policy:DIR` read it back.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "env/config.h"
#include "rl/networks.h"
#include "rl/ppo.h"

namespace gridrl::rl {

struct ProblemSettings {
  std::string model;  // OpenDSS script; empty: the built-in feeder
  std::string loads;  // load-index CSV (empty with the built-in feeder)
  std::uint64_t feeder_seed = 1;
  env::EnvConfig config;  // with config.agents the agents' load names, comma separated
};

struct TrainSettings {
  ProblemSettings problem;
  PolicyKind policy = PolicyKind::kDecentralized;
  PpoOptions ppo;
  std::uint64_t seed = 1;
  // The run's target (train --iterations): where `train --resume` continues to. 0 in
  // policy.json files written before it was recorded.
  int target_iterations = 0;
};

// Facts of the trained policy written next to the settings.
struct PolicyFacts {
  std::vector<std::string> load_names;  // the agents, in order
  std::string architecture;
  int64_t actor_parameters = 0;  // excluding the log-std
  int64_t critic_parameters = 0;
  int iteration = 0;
  long long env_steps = 0;
};

nlohmann::json to_json(const TrainSettings& s, const PolicyFacts& facts);
// The "problem" object of policy.json alone.
nlohmann::json to_json(const ProblemSettings& p);
// Throws Error naming `path` when a field is missing or of the wrong type.
TrainSettings settings_from_json(const nlohmann::json& j, const std::string& path);
std::vector<std::string> load_names_from_json(const nlohmann::json& j, const std::string& path);
nlohmann::json read_json_file(const std::string& path);  // throws Error naming the file

// DIR/policy.json of a training run, read and checked. An empty DIR, a missing directory and a
// directory without policy.json are Errors that say what DIR should be.
nlohmann::json read_policy_json(const std::string& dir);

}  // namespace gridrl::rl
