#include "env/agent_choice.h"

#include <cmath>

#include "common/error.h"
#include "common/strings.h"

namespace gridrl::env {
namespace {

constexpr const char* kGroupPrefix = "feeder:";

}  // namespace

AgentChoice AgentChoice::evenly_spread(int n) {
  AgentChoice c;
  c.kind = Kind::kCount;
  c.count = n;
  return c;
}

AgentChoice AgentChoice::loads(std::vector<std::string> load_names) {
  AgentChoice c;
  c.kind = Kind::kNames;
  for (std::string& n : load_names) n = to_lower(trim(n));
  c.names = std::move(load_names);
  return c;
}

AgentChoice parse_agent_choice(const std::string& text) {
  const std::string t = to_lower(trim(text));
  if (t.empty() || t == "all") return AgentChoice{};
  if (t.rfind(kGroupPrefix, 0) == 0) {
    AgentChoice c;
    c.kind = AgentChoice::Kind::kGroup;
    c.group = trim(t.substr(std::string(kGroupPrefix).size()));
    if (c.group.empty()) throw Error("--agents " + text + ": feeder: needs a group name");
    return c;
  }
  double count = 0;
  if (parse_double_strict(t, &count)) {
    if (count < 1 || count != std::floor(count) || count > 1e9) {
      throw Error("--agents " + text +
                  ": need a whole number from 1 to the number of loads with data");
    }
    return AgentChoice::evenly_spread(static_cast<int>(count));
  }
  return AgentChoice::loads(split(t, ", "));
}

std::string text_of(const AgentChoice& c) {
  switch (c.kind) {
    case AgentChoice::Kind::kAll:
      return "all";
    case AgentChoice::Kind::kCount:
      return std::to_string(c.count);
    case AgentChoice::Kind::kGroup:
      return kGroupPrefix + c.group;
    case AgentChoice::Kind::kNames: {
      std::string out;
      for (const std::string& n : c.names) out += (out.empty() ? "" : ",") + n;
      return out;
    }
  }
  return "all";
}

}  // namespace gridrl::env
