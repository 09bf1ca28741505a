#include "app/feeder_source.h"

#include <filesystem>

#include "common/error.h"
#include "feeders/builtin_feeder.h"

namespace gridrl::app {

void load_feeder(powerflow::Session* session, const std::string& script, std::uint64_t seed) {
  if (script.empty()) {
    feeders::BuiltinFeederOptions options;
    options.seed = seed;
    options.profile_days = 1;  // the script alone is needed here
    const feeders::BuiltinFeeder feeder = feeders::make_builtin_feeder(options);
    session->run_text(feeder.dss_script, "<builtin feeder seed " + std::to_string(seed) + ">",
                      std::filesystem::current_path().string());
    return;
  }
  if (!std::filesystem::exists(script)) throw Error("file not found: " + script);
  session->run_file(script);
}

}  // namespace gridrl::app
