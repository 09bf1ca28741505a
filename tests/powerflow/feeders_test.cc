// The engine is general, not tuned to the reference cases: every other feeder we hold loads,
// converges, and sits in its own voltage range (to 0.002 pu) with the IEEE 34-node feeder's
// published regulator taps; so does the built-in synthetic feeder for several seeds. The
// time-series tests compare these feeders with OpenDSS itself.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <ostream>
#include <string>

#include "../test_support.h"
#include "feeders/builtin_feeder.h"
#include "powerflow/controls.h"
#include "session/session.h"

namespace gridrl::powerflow {
namespace {

using session::Session;

namespace ts = test_support;

struct FeederCase {
  const char* name;
  const char* script;  // under shared/
  // A three-wire delta system: node-to-ground voltages float on tiny shunts (transformer
  // anti-float conductance, line capacitance) and mean nothing, so it is judged on
  // line-to-line voltages instead.
  bool three_wire_delta;
  // The voltage range it must sit in: what the engine gives (the OpenDSS-checked cases agree
  // with OpenDSS to 1e-8 pu) widened by 0.002 pu, so that a wrong base, ratio or tap (0.6% a
  // step) shows while rounding does not.
  double low_pu, high_pu;
  // The regulators' published taps ("name=tap ..."), where the feeder's paper gives them.
  const char* published_taps;
};

void PrintTo(const FeederCase& c, std::ostream* os) { *os << c.name; }

// The IEEE 34-node feeder's published power flow (IEEE PES test feeder report): regulator 1
// at taps 12, 5, 5 and regulator 2 at 13, 11, 12, and 0.917 pu at bus 890 phase A, its lowest.
const char* kIeee34Taps = "creg1a=12 creg1b=5 creg1c=5 creg2a=13 creg2b=11 creg2c=12";
const FeederCase kFeeders[] = {
    {"IEEE34Mod1", "feeders/34Bus/Run_IEEE34Mod1.dss", false, 0.9158, 1.0520, kIeee34Taps},
    {"IEEE34Mod2", "feeders/34Bus/Run_IEEE34Mod2.dss", false, 0.9146, 1.0520, kIeee34Taps},
    {"IEEE37", "feeders/37Bus/ieee37.dss", true, 0.9212, 1.0314, ""},
    // The Run scripts set MaxIterations=20 as OpenDSS recommends for this feeder.
    {"IEEE8500", "feeders/8500-Node/Run_8500Node.dss", false, 0.9236, 1.0523, ""},
    {"IEEE8500Unbalanced", "feeders/8500-Node/Run_8500Node_Unbal.dss", false, 0.9094, 1.0520, ""},
    {"LVTestCase", "feeders/LVTestCase/Master.dss", false, 1.0244, 1.0515, ""},
};

struct VoltageRange {
  double min_pu = std::numeric_limits<double>::infinity();
  double max_pu = -std::numeric_limits<double>::infinity();
  std::string min_at, max_at;
  int checked = 0;
  int non_finite = 0;

  void add(double pu, const std::string& where) {
    ++checked;
    if (pu < min_pu) {
      min_pu = pu;
      min_at = where;
    }
    if (pu > max_pu) {
      max_pu = pu;
      max_at = where;
    }
  }
};

bool is_phase_node(const Network& net, int node) {
  const int number = net.nodes()[static_cast<size_t>(node)].number;
  return number >= 1 && number <= 3;
}

// Node-to-ground magnitudes of the phase conductors (nodes 1-3) of every bus with a base.
// Neutral and spare conductors (node 4 and up) sit near zero by design and are not ranged.
VoltageRange node_range(const PowerFlow& pf) {
  VoltageRange r;
  const Network& net = pf.network();
  for (int i = 0; i < net.num_nodes(); ++i) {
    const std::complex<double> v = pf.voltages()[static_cast<size_t>(i)];
    if (!std::isfinite(v.real()) || !std::isfinite(v.imag())) ++r.non_finite;
    if (pf.node_vbase_v(i) <= 0 || !is_phase_node(net, i)) continue;
    r.add(pf.vmag_pu(i), net.node_name(i));
  }
  return r;
}

// Line-to-line magnitudes between every pair of phase nodes of every bus with a base.
VoltageRange line_to_line_range(const PowerFlow& pf) {
  VoltageRange r;
  const Network& net = pf.network();
  for (const BusInfo& bus : net.buses()) {
    for (size_t a = 0; a < bus.nodes.size(); ++a) {
      for (size_t b = a + 1; b < bus.nodes.size(); ++b) {
        if (!is_phase_node(net, bus.nodes[a]) || !is_phase_node(net, bus.nodes[b])) continue;
        if (pf.node_vbase_v(bus.nodes[a]) <= 0) continue;
        r.add(ts::vll_pu(pf, bus.nodes[a], bus.nodes[b]),
              net.node_name(bus.nodes[a]) + "-" + net.node_name(bus.nodes[b]));
      }
    }
  }
  return r;
}

class FeederTest : public ::testing::TestWithParam<FeederCase> {};

TEST_P(FeederTest, ConvergesWithSensibleVoltages) {
  const std::string script = ts::shared_path(GetParam().script);
  if (script.empty()) {
    GRIDRL_SKIP_DATA_TEST("../shared/"
                          << GetParam().script << " not found: the " << GetParam().name
                          << " generality check is skipped (feeders live outside the repository)");
  }
  Session session;
  session.run_file(script);  // throws (failing the test) if a scripted Solve diverges
  session.ensure_solved();
  const ControlSummary& result = session.last();
  ASSERT_TRUE(result.last.converged()) << result.last.report();
  EXPECT_TRUE(result.controls_settled) << "controls still acting after MaxControlIter";

  const PowerFlow& pf = session.powerflow();
  const VoltageRange nodes = node_range(pf);
  EXPECT_EQ(nodes.non_finite, 0) << "NaN or infinite node voltages";
  ASSERT_GT(nodes.checked, 0) << "no node has a voltage base";
  const VoltageRange judged = GetParam().three_wire_delta ? line_to_line_range(pf) : nodes;
  ASSERT_GT(judged.checked, 0);
  EXPECT_GE(judged.min_pu, GetParam().low_pu) << "at " << judged.min_at;
  EXPECT_LE(judged.max_pu, GetParam().high_pu) << "at " << judged.max_at;
  std::string taps;
  for (const model::RegControl& rc : session.circuit().regcontrols.items()) {
    const model::Transformer* t = session.circuit().transformers.find(rc.transformer);
    ASSERT_NE(t, nullptr) << "RegControl." << rc.name;
    taps += (taps.empty() ? "" : " ") + rc.name + "=" +
            std::to_string(tap_position(*t, regulated_winding(rc)));
  }
  if (*GetParam().published_taps != 0) {
    EXPECT_EQ(taps, GetParam().published_taps);
  }
  std::printf(
      "[ measured ] %s: %d nodes, last solve %d iterations, %d control iterations, "
      "%d in all; %s %.6f pu (%s) .. %.6f pu (%s)\n",
      GetParam().name, pf.network().num_nodes(), result.last.iterations, result.control_iterations,
      result.total_iterations, GetParam().three_wire_delta ? "line-to-line" : "node", judged.min_pu,
      judged.min_at.c_str(), judged.max_pu, judged.max_at.c_str());
}

INSTANTIATE_TEST_SUITE_P(SharedFeeders, FeederTest, ::testing::ValuesIn(kFeeders),
                         [](const ::testing::TestParamInfo<FeederCase>& param_info) {
                           return std::string(param_info.param.name);
                         });

// Every regulator's tapped winding sits inside its tap range.
void expect_taps_in_range(const model::Circuit& circuit, std::string* report) {
  for (const model::RegControl& rc : circuit.regcontrols.items()) {
    const model::Transformer* t = circuit.transformers.find(rc.transformer);
    ASSERT_NE(t, nullptr) << "RegControl." << rc.name;
    const int tapped = regulated_winding(rc);
    const model::Winding& w = t->windings[static_cast<size_t>(tapped)];
    EXPECT_GE(w.tap, w.min_tap - 1e-12) << "RegControl." << rc.name;
    EXPECT_LE(w.tap, w.max_tap + 1e-12) << "RegControl." << rc.name;
    const int position = tap_position(*t, tapped);
    EXPECT_LE(std::abs(position), w.num_taps / 2) << "RegControl." << rc.name;
    *report += " " + rc.name + "=" + std::to_string(position);
  }
}

// The built-in feeder is what runs on a fresh machine: it must give ANSI-like voltages
// (its regulator holds ~124 V on 120 V) for every seed, not only the default one.
TEST(BuiltinFeederPowerFlowTest, ConvergesInsideVoltageBandForSeeds1To5) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    feeders::BuiltinFeederOptions options;
    options.seed = seed;
    options.profile_days = 1;  // the script does not depend on the profiles
    const feeders::BuiltinFeeder feeder = feeders::make_builtin_feeder(options);
    Session session;
    session.run_text(feeder.dss_script, "builtin seed " + std::to_string(seed), ".");
    ASSERT_TRUE(session.solved()) << "the built-in script ends with Solve";
    const ControlSummary& result = session.last();
    ASSERT_TRUE(result.last.converged()) << result.last.report();
    EXPECT_TRUE(result.controls_settled);
    const VoltageRange r = node_range(session.powerflow());
    EXPECT_EQ(r.non_finite, 0);
    ASSERT_GT(r.checked, 0);
    EXPECT_GE(r.min_pu, 0.95) << "at " << r.min_at;
    EXPECT_LE(r.max_pu, 1.06) << "at " << r.max_at;
    std::string taps;
    expect_taps_in_range(session.circuit(), &taps);
    std::printf(
        "[ measured ] builtin seed %d: %d nodes, %d iterations (%d control), "
        "%.6f pu (%s) .. %.6f pu (%s), taps%s\n",
        static_cast<int>(seed), session.powerflow().network().num_nodes(), result.last.iterations,
        result.control_iterations, r.min_pu, r.min_at.c_str(), r.max_pu, r.max_at.c_str(),
        taps.c_str());
  }
}

}  // namespace
}  // namespace gridrl::powerflow
