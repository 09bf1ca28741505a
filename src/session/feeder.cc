#include "session/feeder.h"

#include <filesystem>

#include "common/error.h"
#include "feeders/builtin_feeder.h"

namespace gridrl::session {

std::string feeder_origin(const FeederSpec& feeder) {
  return feeder.builtin() ? "<builtin feeder seed " + std::to_string(feeder.builtin_seed) + ">"
                          : feeder.script_path;
}

void load_feeder(Session* session, const FeederSpec& feeder) {
  if (feeder.builtin()) {
    feeders::BuiltinFeederOptions options;
    options.seed = feeder.builtin_seed;
    options.profile_days = 1;  // the script alone is needed here
    session->run_text(feeders::make_builtin_feeder(options).dss_script, feeder_origin(feeder),
                      std::filesystem::current_path().string());
    return;
  }
  if (!std::filesystem::exists(feeder.script_path)) {
    throw Error("file not found: " + feeder.script_path);
  }
  session->run_file(feeder.script_path);
}

}  // namespace gridrl::session
