// Which of the feeder's loads carry an inverter agent (--agents, "agents" in policy.json), as a
// value: the text a user writes is parsed once where the settings come in (the CLI, a JSON
// file, Python's keywords) and written back in the same form, so nothing past that edge reads
// the text again.
//   "all"        every load with data of non-zero peak (in the circuit's order)
//   "N"          N of them, evenly spread over that list (env/agents.h)
//   "a,b,c"      these loads (names case-insensitive)
//   "feeder:A"   the loads whose load-index `feeder` column is A
#pragma once

#include <string>
#include <vector>

namespace gridrl::env {

struct AgentChoice {
  enum class Kind { kAll, kCount, kGroup, kNames };
  Kind kind = Kind::kAll;
  int count = 0;                   // kCount: how many, >= 1
  std::string group;               // kGroup: the load index's `feeder` column, lower case
  std::vector<std::string> names;  // kNames: lower-case Load names, as listed

  static AgentChoice evenly_spread(int count);
  static AgentChoice loads(std::vector<std::string> names);
  bool operator==(const AgentChoice& o) const {
    return kind == o.kind && count == o.count && group == o.group && names == o.names;
  }
  bool operator!=(const AgentChoice& o) const { return !(*this == o); }
};

// Throws Error naming --agents for a count that is not a whole number >= 1 or an empty
// `feeder:`; "" and "all" (any case) are every load; names are split at commas and spaces.
AgentChoice parse_agent_choice(const std::string& text);
// The text parse_agent_choice reads back to the same value ("all", "16", "feeder:a", "a,b").
std::string text_of(const AgentChoice& choice);

// For the settings' CLI options (app/setting_options.h), found beside the type.
inline void parse_text(const std::string& text, AgentChoice* choice) {
  *choice = parse_agent_choice(text);
}

}  // namespace gridrl::env
