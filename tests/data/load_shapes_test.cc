// `--loads shapes`: a script's LoadShapes as load data (data/load_shapes.h), on
// tests/dss_cases/load_shapes.dss, on small scripts of bad input, and on the European LV case.
#include "data/load_shapes.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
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

LoadData shapes_of_script(const std::string& path) {
  session::Session session;
  session.run_file(path);
  return from_load_shapes(session.circuit(), path);
}

void expect_series(const LoadData& data, const std::string& load, const std::vector<double>& p,
                   const std::vector<double>& q) {
  const LoadSeries* s = data.find(load);
  ASSERT_NE(s, nullptr) << load;
  ASSERT_EQ(s->p_kw.size(), p.size()) << load;
  ASSERT_EQ(s->q_kvar.size(), q.size()) << load;
  for (size_t k = 0; k < p.size(); ++k) {
    EXPECT_NEAR(s->p_kw[k], p[k], 1e-12) << load << " P point " << k;
    EXPECT_NEAR(s->q_kvar[k], q[k], 1e-12) << load << " Q point " << k;
  }
}

TEST(LoadShapes, ReadsInlineAndFileMultsBothUseActualWays) {
  const LoadData data = shapes_of_script(test_support::dss_case_path("load_shapes.dss"));
  EXPECT_EQ(data.rows, 4);
  EXPECT_EQ(data.minutes_per_row, 15.0);  // minterval=15, sinterval=900, interval=0.25 agree
  ASSERT_EQ(data.loads.size(), 3u);
  // useactual=no, inline mult: P = kW x mult, Q = kvar(pf 0.8) x mult.
  expect_series(data, "a", {1, 2, 0.5, 0}, {0.75, 1.5, 0.375, 0});
  // useactual=yes, file mult: P = mult kW, Q = P tan(acos 0.6).
  expect_series(data, "b", {3, 1.5, 0, 0.75}, {4, 2, 0, 1});
  // daily= only, file mult (two values on its first line), inline qmult: Q = kvar x qmult.
  expect_series(data, "c", {4, 2, 1, 4}, {1, 0, 2, 1});
  ASSERT_EQ(data.files_read.size(), 2u);
  EXPECT_NE(data.files_read[0].find("actual_kw.txt"), std::string::npos);
}

// A fresh directory per test for scripts of bad (or odd) input.
class LoadShapesInput : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    dir_ = fs::temp_directory_path() /
           ("gridrl_load_shapes_" + std::to_string(stamp) + "_" + info->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) const {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  // A one-bus circuit with `shapes_and_loads` (lines) appended, written as case.dss.
  std::string script(const std::string& shapes_and_loads) const {
    return write("case.dss",
                 "Clear\n"
                 "New Circuit.c basekv=0.4 pu=1 phases=3 bus1=src\n" +
                     shapes_and_loads + "Set VoltageBases=[0.4]\nCalcVoltageBases\n");
  }
  std::string error_of(const std::string& path) const {
    try {
      shapes_of_script(path);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

TEST_F(LoadShapesInput, BadNumberInAMultFileNamesFileAndLine) {
  write("m.txt", "1\n0.5\nabc\n1\n");
  const std::string path = script(
      "New Loadshape.s npts=4 minterval=1 mult=(file=m.txt)\n"
      "New Load.l phases=1 bus1=src.1 kV=0.23 kW=1 yearly=s\n");
  const std::string e = error_of(path);
  EXPECT_NE(e.find((dir_ / "m.txt").string() + ":3"), std::string::npos) << e;
  EXPECT_NE(e.find("abc"), std::string::npos) << e;
}

TEST_F(LoadShapesInput, MissingMultFileNamesTheFileAndScriptLine) {
  const std::string path = script(
      "New Loadshape.s npts=4 minterval=1 mult=(file=absent.txt)\n"
      "New Load.l phases=1 bus1=src.1 kV=0.23 kW=1 yearly=s\n");
  const std::string e = error_of(path);
  EXPECT_NE(e.find(path + ":3"), std::string::npos) << e;
  EXPECT_NE(e.find("absent.txt"), std::string::npos) << e;
}

TEST_F(LoadShapesInput, NptsMismatchNamesShapeFileAndLine) {
  write("m.txt", "1\n0.5\n0.25\n");
  const std::string path = script(
      "New Loadshape.s npts=4 minterval=1 mult=(file=m.txt)\n"
      "New Load.l phases=1 bus1=src.1 kV=0.23 kW=1 yearly=s\n");
  const std::string e = error_of(path);
  EXPECT_NE(e.find(path + ":3"), std::string::npos) << e;
  EXPECT_NE(e.find("LoadShape.s"), std::string::npos) << e;
  EXPECT_NE(e.find("m.txt"), std::string::npos) << e;
  EXPECT_NE(e.find("npts=4 but mult has 3 values"), std::string::npos) << e;
}

TEST_F(LoadShapesInput, UndefinedShapeNamesTheLoadAndLine) {
  const std::string path = script("New Load.l phases=1 bus1=src.1 kV=0.23 kW=1 yearly=nowhere\n");
  const std::string e = error_of(path);
  EXPECT_NE(e.find(path + ":3"), std::string::npos) << e;
  EXPECT_NE(e.find("Load.l"), std::string::npos) << e;
  EXPECT_NE(e.find("nowhere"), std::string::npos) << e;
}

TEST_F(LoadShapesInput, ShapesOnDifferentGridsAreRefused) {
  const std::string path = script(
      "New Loadshape.s1 npts=2 minterval=1 mult=[1 1]\n"
      "New Loadshape.s2 npts=2 minterval=5 mult=[1 1]\n"
      "New Load.l1 phases=1 bus1=src.1 kV=0.23 kW=1 yearly=s1\n"
      "New Load.l2 phases=1 bus1=src.2 kV=0.23 kW=1 yearly=s2\n");
  const std::string e = error_of(path);
  EXPECT_NE(e.find(path + ":4"), std::string::npos) << e;  // s2's definition
  EXPECT_NE(e.find("5 min"), std::string::npos) << e;
}

TEST_F(LoadShapesInput, NegativeLoadNamesShapeAndPoint) {
  const std::string path = script(
      "New Loadshape.s npts=3 minterval=1 mult=[1 -0.5 1]\n"
      "New Load.l phases=1 bus1=src.1 kV=0.23 kW=1 yearly=s\n");
  const std::string e = error_of(path);
  EXPECT_NE(e.find(path + ":3"), std::string::npos) << e;
  EXPECT_NE(e.find("LoadShape.s: point 2 gives Load.l P = -0.5"), std::string::npos) << e;
}

TEST_F(LoadShapesInput, NoShapeAtAllIsAnError) {
  const std::string path = script("New Load.l phases=1 bus1=src.1 kV=0.23 kW=1\n");
  EXPECT_NE(error_of(path).find("no enabled Load has a yearly or daily LoadShape"),
            std::string::npos);
}

// Loads without a shape draw their kW and kvar in every row (OpenDSS's "no variation"); a
// kvar given after pf leaves a useactual shape's Q at zero (OpenDSS's PFSpecified cleared).
TEST_F(LoadShapesInput, UnshapedLoadsAreConstantAndKvarClearsActualPf) {
  const std::string path = script(
      "New Loadshape.s npts=3 minterval=10 mult=[2 1 0.5] useactual=yes\n"
      "New Load.shaped phases=1 bus1=src.1 kV=0.23 kW=1 pf=0.9 kvar=0.3 yearly=s\n"
      "New Load.flat phases=1 bus1=src.2 kV=0.23 kW=2 kvar=0.5\n");
  const LoadData data = shapes_of_script(path);
  EXPECT_EQ(data.rows, 3);
  EXPECT_EQ(data.minutes_per_row, 10.0);
  expect_series(data, "shaped", {2, 1, 0.5}, {0, 0, 0});
  expect_series(data, "flat", {2, 2, 2}, {0.5, 0.5, 0.5});
}

// The European LV test case: 55 loads on 1-minute shapes (one day) as an environment.
TEST(LoadShapesLvCase, LoadsAsAnEnvWith55AgentsAndSteps) {
  const std::string script = test_support::shared_path("feeders/LVTestCase/Master.dss");
  if (script.empty()) GRIDRL_SKIP_DATA_TEST("../shared/feeders/LVTestCase/Master.dss not found");
  problem::ProblemSettings p;
  p.feeder.script_path = script;
  p.loads = parse_load_source("shapes");
  p.config.hours = env::HourSet::kTest;
  p.config.episode_steps = 3;
  const auto data = problem::load_problem_data(p);
  EXPECT_EQ(data->rows, 1440);
  EXPECT_EQ(data->minutes_per_row, 1.0);
  ASSERT_EQ(data->loads.size(), 55u);
  // LOAD1 is kW=1 on load_profile_1.txt (useactual=no after the batchedit): P = mult.
  EXPECT_NEAR(data->find("load1")->p_kw[0], 0.036, 1e-12);
  env::PvEnv env(p.feeder, data, p.config);
  ASSERT_EQ(env.num_agents(), 55);
  env.reset(7);
  EXPECT_EQ((env.hour() / 60) % 5, 4) << "a test row is in a test hour";
  const std::vector<double> zero(2 * 55, 0.0);
  env::StepResult r;
  for (int t = 0; t < 3; ++t) {
    r = env.step(zero.data());
    ASSERT_FALSE(r.powerflow_failed);
    EXPECT_TRUE(std::isfinite(r.reward));
  }
  EXPECT_TRUE(r.done);
}

}  // namespace
}  // namespace gridrl::data
