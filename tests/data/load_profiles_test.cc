// Synthesized load data (data/load_profiles.h, `--load-profiles`): the seeded draw, the peak
// scaling, the profile map's round trip, bad input, and IEEE 13 as an environment.
#include "data/load_profiles.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "common/error.h"
#include "env/pv_env.h"
#include "problem/problem.h"
#include "session/session.h"
#include "test_support.h"

namespace gridrl::data {
namespace {
namespace fs = std::filesystem;

// A fresh folder per test: profiles and a small feeder script.
class LoadProfiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    dir_ = fs::temp_directory_path() /
           ("gridrl_load_profiles_" + std::to_string(stamp) + "_" + info->name());
    fs::create_directories(dir_ / "lv");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) const {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  // Eight 4-minute profiles lv/p1.txt .. lv/p8.txt: profile i is (i, 2i, 4i, i), its peak 4i.
  std::string lv_folder() const {
    for (int i = 1; i <= 8; ++i) {
      write("lv/p" + std::to_string(i) + ".txt", std::to_string(i) + "\n" + std::to_string(2 * i) +
                                                     "\n" + std::to_string(4 * i) + "\n" +
                                                     std::to_string(i) + "\n\n");
    }
    return (dir_ / "lv").string();
  }
  // A one-bus circuit with six loads of 1..6 kW (pf 0.9 for even ones, kvar for odd ones), one
  // disabled and one of 0 kW.
  std::string script() const {
    std::string text = "Clear\nNew Circuit.c basekv=0.4 pu=1 phases=3 bus1=src\n";
    for (int i = 1; i <= 6; ++i) {
      const std::string name =
          "New Load.l" + std::to_string(i) + " phases=1 bus1=src.1 kV=0.23 kW=" + std::to_string(i);
      text += name + (i % 2 == 0 ? " pf=0.9\n" : " kvar=" + std::to_string(0.5 * i) + "\n");
    }
    text += "New Load.off phases=1 bus1=src.2 kV=0.23 kW=3 enabled=no\n";
    text += "New Load.zero phases=1 bus1=src.3 kV=0.23 kW=0\n";
    text += "Set VoltageBases=[0.4]\nCalcVoltageBases\n";
    return write("case.dss", text);
  }
  LoadData synthesize(const std::string& source, std::uint64_t seed,
                      std::vector<ProfileAssignment>* map = nullptr) const {
    session::Session session;
    const std::string path = script();
    session.run_file(path);
    return synthesize_load_data(session.circuit(), read_profile_pool(parse_profile_source(source)),
                                seed, path, map);
  }
  std::string error_of(const std::string& source) const {
    try {
      synthesize(source, 1);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

std::vector<std::string> profiles_of(const std::vector<ProfileAssignment>& map) {
  std::vector<std::string> names;
  for (const ProfileAssignment& a : map) names.push_back(a.profile);
  return names;
}

TEST_F(LoadProfiles, SameSeedSameMappingAndDataAnotherSeedAnother) {
  const std::string source = "lv:" + lv_folder();
  std::vector<ProfileAssignment> map1, map1_again, map2;
  const LoadData a = synthesize(source, 1, &map1);
  const LoadData b = synthesize(source, 1, &map1_again);
  const LoadData c = synthesize(source, 2, &map2);
  EXPECT_EQ(profiles_of(map1), profiles_of(map1_again));
  ASSERT_EQ(a.loads.size(), b.loads.size());
  for (size_t k = 0; k < a.loads.size(); ++k) {
    EXPECT_EQ(a.loads[k].p_kw, b.loads[k].p_kw) << a.loads[k].load_name;
    EXPECT_EQ(a.loads[k].q_kvar, b.loads[k].q_kvar) << a.loads[k].load_name;
  }
  EXPECT_NE(profiles_of(map1), profiles_of(map2));
  // Six loads of kW > 0 from eight profiles: one round of the shuffle, no profile twice.
  std::set<std::string> used;
  for (const ProfileAssignment& x : map1) {
    if (!x.profile.empty()) used.insert(x.profile);
  }
  EXPECT_EQ(used.size(), 6u);
}

TEST_F(LoadProfiles, EachPeakIsTheLoadsKwAndQKeepsItsRatio) {
  std::vector<ProfileAssignment> map;
  const LoadData data = synthesize("lv:" + lv_folder(), 7, &map);
  EXPECT_EQ(data.rows, 4);
  EXPECT_EQ(data.minutes_per_row, 1.0);
  ASSERT_EQ(data.loads.size(), 7u);  // l1..l6 and zero; not the disabled one
  EXPECT_EQ(data.find("off"), nullptr);
  for (int i = 1; i <= 6; ++i) {
    const LoadSeries* s = data.find("l" + std::to_string(i));
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->peak_p_kw(), static_cast<double>(i)) << s->load_name;
    // Every profile is (1, 2, 4, 1) x its own factor: the shape survives the scaling.
    EXPECT_DOUBLE_EQ(s->p_kw[0], i / 4.0) << s->load_name;
    EXPECT_DOUBLE_EQ(s->p_kw[1], i / 2.0) << s->load_name;
    const double kvar_per_kw = i % 2 == 0 ? std::sqrt(1 / (0.9 * 0.9) - 1) : 0.5;
    for (size_t r = 0; r < 4; ++r) {
      EXPECT_NEAR(s->q_kvar[r], s->p_kw[r] * kvar_per_kw, 1e-12) << s->load_name << " row " << r;
    }
  }
  const LoadSeries* zero = data.find("zero");
  ASSERT_NE(zero, nullptr);
  EXPECT_EQ(zero->peak_p_kw(), 0.0);
  EXPECT_EQ(map.back().load, "zero");
  EXPECT_EQ(map.back().profile, "");
}

TEST_F(LoadProfiles, TheMapFileRoundTrips) {
  std::vector<ProfileAssignment> map;
  synthesize("lv:" + lv_folder(), 3, &map);
  const std::string path = (dir_ / "profile_map.csv").string();
  write_profile_map(map, path);
  const std::vector<ProfileAssignment> back = read_profile_map(path);
  ASSERT_EQ(back.size(), map.size());
  for (size_t k = 0; k < map.size(); ++k) {
    EXPECT_EQ(back[k].load, map[k].load);
    EXPECT_EQ(back[k].profile, map[k].profile);
    EXPECT_EQ(back[k].profile_peak, map[k].profile_peak);
    EXPECT_EQ(back[k].peak_kw, map[k].peak_kw);
    EXPECT_EQ(back[k].peak_kvar, map[k].peak_kvar);
  }
}

TEST_F(LoadProfiles, BadValueNamesFileAndLine) {
  const std::string folder = lv_folder();
  write("lv/p5.txt", "1\n2\nx7\n1\n");
  const std::string e = error_of("lv:" + folder);
  EXPECT_NE(e.find((dir_ / "lv" / "p5.txt").string() + ":3"), std::string::npos) << e;
  EXPECT_NE(e.find("x7"), std::string::npos) << e;
}

TEST_F(LoadProfiles, GapAndUnequalLengthAreRefusedWithTheFile) {
  const std::string folder = lv_folder();
  write("lv/p2.txt", "1\n\n2\n1\n");
  EXPECT_NE(error_of("lv:" + folder).find((dir_ / "lv" / "p2.txt").string() + ":2"),
            std::string::npos);
  write("lv/p2.txt", "1\n2\n");
  const std::string e = error_of("lv:" + folder);
  EXPECT_NE(e.find("p2.txt"), std::string::npos) << e;
  EXPECT_NE(e.find("one time grid"), std::string::npos) << e;
}

TEST_F(LoadProfiles, UnknownSourceAndMissingPathsAreNamed) {
  EXPECT_NE(error_of("csv:x").find("unknown source"), std::string::npos);
  EXPECT_NE(error_of("lv:").find("unknown source"), std::string::npos);
  const std::string absent = (dir_ / "absent").string();
  EXPECT_NE(error_of("lv:" + absent).find(absent), std::string::npos);
  EXPECT_NE(error_of("iowa:" + absent + ".csv").find(absent + ".csv"), std::string::npos);
}

TEST_F(LoadProfiles, FeederWithoutLoadsIsAnError) {
  const std::string path = write("empty.dss",
                                 "Clear\nNew Circuit.c basekv=0.4 pu=1 phases=3 bus1=src\n"
                                 "Set VoltageBases=[0.4]\nCalcVoltageBases\n");
  session::Session session;
  session.run_file(path);
  try {
    synthesize_load_data(session.circuit(),
                         read_profile_pool(parse_profile_source("lv:" + lv_folder())), 1, path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no enabled Load"), std::string::npos) << e.what();
  }
}

TEST(LoadSources, EachFormReadsToItsKindAndWritesBackTheSameText) {
  EXPECT_FALSE(parse_load_source("").given());
  EXPECT_EQ(parse_load_source("shapes").kind, LoadSource::Kind::kShapes);
  const LoadSource file = parse_load_source("./shapes");  // a file of that name
  EXPECT_EQ(file.kind, LoadSource::Kind::kIndex);
  EXPECT_EQ(file.index_csv, "./shapes");
  EXPECT_FALSE(parse_profile_source(" ").given());
  EXPECT_EQ(parse_profile_source(" Builtin "), ProfileSource::builtin());
  const ProfileSource lv = parse_profile_source("LV: data/lv profiles");
  EXPECT_EQ(lv.kind, ProfileSource::Kind::kLvFolder);
  EXPECT_EQ(lv.path, "data/lv profiles");
  for (const char* text : {"iowa:a/load_index.csv", "lv:a b", "builtin"}) {
    EXPECT_EQ(text_of(parse_profile_source(text)), text);
  }
  EXPECT_EQ(text_of(parse_load_source("shapes")), "shapes");
  EXPECT_EQ(text_of(parse_load_source("a/index.csv")), "a/index.csv");
  EXPECT_EQ(test_support::error_of([] { parse_profile_source("iowa:"); }),
            "--load-profiles iowa:: unknown source; use iowa:INDEX.csv, lv:DIR or builtin");
}

TEST(LoadProfileSettings, SourceAndSeedAreSavedOnlyForSynthesizedData) {
  problem::ProblemSettings p;
  EXPECT_FALSE(problem::to_json(p).contains("load_profiles"));  // built-in feeder
  p.feeder.script_path = "feeder.dss";
  p.loads = parse_load_source("index.csv");
  EXPECT_FALSE(problem::to_json(p).contains("profile_seed"));  // read data: as before
  p.loads = LoadSource{};
  p.profile_seed = 9;
  const nlohmann::json j = problem::to_json(p);
  EXPECT_EQ(j.at("load_profiles"), "builtin");  // the default, resolved
  EXPECT_EQ(j.at("profile_seed"), 9);
  problem::ProblemSettings back;
  back = problem::problem_from_json(j, back);
  EXPECT_EQ(back.load_profiles, ProfileSource::builtin());
  EXPECT_EQ(back.profile_seed, 9u);
  p.loads = parse_load_source("index.csv");
  p.load_profiles = ProfileSource::builtin();
  EXPECT_THROW(problem::check(p), Error);  // both
}

TEST(LoadProfilesIeee13, LoadsAsAnEnvWithBuiltinAndIowaProfiles) {
  const std::string script = test_support::shared_path("feeders/13Bus/IEEE13Nodeckt.dss");
  if (script.empty()) {
    GRIDRL_SKIP_DATA_TEST(
        "../shared/feeders/13Bus/IEEE13Nodeckt.dss not found: the IEEE 13 feeder "
        "is shared data outside the repository");
  }
  problem::ProblemSettings p;
  p.feeder.script_path = script;
  std::vector<ProfileAssignment> map;
  const auto data = problem::load_problem_data(p, &map);  // default: builtin
  EXPECT_EQ(data->rows, 8760);
  EXPECT_EQ(map.size(), data->loads.size());
  const env::PvEnv env(p.feeder, data, p.config);
  EXPECT_EQ(env.num_agents(), 15);  // IEEE 13's loads, all with kW > 0
  for (const ProfileAssignment& a : map) {
    EXPECT_EQ(data->find(a.load)->peak_p_kw(), a.peak_kw) << a.load;
  }
  const std::string iowa = test_support::shared_path("data/iowa240/loads/csv/load_index.csv");
  if (iowa.empty())
    GRIDRL_SKIP_DATA_TEST("../shared/data/iowa240 not found: Iowa profiles skipped");
  p.load_profiles = parse_profile_source("iowa:" + iowa);
  EXPECT_EQ(problem::load_problem_data(p)->rows, 8760);
}

}  // namespace
}  // namespace gridrl::data
