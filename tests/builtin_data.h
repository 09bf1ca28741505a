// Load data of the built-in feeder (seed 1) for tests that need no external data: `days` days
// of its synthetic hourly profiles, built once per length and shared.
#pragma once

#include <map>
#include <memory>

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

}  // namespace gridrl::testing
