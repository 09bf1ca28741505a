// RegControl with reverse power (reversible, revneutral, the reverse settings, cogen) and the
// readings around it (PTphase max/min, line-drop compensation with its reverse R and X,
// Beckwith's LDC_Z, vlimit), on a hand-made feeder whose PV plant sends power back through
// the regulator at midday (tests/dss_cases/reverse_regulator.dss): what the rules say, and
// every node and tap of a day of 15-minute steps against OpenDSS itself, in static and time
// control mode (skipped, saying why, when dss-python is absent).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "../session_support.h"
#include "../test_support.h"
#include "powerflow/control_devices.h"
#include "powerflow/opendss_series.h"
#include "session/session.h"

namespace gridrl::powerflow {
namespace {

namespace ts = test_support;
using opendss_series::compare_with_opendss;
using opendss_series::Comparison;
using session::Session;

// The regulator's tap and reverse flag after each 15-minute step of a day.
struct Day {
  std::vector<int> taps;
  std::vector<bool> reverse, cogen;
};

Day run_day(const std::vector<std::string>& cmds) {
  Session s;
  s.run_file(ts::dss_case_path("reverse_regulator.dss"));
  for (const std::string& c : cmds) s.interpreter().run_command(c, SourceLocation{"test", 0});
  Day d;
  s.on_step = [&](const TimeStep&, PowerFlow& pf) {
    const model::Circuit& c = pf.circuit();
    d.taps.push_back(tap_position(*c.transformers.find("reg"), 1));
    d.reverse.push_back(c.regcontrols.items()[0].in_reverse_mode);
    d.cogen.push_back(c.regcontrols.items()[0].in_cogen_mode);
  };
  s.interpreter().run_command("Solve", SourceLocation{"test", 0});
  return d;
}

const char* const kStatic = "Set mode=daily stepsize=15m number=96 controlmode=static";
const char* const kTime = "Set mode=daily stepsize=15m number=96 controlmode=time";
constexpr size_t kNoon = 47;  // the step ending at 12:00

TEST(ReverseRegulator, WithoutReversibleTheRegulatorKeepsLookingForward) {
  const Day d = run_day({kStatic});
  ASSERT_EQ(d.taps.size(), 96u);
  for (size_t k = 0; k < d.taps.size(); ++k) EXPECT_FALSE(d.reverse[k]) << "step " << k + 1;
  EXPECT_GT(d.taps[kNoon], 0) << "the forward rule raises the tap against the far end's voltage";
}

TEST(ReverseRegulator, ReverseNeutralRunsTheTapToNeutralWhileThePowerRunsBack) {
  const Day d = run_day({"RegControl.reg.reversible=yes revneutral=yes", kStatic});
  EXPECT_TRUE(d.reverse[kNoon]);
  EXPECT_EQ(d.taps[kNoon], 0);
  EXPECT_FALSE(d.reverse[0]) << "forward at night";
  EXPECT_FALSE(d.reverse.back()) << "forward again in the evening";
  EXPECT_GT(d.taps.back(), 0);
}

TEST(ReverseRegulator, AThresholdAboveTheReversePowerKeepsItForward) {
  // At noon about 3.2 MW runs back through the regulator.
  const Day d =
      run_day({"RegControl.reg.reversible=yes revneutral=yes revthreshold=5000", kStatic});
  for (size_t k = 0; k < d.taps.size(); ++k) EXPECT_FALSE(d.reverse[k]) << "step " << k + 1;
}

TEST(ReverseRegulator, CogenerationModeLooksForwardWithTheReverseSettings) {
  const Day d = run_day({"RegControl.reg.cogen=yes revvreg=119", kStatic});
  EXPECT_TRUE(d.cogen[kNoon]);
  EXPECT_FALSE(d.reverse[kNoon]);
  const Day forward = run_day({kStatic});
  EXPECT_LT(d.taps[kNoon], forward.taps[kNoon]) << "regulating to 119 V instead of 122 V";
}

TEST(ReverseRegulator, TimeModeWaitsRevDelayBeforeReversing) {
  // With 15-minute steps the default revdelay (60 s) is due at the step after the one that
  // saw the power reversed; a revdelay of two hours at the eighth step after it, seven later.
  const Day quick = run_day({"RegControl.reg.reversible=yes revneutral=yes", kTime});
  const Day slow = run_day({"RegControl.reg.reversible=yes revneutral=yes revdelay=7200", kTime});
  size_t first_quick = 0, first_slow = 0;
  for (size_t k = quick.reverse.size(); k-- > 0;) {
    if (quick.reverse[k] && (k == 0 || !quick.reverse[k - 1])) first_quick = k;
  }
  for (size_t k = slow.reverse.size(); k-- > 0;) {
    if (slow.reverse[k] && (k == 0 || !slow.reverse[k - 1])) first_slow = k;
  }
  ASSERT_GT(first_quick, 0u);
  EXPECT_EQ(first_slow, first_quick + 7);
}

TEST(ReverseRegulator, ALikeCopyTakesTheSettingsNotTheDirection) {
  Session s;
  s.run_file(ts::dss_case_path("reverse_regulator.dss"));
  for (const char* c : {"RegControl.reg.reversible=yes revneutral=yes revvreg=121",
                        "Set mode=daily stepsize=15m number=48 controlmode=static", "Solve",
                        "New RegControl.copy like=reg enabled=no"}) {
    s.interpreter().run_command(c, SourceLocation{"test", 0});
  }
  const model::RegControl& reg = *s.circuit().regcontrols.find("reg");
  const model::RegControl& copy = *s.circuit().regcontrols.find("copy");
  ASSERT_TRUE(reg.in_reverse_mode) << "noon: the power runs back";
  EXPECT_FALSE(copy.in_reverse_mode);
  EXPECT_TRUE(copy.reversible && copy.rev_neutral);
  EXPECT_EQ(copy.rev_vreg, 121);
}

// ---- against OpenDSS ----

// `moves`: OpenDSS must move a tap between steps (in static mode a setting may hold one tap
// all day).
void expect_matches_opendss(const std::vector<std::string>& cmds, const std::string& label,
                            bool moves) {
  const Comparison c = compare_with_opendss(ts::dss_case_path("reverse_regulator.dss"), cmds, 96);
  if (c.steps < 0) GRIDRL_SKIP_DATA_TEST("OpenDSS is not available: " << c.worst);
  EXPECT_EQ(c.steps, 96) << label;
  EXPECT_LE(c.max_dv_pu, 1e-6) << label << ": worst at " << c.worst;
  EXPECT_EQ(c.tap_mismatches, 0) << label;
  if (moves) {
    EXPECT_GT(c.tap_changes, 0) << label << ": the case moves no tap";
  }
  std::printf("%s: max |dV| %.3g pu (at %s), %d taps by OpenDSS\n", label.c_str(), c.max_dv_pu,
              c.worst.c_str(), c.tap_changes);
}

// Regulating the reverse side against the stiff source runs the tap to its limit, one round
// of static control at a time: more rounds than the default 15.
const char* const kTight = "Set tolerance=1e-10 maxiterations=500 maxcontroliter=30";

TEST(ReverseRegulatorOpenDSS, EveryReverseSettingMatchesOpenDSSInBothControlModes) {
  const std::vector<std::string> settings = {
      "RegControl.reg.reversible=yes revneutral=yes",
      "RegControl.reg.reversible=yes revvreg=121 revband=2",
      "RegControl.reg.reversible=yes revvreg=121 revband=2 revdelay=1800 revthreshold=1500",
      "RegControl.reg.cogen=yes revvreg=119",
      "RegControl.reg.cogen=yes revneutral=yes",
      "RegControl.reg.reversible=yes ctprim=400 R=2 X=4 revR=1 revX=3 revvreg=121",
  };
  for (const std::string& setting : settings) {
    for (const char* mode : {kStatic, kTime}) {
      expect_matches_opendss({kTight, setting, mode}, setting + ", " + mode, mode == kTime);
    }
  }
}

TEST(ReverseRegulatorOpenDSS, PhaseSelectionCompensationAndVlimitMatchOpenDSS) {
  const std::vector<std::string> settings = {
      "RegControl.reg.ptphase=max",
      "RegControl.reg.ptphase=min",
      "RegControl.reg.ptphase=max ctprim=400 R=3 X=6",
      "RegControl.reg.ctprim=400 LDC_Z=5",
      "RegControl.reg.reversible=yes ctprim=400 LDC_Z=5 rev_Z=2 revvreg=121",
      // A remote bus with its own PT ratio; vlimit then reads the winding's first phase.
      "RegControl.reg.ptratio=60 remoteptratio=58 bus=far.2 vreg=124",
      "RegControl.reg.bus=far.2 vreg=121 vlimit=122",
  };
  for (const std::string& setting : settings) {
    for (const char* mode : {kStatic, kTime}) {
      expect_matches_opendss({kTight, setting, mode}, setting + ", " + mode, mode == kTime);
    }
  }
  // vlimit compares the voltage before compensation (in static mode OpenDSS's rounds do not
  // settle between the limit and the compensated band here).
  expect_matches_opendss({kTight, "RegControl.reg.ctprim=400 R=3 X=6 vlimit=124", kTime},
                         "R=3 X=6 vlimit=124, time", true);
}

}  // namespace
}  // namespace gridrl::powerflow
