// Settings given to a later command (train --resume, evaluate policy:DIR) against those a run
// saved: which of them differ, and how to say so. Front ends name the settings they were given
// by their JSON keys ("pv_scale"); the messages name them by their flags ("--pv-scale").
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace gridrl::problem {

// A given setting whose value is not the saved one.
struct Difference {
  std::string option;  // "--pv-scale"
  std::string given, saved;
};

// The settings among `given_keys` (in their order) whose value in `given_json` differs from the
// one in `saved_json`. Keys are looked up at the top level and in the "problem" and "ppo"
// objects; keys without a value in both, and "agents" (a spec such as "all" against the saved
// load names: the caller compares the agents), are not compared. Paths ("model", "loads") are
// equal when they name the same file; numbers when their values are.
std::vector<Difference> differences(const std::vector<std::string>& given_keys,
                                    const nlohmann::json& given_json,
                                    const nlohmann::json& saved_json);

// "--pv-scale 4 (saved: 2), --delta 0.05 (saved: 0.03)".
std::string describe(const std::vector<Difference>& d);

}  // namespace gridrl::problem
