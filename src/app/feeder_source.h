// Where a command's feeder comes from: an OpenDSS script path, or the built-in feeder.
#pragma once

#include <cstdint>
#include <string>

#include "powerflow/session.h"

namespace gridrl::app {

// Runs `script` in the session; an empty path loads the built-in feeder for `seed`.
void load_feeder(powerflow::Session* session, const std::string& script, std::uint64_t seed);

}  // namespace gridrl::app
