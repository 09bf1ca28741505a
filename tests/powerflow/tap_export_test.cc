// Export Taps (powerflow/tap_export.h): the file's lines by hand on a small case, and the whole
// file against OpenDSS's own Export Taps after daily runs (dss-python,
// tests/opendss/meters_reference.py --export taps; skipped, saying why, when it is absent):
// a regulator driven into reverse and cogeneration mode, IEEE 13, 34 and 123.
#include "powerflow/tap_export.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "../session_support.h"
#include "../test_support.h"
#include "common/error.h"

namespace gridrl::powerflow {
namespace {

namespace ts = test_support;

const char* const kHeader =
    "Name, RegControl, Tap, Min, Max, Step, Position, Winding, Direction, CogenMode";

TEST(TapExport, LinesByHand) {
  // The reverse-regulator case's 32 taps over 0.9..1.1: 0.00625 per step. Three steps up from
  // the middle, then a second RegControl moving winding 1 by tapwinding.
  auto s = ts::run_dss_case("reverse_regulator.dss",
                            {"Transformer.reg.wdg=2 tap=1.01875",
                             "New RegControl.second transformer=reg winding=2 tapwinding=1",
                             "Transformer.reg.wdg=1 tap=0.99375 numtaps=16"});
  const std::vector<std::string> lines = ts::split(export_taps_csv(s->circuit()), '\n');
  ASSERT_GE(lines.size(), 3u);
  EXPECT_EQ(lines[0], kHeader);
  EXPECT_EQ(lines[1], "reg, reg ,  1.01875,  0.90000,  1.10000,  0.00625, 3, 2, Forward, False");
  // Winding 1 of 16 taps: 0.0125 per step, 0.99375 is half a step below the middle, which
  // Pascal's Round takes to the even neighbour, 0.
  EXPECT_EQ(lines[2], "reg, second ,  0.99375,  0.90000,  1.10000,  0.01250, 0, 1, Forward, False");
  EXPECT_EQ(taps_file_name("IEEE13Nodeckt"), "IEEE13Nodeckt_EXP_Taps.csv");
  // Without RegControls, the header alone.
  auto plain = ts::run_dss_case("meter_line.dss", {});
  EXPECT_EQ(export_taps_csv(plain->circuit()), std::string(kHeader) + "\n");
}

// ---- against OpenDSS ----

// OpenDSS's Export Taps file after `cmds`; `absent` (and why) when dss-python is.
struct Reference {
  std::vector<std::string> lines;
  bool absent = false;
  std::string why;
};

Reference opendss_taps(const std::string& script, const std::vector<std::string>& cmds,
                       const std::string& file) {
  const std::string dir = ::testing::TempDir() + "/gridrl_taps_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  const int rc =
      ts::run_opendss_reference("meters_reference.py", script, cmds,
                                "--export taps --out " + ts::shell_quote(dir), dir + ".err");
  Reference ref;
  ref.why = ts::joined_lines(dir + ".err", " ");
  std::filesystem::remove(dir + ".err");
  ref.absent = rc == 3;
  if (rc != 0) {
    if (!ref.absent) ADD_FAILURE() << "meters_reference.py failed: " << ref.why;
    return ref;
  }
  ref.lines = ts::read_lines(dir + "/" + file);
  std::filesystem::remove_all(dir);
  return ref;
}

// gridrl's file equals OpenDSS's line for line; returns OpenDSS's (absent: not compared).
Reference expect_same_file(const std::string& script, const std::vector<std::string>& cmds,
                           const std::string& label) {
  auto s = ts::run_dss_case(script, cmds);
  const model::Circuit& c = s->circuit();
  const std::string file = taps_file_name(c.name_as_written.empty() ? c.name : c.name_as_written);
  const Reference ref = opendss_taps(
      script.find('/') == std::string::npos ? ts::dss_case_path(script) : script, cmds, file);
  if (ref.absent) return ref;
  if (ref.lines.empty()) ADD_FAILURE() << label << ": OpenDSS wrote no " << file;
  const std::vector<std::string> got = ts::split(export_taps_csv(c), '\n');
  EXPECT_EQ(got.size(), ref.lines.size()) << label;
  for (size_t k = 0; k < ref.lines.size() && k < got.size(); ++k) {
    EXPECT_EQ(got[k], ref.lines[k]) << label << ", line " << k + 1;
  }
  return ref;
}

TEST(TapExportOpenDSS, ReverseAndCogenerationModesMatchOpenDSS) {
  // At 13:00 the plant sends power back through the regulator: in reverse mode (reversible),
  // in cogeneration mode (cogen), after a morning of tap moves.
  const std::string day = "Set mode=daily stepsize=15m number=52 controlmode=time";
  const Reference reverse =
      expect_same_file("reverse_regulator.dss",
                       {"RegControl.reg.reversible=yes revvreg=121 revband=2", day, "Solve"},
                       "reversible, to 13:00");
  if (reverse.absent) GRIDRL_SKIP_DATA_TEST("OpenDSS (dss-python) is absent: " << reverse.why);
  ASSERT_EQ(reverse.lines.size(), 2u);
  EXPECT_NE(reverse.lines[1].find("Reverse, False"), std::string::npos) << reverse.lines[1];
  const Reference cogen =
      expect_same_file("reverse_regulator.dss",
                       {"RegControl.reg.cogen=yes revvreg=119", day, "Solve"}, "cogen, to 13:00");
  ASSERT_EQ(cogen.lines.size(), 2u);
  EXPECT_NE(cogen.lines[1].find("True"), std::string::npos) << cogen.lines[1];
}

TEST(TapExportOpenDSS, IeeeFeedersAfterADayMatchOpenDSS) {
  const char* const kDayShape =
      "New LoadShape.day npts=24 interval=1 mult=[0.5 0.45 0.42 0.4 0.42 0.5 0.65 0.8 0.9 0.95 "
      "1 1 0.98 0.96 0.95 0.97 1 1.05 1.1 1.08 1 0.85 0.7 0.6]";
  struct Case {
    const char* feeder;
    const char* label;
  };
  const Case cases[] = {{"feeders/13Bus/IEEE13Nodeckt.dss", "IEEE 13"},
                        {"feeders/34Bus/ieee34Mod2.dss", "IEEE 34 Mod2"},
                        {"feeders/123Bus/IEEE123Master.dss", "IEEE 123"}};
  int ran = 0;
  for (const Case& k : cases) {
    const std::string feeder = ts::shared_path(k.feeder);
    if (feeder.empty()) continue;
    // The snapshot the script solves, then a day in time mode (the taps move with the load).
    const Reference snapshot =
        expect_same_file(feeder, {}, std::string(k.label) + ", the script's solution");
    if (snapshot.absent) GRIDRL_SKIP_DATA_TEST("OpenDSS (dss-python) is absent: " << snapshot.why);
    expect_same_file(feeder,
                     {kDayShape, "BatchEdit Load..* daily=day", "Set mode=daily stepsize=1h",
                      "Set controlmode=time", "Solve"},
                     std::string(k.label) + ", a day in time mode");
    ++ran;
  }
  if (ran == 0) GRIDRL_SKIP_DATA_TEST("../shared/feeders (13Bus, 34Bus, 123Bus) is absent");
}

}  // namespace
}  // namespace gridrl::powerflow
