// libFuzzer target: arbitrary bytes as OpenDSS script text through the reader.
// gridrl::Error is the expected answer to bad input; any other exception, a crash, a
// sanitizer report or a hang (run with -timeout=1) is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "common/error.h"
#include "common/log.h"
#include "dss/interpreter.h"

namespace {

// Relative Redirect/Compile/file= references resolve in an empty private directory, so the
// fuzzer cannot wander into the seed corpus or the repository.
const std::string& sandbox_dir() {
  static const std::string dir = [] {
    const auto d = std::filesystem::temp_directory_path() / "gridrl_fuzz_sandbox";
    std::filesystem::create_directories(d);
    return d.string();
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  gridrl::log::set_level(gridrl::log::Level::kQuiet);
  const std::string text(reinterpret_cast<const char*>(data), size);
  gridrl::dss::Interpreter interpreter;
  try {
    interpreter.run_text(text, "fuzz.dss", sandbox_dir());
  } catch (const gridrl::dss::InternalError& e) {
    // The reader's last-resort net caught a foreign exception: a check is missing.
    std::fprintf(stderr, "finding: %s\n", e.what());
    std::abort();
  } catch (const gridrl::Error&) {
    // Bad input reported cleanly: the expected outcome.
  }
  return 0;
}
