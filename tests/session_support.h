// Test helpers that run OpenDSS text through a Session (header-only, as test_support.h).
#pragma once

#include <string>
#include <vector>

#include "common/error.h"
#include "session/session.h"
#include "test_support.h"

namespace gridrl::test_support {

// The message of the Error that running the tests/dss_cases script `file`, then `cmds` as lines
// 100, 101, ... of "x.dss", throws; "" when none does.
inline std::string dss_case_error(const std::string& file, const std::vector<std::string>& cmds) {
  try {
    session::Session s;
    s.run_file(dss_case_path(file));
    int line = 100;
    for (const std::string& c : cmds)
      s.interpreter().run_command(c, SourceLocation{"x.dss", line++});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace gridrl::test_support
