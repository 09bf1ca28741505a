// What a training run was set up with, as DIR/policy.json records it: the control problem
// (feeder, load data, agents by load name, mu, delta, k, scenario, ...), the policy, the PPO
// options and the seed. `train --resume` and `evaluate --controller policy:DIR` read it back.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/json_file.h"
#include "problem/problem.h"
#include "rl/networks.h"
#include "rl/ppo.h"

namespace gridrl::rl {

// policy.json's format: "format": "gridrl-policy", "version": kPolicyVersion. Version 1 is
// today's; it gained fields over time (target_iterations, problem.hours, ppo.autograd_update,
// ppo.reward, ppo.neighbor_weight, ppo.bootstrap_truncated, ppo.gain_caps), and a file without
// one reads with the value it had before the field existed (the struct defaults below; the
// reward then was global, the last step terminal, the gain caps uniform). A file of a newer
// version is an Error that says so.
inline constexpr int kPolicyVersion = 1;

using problem::ProblemSettings;  // with config.agents the agents' load names, comma separated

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
// Throws Error naming `path` when a required field is missing or a value is bad.
TrainSettings settings_from_json(const nlohmann::json& j, const std::string& path);
std::vector<std::string> load_names_from_json(const nlohmann::json& j, const std::string& path);

// DIR/policy.json of a training run, read and checked. An empty DIR, a missing directory and a
// directory without policy.json are Errors that say what DIR should be.
nlohmann::json read_policy_json(const std::string& dir);

}  // namespace gridrl::rl
