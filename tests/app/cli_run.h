// Runs the gridrl binary of this build with arguments and captures its exit status, stdout and
// stderr (for the tests of the command line).
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "../dss/script_dir.h"

namespace gridrl::testing {

struct CliRun {
  int status = -1;
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `gridrl ARGS` (a shell fragment) in the directory `d`.
inline CliRun run_cli(const ScriptDir& d, const std::string& args) {
  const std::string out = d.path("stdout.txt"), err = d.path("stderr.txt");
  const std::string cmd = "cd '" + d.str() + "' && '" GRIDRL_BINARY_DIR "/gridrl' " + args + " >'" +
                          out + "' 2>'" + err + "'";
  const int raw = std::system(cmd.c_str());
  CliRun r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// One line on stderr, starting "error: ", and a non-zero exit.
inline ::testing::AssertionResult one_line_error(const CliRun& r) {
  if (r.status <= 0) return ::testing::AssertionFailure() << "exit status " << r.status;
  if (r.err.rfind("error: ", 0) != 0) {
    return ::testing::AssertionFailure() << "stderr does not start with 'error: ': " << r.err;
  }
  if (r.err.find('\n') != r.err.size() - 1) {
    return ::testing::AssertionFailure() << "more than one line: " << r.err;
  }
  return ::testing::AssertionSuccess();
}

}  // namespace gridrl::testing
