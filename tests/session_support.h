// Test helpers that run OpenDSS text through a Session (header-only, as test_support.h).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/error.h"
#include "session/session.h"
#include "test_support.h"

namespace gridrl::test_support {

// A Session that has run `script` (a tests/dss_cases file name, or a path), then `cmds` as lines
// first_line, first_line + 1, ... of "x.dss".
inline std::unique_ptr<session::Session> run_dss_case(const std::string& script,
                                                      const std::vector<std::string>& cmds,
                                                      int first_line = 1) {
  auto s = std::make_unique<session::Session>();
  s->run_file(script.find('/') == std::string::npos ? dss_case_path(script) : script);
  int line = first_line;
  for (const std::string& c : cmds)
    s->interpreter().run_command(c, SourceLocation{"x.dss", line++});
  return s;
}

// The message of the Error that running the tests/dss_cases script `file`, then `cmds` as lines
// 100, 101, ... of "x.dss", throws; "" when none does.
inline std::string dss_case_error(const std::string& file, const std::vector<std::string>& cmds) {
  try {
    run_dss_case(file, cmds, 100);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace gridrl::test_support
