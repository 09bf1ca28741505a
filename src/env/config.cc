#include "env/config.h"

#include <cmath>

#include "common/error.h"
#include "common/strings.h"

namespace gridrl::env {

bool EnvConfig::IsValid(std::string* error) const {
  std::string why =
      first_range_error(*this, [](const EnvConfig& c, auto field) { visit_config(c, field); });
  for (const auto& [name, m] : mu_per_load) {
    if (why.empty() && !(m >= 0)) why = "mu for " + name + " must be >= 0";
  }
  if (why.empty()) return true;
  *error = why;
  return false;
}

double EnvConfig::mu_for(const std::string& load_name) const {
  auto it = mu_per_load.find(to_lower(load_name));
  return it == mu_per_load.end() ? mu : it->second;
}

ScenarioMode parse_scenario(const std::string& text) {
  const std::string t = to_lower(text);
  if (t == "paper") return ScenarioMode::kPaper;
  if (t == "solar") return ScenarioMode::kSolar;
  throw Error("unknown scenario mode '" + text + "' (use paper or solar)");
}

HourSet parse_hour_set(const std::string& text) {
  const std::string t = to_lower(text);
  if (t == "all") return HourSet::kAll;
  if (t == "train") return HourSet::kTrain;
  if (t == "test") return HourSet::kTest;
  throw Error("unknown hour set '" + text + "' (use train, test or all)");
}

const char* hour_set_name(HourSet set) {
  switch (set) {
    case HourSet::kAll:
      return "all";
    case HourSet::kTrain:
      return "train";
    case HourSet::kTest:
      return "test";
  }
  return "?";
}

std::vector<int> hours_in_set(HourSet set, int rows, double minutes_per_row) {
  constexpr double kMinutesPerDay = 24 * 60;
  // Short data have no fifth day; their hours are the units split instead.
  const bool by_day = rows * minutes_per_row >= kTestDayPeriod * kMinutesPerDay;
  const double unit_minutes = by_day ? kMinutesPerDay : 60.0;
  std::vector<int> out;
  for (int r = 0; r < rows; ++r) {
    const long long unit = static_cast<long long>(std::floor(r * minutes_per_row / unit_minutes));
    const bool test = unit % kTestDayPeriod == kTestDayPeriod - 1;
    if (set == HourSet::kAll || (set == HourSet::kTest) == test) out.push_back(r);
  }
  return out;
}

const char* scenario_name(ScenarioMode mode) {
  return mode == ScenarioMode::kPaper ? "paper" : "solar";
}

}  // namespace gridrl::env
