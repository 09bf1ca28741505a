// Where a feeder comes from: an OpenDSS script, or the built-in synthetic feeder of a seed.
// The one place that turns that choice into a loaded session (the environments, `solve`,
// `bench` and `report` all load feeders through it).
#pragma once

#include <cstdint>
#include <string>

#include "session/session.h"

namespace gridrl::session {

struct FeederSpec {
  std::string script_path;  // empty: built-in feeder
  std::uint64_t builtin_seed = 1;

  bool builtin() const { return script_path.empty(); }
};

// The name messages give the feeder: the script's path, or "<builtin feeder seed N>".
std::string feeder_origin(const FeederSpec& feeder);

// Runs the feeder's script in `session` (the built-in one from memory, its file paths relative
// to the working directory). Throws Error naming a missing script.
void load_feeder(Session* session, const FeederSpec& feeder);

}  // namespace gridrl::session
