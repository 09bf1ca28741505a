// gridrl against OpenDSS: every node of the four reference cases (13Bus with OpenDSS's own
// taps, 13Bus and 123Bus with the published IEEE taps, Iowa 240-bus hour 1). Each case runs
// the exact commands OpenDSS ran (summary.txt's recipe_commands), then re-solves at tolerance
// 1e-10 as the reference answers were made, and must agree within 1e-6 pu and 1e-4 degrees.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "../test_support.h"
#include "common/error.h"
#include "powerflow/controls.h"
#include "session/session.h"

namespace gridrl::powerflow {
namespace {

using session::Session;

namespace ts = test_support;

constexpr double kVoltageTolerancePu = 1e-6;
constexpr double kAngleToleranceDeg = 1e-4;
// summary.txt prints source power for the default tolerance (1e-4) only; the tight re-solve
// moves voltages by at most 1.2e-5 pu (its own line), i.e. power by ~2e-5 relative, far
// inside this bound.
constexpr double kPowerRelativeTolerance = 5e-4;

struct ReferenceCase {
  const char* name;    // test name suffix
  const char* folder;  // under shared/
};

// Names the case in gtest's messages instead of dumping the struct's bytes.
void PrintTo(const ReferenceCase& c, std::ostream* os) { *os << c.name; }

const ReferenceCase kCases[] = {
    {"IEEE13", "feeders/reference/13Bus"},
    {"IEEE13FixedTaps", "feeders/reference/13Bus-fixedtaps"},
    {"IEEE123FixedTaps", "feeders/reference/123Bus-fixedtaps"},
    {"Iowa240", "data/iowa240/opendss-reference"},
};

struct Summary {
  std::vector<std::string> recipe;  // commands, in order
  std::map<std::string, int> taps;  // RegControl name (lower case) -> final tap position
  double total_power_kw = NAN, total_power_kvar = NAN;  // OpenDSS sign: negative = delivered
};

// "key: value   (comment)" -> value as a number.
double summary_number(const std::string& line) {
  return ts::parse_double(ts::trim(line.substr(line.find(':') + 1)), line);
}

// Reads the parts of summary.txt the tests use. Blocks ("recipe_commands:",
// "regulator_taps:") are the indented lines after their key.
Summary read_summary(const std::string& path) {
  Summary s;
  std::string block;
  for (const std::string& line : ts::read_lines(path)) {
    const bool indented = !line.empty() && (line[0] == ' ' || line[0] == '\t');
    if (!indented) block = ts::lower(ts::trim(line.substr(0, line.find(':'))));
    if (!indented && block == "total_power_kw") s.total_power_kw = summary_number(line);
    if (!indented && block == "total_power_kvar") s.total_power_kvar = summary_number(line);
    if (!indented || ts::trim(line).empty()) continue;
    if (block == "recipe_commands") s.recipe.push_back(ts::trim(line));
    if (block == "regulator_taps") {
      // "  regcontrol.reg1 tap=9"
      const std::vector<std::string> f = ts::split(ts::trim(line), ' ');
      const std::string name = ts::lower(f.front()).substr(std::string("regcontrol.").size());
      s.taps[name] = static_cast<int>(ts::parse_double(f.back().substr(4), line));
    }
  }
  return s;
}

// Runs one recipe line the way OpenDSS's driver did: `compile [path]` reads a file (paths
// start at the folder holding shared/), `solve` solves with controls, anything else is an
// ordinary command.
void run_recipe_line(Session* session, const std::string& command, int line) {
  const std::string lc = ts::lower(command);
  if (lc.rfind("compile", 0) == 0) {
    const size_t open = command.find('['), close = command.rfind(']');
    ASSERT_NE(open, std::string::npos) << command;
    session->run_file(ts::shared_root() + "/" + command.substr(open + 1, close - open - 1));
  } else if (lc == "solve") {
    const ControlSummary& result = session->solve();
    ASSERT_TRUE(result.last.converged()) << command << ": " << result.last.report();
  } else {
    session->interpreter().run_command(command, SourceLocation{"summary.txt recipe", line});
  }
}

class ReferenceTest : public ::testing::TestWithParam<ReferenceCase> {
 protected:
  void SetUp() override {
    folder_ = ts::shared_path(GetParam().folder);
    if (folder_.empty()) {
      GTEST_SKIP() << "../shared/" << GetParam().folder
                   << " not found: the OpenDSS reference comparison for " << GetParam().name
                   << " is skipped (the reference answers live outside the repository)";
    }
    summary_ = read_summary(folder_ + "/summary.txt");
    ASSERT_FALSE(summary_.recipe.empty()) << folder_ << "/summary.txt has no recipe_commands";
    session_ = std::make_unique<Session>();
    for (size_t i = 0; i < summary_.recipe.size(); ++i) {
      ASSERT_NO_FATAL_FAILURE(
          run_recipe_line(session_.get(), summary_.recipe[i], static_cast<int>(i) + 1));
    }
    // The reference answers: recipe + maxiterations=500 + tolerance=1e-10 + solve.
    session_->circuit().settings.tolerance = 1e-10;
    session_->circuit().settings.max_iterations = 500;
    const ControlSummary& tight = session_->solve();
    ASSERT_TRUE(tight.last.converged()) << tight.last.report();
    tight_iterations_ = tight.last.iterations;
  }

  PowerFlow& pf() { return session_->powerflow(); }

  std::string folder_;
  Summary summary_;
  std::unique_ptr<Session> session_;
  int tight_iterations_ = 0;
};

TEST_P(ReferenceTest, EveryNodeMatchesOpenDss) {
  const std::vector<ts::ReferenceNode> ref = ts::read_reference_nodes(folder_ + "/nodes.csv");
  ASSERT_FALSE(ref.empty());
  const ts::Comparison c = ts::compare_nodes(pf(), ref);
  EXPECT_TRUE(c.missing.empty()) << c.missing.size() << " reference nodes missing, first "
                                 << c.missing.front();
  EXPECT_EQ(pf().network().num_nodes(), static_cast<int>(ref.size()))
      << "node count differs from OpenDSS";
  EXPECT_LE(c.max_dvpu, kVoltageTolerancePu) << "worst node " << c.worst_vpu;
  EXPECT_LE(c.max_dangle_deg, kAngleToleranceDeg) << "worst node " << c.worst_angle;
  std::printf(
      "[ measured ] %s: %d nodes, max|dV| %.3e pu at %s, max|dangle| %.3e deg at %s, "
      "tight re-solve %d iterations\n",
      GetParam().name, c.compared, c.max_dvpu, c.worst_vpu.c_str(), c.max_dangle_deg,
      c.worst_angle.c_str(), tight_iterations_);
}

TEST_P(ReferenceTest, LineToLineMagnitudesMatchOpenDss) {
  const std::vector<ts::ReferenceVll> ref = ts::read_reference_vll(folder_ + "/vll.csv");
  ASSERT_FALSE(ref.empty());
  const ts::Comparison c = ts::compare_vll(pf(), ref);
  EXPECT_TRUE(c.missing.empty()) << c.missing.size() << " bus pairs missing, first "
                                 << c.missing.front();
  EXPECT_LE(c.max_dvpu, kVoltageTolerancePu) << "worst pair " << c.worst_vpu;
  std::printf("[ measured ] %s: %d line-to-line pairs, max|dVLL| %.3e pu at %s\n", GetParam().name,
              c.compared, c.max_dvpu, c.worst_vpu.c_str());
}

TEST_P(ReferenceTest, RegulatorTapsMatchOpenDss) {
  const model::Circuit& circuit = session_->circuit();
  EXPECT_EQ(circuit.regcontrols.size(), summary_.taps.size());
  std::string measured;
  for (const auto& [name, expected] : summary_.taps) {
    const model::RegControl* rc = circuit.regcontrols.find(name);
    ASSERT_NE(rc, nullptr) << "RegControl." << name;
    const model::Transformer* t = circuit.transformers.find(rc->transformer);
    ASSERT_NE(t, nullptr) << "RegControl." << name << " controls " << rc->transformer;
    const int tapped = regulated_winding(*rc);
    const int tap = tap_position(*t, tapped);
    EXPECT_EQ(tap, expected) << "RegControl." << name;
    measured += " " + name + "=" + std::to_string(tap);
  }
  std::printf("[ measured ] %s: taps%s\n", GetParam().name, measured.c_str());
}

TEST_P(ReferenceTest, SourcePowerMatchesOpenDss) {
  ASSERT_FALSE(std::isnan(summary_.total_power_kw)) << "summary.txt has no total_power_kW";
  ASSERT_FALSE(std::isnan(summary_.total_power_kvar)) << "summary.txt has no total_power_kvar";
  const std::complex<double> s = pf().source_power_kva();
  // OpenDSS prints the source injection (negative = delivered); ours is positive delivered.
  const double want_p = -summary_.total_power_kw, want_q = -summary_.total_power_kvar;
  EXPECT_NEAR(s.real(), want_p, kPowerRelativeTolerance * std::abs(want_p));
  EXPECT_NEAR(s.imag(), want_q, kPowerRelativeTolerance * std::abs(want_q));
  std::printf(
      "[ measured ] %s: source %.6f kW %.6f kvar (OpenDSS %.6f %.6f), rel. diff %.2e "
      "%.2e\n",
      GetParam().name, s.real(), s.imag(), want_p, want_q,
      std::abs(s.real() - want_p) / std::abs(want_p),
      std::abs(s.imag() - want_q) / std::abs(want_q));
}

INSTANTIATE_TEST_SUITE_P(OpenDss, ReferenceTest, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<ReferenceCase>& param_info) {
                           return std::string(param_info.param.name);
                         });

}  // namespace
}  // namespace gridrl::powerflow
