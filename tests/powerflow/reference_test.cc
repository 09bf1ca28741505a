// gridrl against OpenDSS: every node of the four reference cases (13Bus with OpenDSS's own
// taps, 13Bus and 123Bus with the published IEEE taps, Iowa 240-bus hour 1). Each case runs
// the exact commands OpenDSS ran (summary.txt's recipe_commands), then re-solves at tolerance
// 1e-10 as the reference answers were made, and must agree within 1e-6 pu and 1e-4 degrees.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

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
// Source power and losses at the tight tolerance, against OpenDSS's own at the same tolerance
// (summary.txt prints the source power at the default tolerance only, where the two engines'
// iterations stop at different points: 0.2 kW apart on the 13-bus feeder with fixed taps), as
// fractions of the source's |S|. The losses to a ten-millionth (0.4 W of the 13-bus feeder's
// 3.9 MVA, 3e-6 of its losses; measured 1e-8). The source power to a millionth: it sums a stiff
// source's currents, which a voltage difference of 1e-9 pu moves by ~2e-7 of |S| (Iowa:
// measured 2.6e-7, the others below 2e-9).
constexpr double kLossesRelativeTolerance = 1e-7;
constexpr double kSourceRelativeTolerance = 1e-6;

// OpenDSS's source power (delivered) and total losses, kW and kvar, at tolerance 1e-10 after the
// recipe (tests/opendss/totals_reference.py); empty where dss-python is absent (`why` says so).
std::vector<double> opendss_totals(const std::vector<std::string>& recipe, std::string* why) {
  std::string command = std::string(GRIDRL_OPENDSS_PYTHON) + " '" + GRIDRL_SOURCE_DIR +
                        "/tests/opendss/totals_reference.py'";
  for (const std::string& line : recipe) {
    std::string c = line;
    const size_t open = c.find('['), close = c.rfind(']');
    if (ts::lower(c).rfind("compile", 0) == 0 && open != std::string::npos) {
      c = "compile \"" + ts::shared_root() + "/" + c.substr(open + 1, close - open - 1) + "\"";
    }
    command += " -c '" + c + "'";
  }
  const std::string out = ::testing::TempDir() + "/gridrl_totals_" + std::to_string(getpid());
  const int rc = std::system((command + " >" + out + " 2>" + out + ".err").c_str());
  std::vector<double> totals;
  if (rc == 0) {
    for (const std::string& f : ts::split(ts::trim(ts::read_lines(out).at(0)), ' ')) {
      totals.push_back(ts::parse_double(f, out));
    }
  } else {
    for (const std::string& l : ts::read_lines(out + ".err")) *why += l + " ";
    if (!(WIFEXITED(rc) && WEXITSTATUS(rc) == 3)) *why = "FAILED: " + *why;
  }
  std::remove(out.c_str());
  std::remove((out + ".err").c_str());
  return totals;
}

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
  double tight_losses_kw = NAN, tight_losses_kvar = NAN;  // at tolerance 1e-10
};

// Reads the parts of summary.txt the tests use. Blocks ("recipe_commands:",
// "regulator_taps:") are the indented lines after their key.
Summary read_summary(const std::string& path) {
  Summary s;
  std::string block;
  for (const std::string& line : ts::read_lines(path)) {
    const bool indented = !line.empty() && (line[0] == ' ' || line[0] == '\t');
    if (!indented) block = ts::lower(ts::trim(line.substr(0, line.find(':'))));
    // "tight_tolerance_variant (...): ...; losses kW kvar at tight tolerance: 112.391420
    // 327.859954"
    const std::string losses_key = "losses kW kvar at tight tolerance:";
    if (!indented && block.rfind("tight_tolerance_variant", 0) == 0 &&
        line.find(losses_key) != line.npos) {
      const std::vector<std::string> f =
          ts::split(ts::trim(line.substr(line.find(losses_key) + losses_key.size())), ' ');
      s.tight_losses_kw = ts::parse_double(f.at(0), line);
      s.tight_losses_kvar = ts::parse_double(f.at(1), line);
    }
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
      GRIDRL_SKIP_DATA_TEST(
          "../shared/" << GetParam().folder << " not found: the OpenDSS reference comparison for "
                       << GetParam().name
                       << " is skipped (the reference answers live outside the repository)");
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

std::complex<double> node_voltage(const PowerFlow& pf, int node) {
  return node < 0 ? 0.0 : pf.voltages()[static_cast<size_t>(node)];
}

// OpenDSS's total losses (TDSSCircuit.Get_Losses: every enabled PD element that is not a shunt):
// here the power into all conductors of every line (switches included) and transformer, from
// each one's Yprim and the node voltages, kVA.
std::complex<double> series_losses_kva(const PowerFlow& pf) {
  std::complex<double> total = 0;
  for (const Primitive& p : pf.network().primitives()) {
    if (p.cls != model::ElementClass::kLine && p.cls != model::ElementClass::kTransformer) continue;
    const Eigen::Index m = static_cast<Eigen::Index>(p.nodes.size());
    for (Eigen::Index r = 0; r < m; ++r) {
      std::complex<double> current = 0;
      for (Eigen::Index c = 0; c < m; ++c) {
        current += p.y(r, c) * node_voltage(pf, p.nodes[static_cast<size_t>(c)]);
      }
      total += node_voltage(pf, p.nodes[static_cast<size_t>(r)]) * std::conj(current);
    }
  }
  return total * 1e-3;
}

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

TEST_P(ReferenceTest, SourcePowerAndLossesMatchOpenDss) {
  // The losses at the tight tolerance are also in summary.txt: OpenDSS's own numbers twice over.
  ASSERT_FALSE(std::isnan(summary_.tight_losses_kw)) << "summary.txt has no tight losses";
  const std::complex<double> losses = series_losses_kva(pf());
  const std::complex<double> source = pf().source_power_kva();
  const double scale = std::abs(source);
  EXPECT_NEAR(losses.real(), summary_.tight_losses_kw, kLossesRelativeTolerance * scale);
  EXPECT_NEAR(losses.imag(), summary_.tight_losses_kvar, kLossesRelativeTolerance * scale);
  std::string why;
  const std::vector<double> opendss = opendss_totals(summary_.recipe, &why);
  ASSERT_EQ(why.rfind("FAILED", 0), std::string::npos) << why;
  if (opendss.empty()) GRIDRL_SKIP_DATA_TEST("OpenDSS (dss-python) is absent: " << why);
  ASSERT_EQ(opendss.size(), 4u);
  EXPECT_NEAR(source.real(), opendss[0], kSourceRelativeTolerance * scale);
  EXPECT_NEAR(source.imag(), opendss[1], kSourceRelativeTolerance * scale);
  EXPECT_NEAR(losses.real(), opendss[2], kLossesRelativeTolerance * scale);
  EXPECT_NEAR(losses.imag(), opendss[3], kLossesRelativeTolerance * scale);
  std::printf(
      "[ measured ] %s: source %.6f kW %.6f kvar (OpenDSS %.6f %.6f), losses %.6f kW %.6f kvar "
      "(OpenDSS %.6f %.6f)\n",
      GetParam().name, source.real(), source.imag(), opendss[0], opendss[1], losses.real(),
      losses.imag(), opendss[2], opendss[3]);
}

INSTANTIATE_TEST_SUITE_P(OpenDss, ReferenceTest, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<ReferenceCase>& param_info) {
                           return std::string(param_info.param.name);
                         });

}  // namespace
}  // namespace gridrl::powerflow
