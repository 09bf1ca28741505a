// The regulator pass's disk cache (hourly_cache.h): a second instance of the same problem reads
// the pass and gets bitwise what computing it gives; any edit to what the pass depends on (the
// script, a file it redirects to, the data, the solve tolerance) computes it anew; a damaged
// file is a miss. The built-in feeder with line-drop compensation, so the taps move.
#include "env/hourly_cache.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "builtin_data.h"
#include "common/build_id.h"
#include "common/digest.h"
#include "dss/script_dir.h"
#include "env/instance.h"
#include "feeders/builtin_feeder.h"

namespace gridrl::env {
namespace {
namespace fs = std::filesystem;

class HourlyCache : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv("GRIDRL_CACHE_DIR", dir_.path("cache").c_str(), 1);
    ::unsetenv("GRIDRL_CACHE");
    // The feeder, its regulators' settings in a file of their own.
    dir_.write("regulators.dss", regulators(6));
    dir_.write("feeder.dss",
               feeders::make_builtin_feeder({}).dss_script + "Redirect regulators.dss\nSolve\n");
  }
  void TearDown() override { ::unsetenv("GRIDRL_CACHE_DIR"); }

  static std::string regulators(double r) {
    std::string s;
    for (const char* reg : {"reg1a", "reg1b", "reg1c"}) {
      s += "Edit RegControl." + std::string(reg) + " R=" + std::to_string(r) + " X=12\n";
    }
    return s;
  }
  FeederSpec feeder() const { return FeederSpec{dir_.path("feeder.dss"), 1}; }
  static EnvConfig config() {
    EnvConfig c;
    c.agents = gridrl::env::AgentChoice::evenly_spread(6);
    return c;
  }
  std::shared_ptr<const HourlyControls> pass(
      std::shared_ptr<const data::LoadData> data = testing::builtin_load_data(7),
      const EnvConfig& c = config()) const {
    return make_instance(feeder(), std::move(data), c)->hourly;
  }
  // The pass computed, the cache off.
  std::vector<ControlState> computed(
      std::shared_ptr<const data::LoadData> data = testing::builtin_load_data(7)) const {
    ::setenv("GRIDRL_CACHE", "off", 1);
    auto p = pass(std::move(data));
    ::unsetenv("GRIDRL_CACHE");
    EXPECT_FALSE(p->from_cache);
    return p->states;
  }
  size_t files() const {
    size_t n = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir_.path("cache"), ec)) n += e.is_regular_file();
    return n;
  }

  testing::ScriptDir dir_;
};

TEST_F(HourlyCache, TheSecondInstanceReadsThePassBitwiseAsComputed) {
  ASSERT_FALSE(code_build_id().empty()) << "the test binary has no GNU build ID";
  const auto first = pass();
  ASSERT_NE(first, nullptr);
  EXPECT_FALSE(first->from_cache);
  EXPECT_EQ(files(), 1u);
  const auto second = pass();
  EXPECT_TRUE(second->from_cache);
  EXPECT_EQ(second->states, first->states);
  EXPECT_EQ(second->failed, first->failed);
  EXPECT_EQ(second->failures, first->failures);
  EXPECT_EQ(second->states, computed());
  EXPECT_EQ(files(), 1u);
}

TEST_F(HourlyCache, AnEditToARedirectedFileComputesThePassAnew) {
  const auto before = pass();
  dir_.write("regulators.dss", regulators(3));
  const auto after = pass();
  EXPECT_FALSE(after->from_cache);
  EXPECT_NE(after->states, before->states) << "R=3 should move the taps elsewhere than R=6";
  EXPECT_EQ(after->states, computed());
  EXPECT_EQ(files(), 2u);
  dir_.write("regulators.dss", regulators(6));
  EXPECT_TRUE(pass()->from_cache) << "the first version's file is still there";
}

TEST_F(HourlyCache, OtherDataOrAnotherToleranceComputeThePassAnew) {
  pass();
  auto edited = std::make_shared<data::LoadData>(*testing::builtin_load_data(7));
  edited->loads[0].p_kw[30] *= 1.5;
  EXPECT_FALSE(pass(edited)->from_cache);
  EXPECT_TRUE(pass(edited)->from_cache);
  EnvConfig tighter = config();
  tighter.tolerance_pu = 1e-7;
  EXPECT_FALSE(pass(testing::builtin_load_data(7), tighter)->from_cache);
  EXPECT_EQ(files(), 3u);
}

TEST_F(HourlyCache, ADamagedFileIsAMissAndIsWrittenAnew) {
  const auto first = pass();
  ASSERT_EQ(files(), 1u);
  const fs::path file = fs::directory_iterator(dir_.path("cache"))->path();
  const auto size = fs::file_size(file);
  fs::resize_file(file, size - 3);
  const auto second = pass();
  EXPECT_FALSE(second->from_cache);
  EXPECT_EQ(second->states, first->states);
  EXPECT_EQ(fs::file_size(file), size);
  std::ofstream(file, std::ios::binary) << "not a cache file";
  EXPECT_FALSE(pass()->from_cache);
  EXPECT_TRUE(pass()->from_cache);
}

TEST_F(HourlyCache, OffWritesNothingAndAnUnwritableDirectoryIsNoError) {
  computed();
  EXPECT_EQ(files(), 0u);
  dir_.write("cache", "a file where the directory should be");
  const auto p = pass();
  EXPECT_FALSE(p->from_cache);
  EXPECT_EQ(p->states, computed());
}

TEST(Digest, PiecesAreDelimitedAndEveryBitCounts) {
  EXPECT_NE(Digest().add_bytes("ab").add_bytes("c").hex(),
            Digest().add_bytes("a").add_bytes("bc").hex());
  EXPECT_NE(Digest().add_double(0.0).hex(), Digest().add_double(-0.0).hex());
  EXPECT_EQ(Digest().add_doubles({1, 2}).hex(), Digest().add_doubles({1, 2}).hex());
  EXPECT_EQ(Digest().hex().size(), 32u);
}

}  // namespace
}  // namespace gridrl::env
