// Load data of the built-in feeder (seed 1) for tests that need no external data: `days` days
// of its synthetic hourly profiles, built once per length and shared.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "data/load_data.h"
#include "feeders/builtin_feeder.h"

namespace gridrl::testing {

inline std::shared_ptr<const data::LoadData> builtin_load_data(int days = 28) {
  static std::map<int, std::shared_ptr<const data::LoadData>> cache;
  auto& data = cache[days];
  if (!data) {
    feeders::BuiltinFeederOptions o;
    o.profile_days = days;
    data = std::make_shared<data::LoadData>(
        data::from_builtin_profiles(feeders::make_builtin_feeder(o).profiles));
  }
  return data;
}

// Load data holding each named load at a constant kW and kvar, every hour of 28 days: for the
// small circuits tests write themselves.
struct ConstantLoad {
  std::string name;
  double kw, kvar;
};
inline std::shared_ptr<const data::LoadData> constant_load_data(
    const std::vector<ConstantLoad>& loads) {
  std::vector<feeders::BuiltinLoadProfile> profiles;
  for (const ConstantLoad& l : loads) {
    feeders::BuiltinLoadProfile p;
    p.load_name = l.name;
    p.p_kw.assign(28 * 24, l.kw);
    p.q_kvar.assign(28 * 24, l.kvar);
    profiles.push_back(p);
  }
  return std::make_shared<data::LoadData>(data::from_builtin_profiles(profiles));
}

}  // namespace gridrl::testing
