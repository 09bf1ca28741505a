// Given settings against saved ones (problem/setting_differences.h): which differ, in the
// order given, named by flag.
#include "problem/setting_differences.h"

#include <gtest/gtest.h>

#include <string>

namespace gridrl::problem {
namespace {

TEST(SettingDifferences, OnlyGivenKeysWithAnotherValueAreNamedInTheirOrder) {
  const nlohmann::json saved = {{"seed", 3},
                                {"problem", {{"pv_scale", 6.0}, {"agents", "a,b"}, {"mu", 0.1}}},
                                {"ppo", {{"gamma", 0.99}}}};
  const nlohmann::json given = {{"seed", 4},
                                {"problem", {{"pv_scale", 6}, {"agents", "all"}, {"mu", 0.2}}},
                                {"ppo", {{"gamma", 0.9}}}};
  // pv_scale 6 and 6.0 are one number; agents are compared by load name elsewhere; threads has
  // no saved value; mu differs but was not given.
  const std::vector<Difference> d =
      differences({"gamma", "pv_scale", "agents", "threads", "seed"}, given, saved);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].option, "--gamma");
  EXPECT_EQ(describe(d), "--gamma 0.9 (saved: 0.99), --seed 4 (saved: 3)");
  EXPECT_TRUE(differences({}, given, saved).empty());
}

TEST(SettingDifferences, PathsAreEqualWhenTheyNameTheSameFile) {
  const std::string file = std::string(GRIDRL_SOURCE_DIR) + "/tests/dss_cases/pq_load.dss";
  const std::string other =
      std::string(GRIDRL_SOURCE_DIR) + "/tests/../tests/dss_cases/pq_load.dss";
  EXPECT_TRUE(differences({"model"}, {{"model", other}}, {{"model", file}}).empty());
  const std::vector<Difference> d = differences({"model", "loads"}, {{"model", ""}, {"loads", "x"}},
                                                {{"model", file}, {"loads", ""}});
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(describe(d), "--model (none) (saved: " + file + "), --loads x (saved: (none))");
}

}  // namespace
}  // namespace gridrl::problem
