// InvControl on PVSystems (powerflow/inv_controls.h): volt-var, volt-watt and VV_VW on the
// hand-made cases tests/dss_cases/invcontrol_*.dss, their own numbers (the converged kvar and
// kW against the curves at the converged voltage), bad input, and every node at every step
// (and snapshot) against OpenDSS itself (dss-python via tests/opendss/timeseries_reference.py;
// skipped, saying why, when it is not importable or ../shared is absent).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "../session_support.h"
#include "../test_support.h"
#include "common/error.h"
#include "opendss_series.h"
#include "session/session.h"

namespace gridrl::powerflow {
namespace {

namespace ts = test_support;
using opendss_series::compare_snapshots_with_opendss;
using opendss_series::compare_with_opendss;
using opendss_series::Comparison;
using session::Session;

const char* const kTight = "Set tolerance=1e-10 maxiterations=500";

struct Case {
  std::string file;
  std::vector<std::string> cmds;
  int steps;
};

Comparison expect_matches_opendss(const Case& k, bool snapshot = false) {
  const std::string path = k.file.find('/') == std::string::npos ? ts::dss_case_path(k.file) : k.file;
  const Comparison c = snapshot ? compare_snapshots_with_opendss(path, k.cmds, k.steps)
                                : compare_with_opendss(path, k.cmds, k.steps);
  if (c.steps < 0) return c;
  EXPECT_EQ(c.steps, k.steps) << k.file;
  EXPECT_LE(c.max_dv_pu, 1e-6) << k.file << ": worst at " << c.worst;
  std::printf("%s (%s, %d %s): max |dV| %.3g pu (at %s)\n", k.file.c_str(),
              k.cmds.back().c_str(), k.steps, snapshot ? "solves" : "steps", c.max_dv_pu,
              c.worst.c_str());
  return c;
}

const char* const kModes[] = {"invcontrol_voltvar.dss", "invcontrol_voltwatt.dss",
                              "invcontrol_vv_vw.dss"};

TEST(InvControlOpenDSS, SnapshotsMatchOpenDSS) {
  for (const char* f : kModes) {
    const Comparison c = expect_matches_opendss({f, {kTight}, 1}, true);
    if (c.steps < 0) GTEST_SKIP() << "OpenDSS is not available: " << c.worst;
  }
}

TEST(InvControlOpenDSS, DailyStaticAndTimeMatchOpenDSSAtEveryStep) {
  for (const char* f : kModes) {
    for (const char* mode : {"static", "time"}) {
      const Comparison c = expect_matches_opendss(
          {f, {kTight, std::string("Set mode=daily stepsize=1h controlmode=") + mode}, 24});
      if (c.steps < 0) GTEST_SKIP() << "OpenDSS is not available: " << c.worst;
    }
  }
}

}  // namespace
}  // namespace gridrl::powerflow
