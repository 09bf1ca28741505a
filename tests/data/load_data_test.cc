#include "data/load_data.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "data/csv_table.h"
#include "data/q_synthesis.h"
#include "test_support.h"

namespace gridrl::data {
namespace {
namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class LoadDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("gridrl_load_data_" + std::to_string(unique_stamp()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) const {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path.string();
  }

  // The message of the gridrl::Error that reading `index` throws ("" if none).
  std::string error_of(const std::string& index, const LoadDataOptions& options = {}) const {
    try {
      read_load_index(index, options);
    } catch (const Error& error) {
      return error.what();
    }
    return "";
  }

  fs::path dir_;

 private:
  static long long unique_stamp() {
    // Distinguishes concurrent test processes (ctest -j) without POSIX headers.
    return static_cast<long long>(std::chrono::steady_clock::now().time_since_epoch().count());
  }
};

const char* const kP =
    "hour,time_ending,Bus1,Bus2,Bus3\n"
    "1,t1,1.5,0.0,2.0\n"
    "2,t2,2.5,0.0,4.0\n"
    "3,t3,3.5,0.0,8.0\n";
const char* const kQ =
    "hour,Bus1,Bus2,Bus3\n"
    "1,0.5,0.0,1.0\n"
    "2,-0.25,0.0,1.5\n"
    "3,0.75,0.0,2.0\n";

const double kRatioMin = std::tan(std::acos(0.99));
const double kRatioMax = std::tan(std::acos(0.90));

TEST_F(LoadDataTest, ReadsPAndQByHeaderName) {
  write("p.csv", kP);
  write("q.csv", kQ);
  // Columns in another order and an extra column, which is ignored.
  const std::string index = write("index.csv",
                                  "column,note,Q_file,load,P_file,has_data\n"
                                  "Bus3,x,q.csv,Load_3,p.csv,yes\n"
                                  "Bus1,y,q.csv,LOAD_1,p.csv,yes\n");
  const LoadData data = read_load_index(index);
  EXPECT_EQ(data.rows, 3);
  EXPECT_EQ(data.source, index);
  ASSERT_EQ(data.loads.size(), 2u);
  EXPECT_EQ(data.loads[0].load_name, "load_3");
  EXPECT_EQ(data.loads[1].load_name, "load_1");
  EXPECT_EQ(data.loads[0].p_kw, (std::vector<double>{2.0, 4.0, 8.0}));
  EXPECT_EQ(data.loads[0].q_kvar, (std::vector<double>{1.0, 1.5, 2.0}));
  EXPECT_EQ(data.loads[1].q_kvar, (std::vector<double>{0.5, -0.25, 0.75}));
  EXPECT_FALSE(data.loads[0].q_synthesized);
  EXPECT_EQ(data.loads[0].q_synthesized_hours, 0);
  EXPECT_DOUBLE_EQ(data.loads[0].peak_p_kw(), 8.0);
  ASSERT_NE(data.find("Load_1"), nullptr);
  EXPECT_EQ(data.find("load_1"), &data.loads[1]);
  EXPECT_EQ(data.find("load_2"), nullptr);
}

TEST_F(LoadDataTest, ReadsEachFileOnceWhateverThePathSpelling) {
  write("p.csv", kP);
  write("q.csv", kQ);
  fs::create_directories(dir_ / "sub");
  const std::string index = write("index.csv",
                                  "load,P_file,column,Q_file\n"
                                  "load_1,p.csv,Bus1,q.csv\n"
                                  "load_2,./p.csv,Bus2,sub/../q.csv\n"
                                  "load_3," +
                                      (dir_ / "p.csv").string() + ",Bus3,q.csv\n");
  const LoadData data = read_load_index(index);
  ASSERT_EQ(data.files_read.size(), 2u);
  EXPECT_EQ(fs::path(data.files_read[0]).filename(), "p.csv");
  EXPECT_EQ(fs::path(data.files_read[1]).filename(), "q.csv");
  EXPECT_EQ(data.loads[2].p_kw[2], 8.0);
}

TEST_F(LoadDataTest, ToleratesCrlfBomBlankLinesAndSpaces) {
  write("p.csv", "\xEF\xBB\xBFhour , Bus1\r\n1, 1e-1\r\n\r\n2,+2\r\n");
  const std::string index = write("index.csv", "load,P_file,column\r\nl1,p.csv,bus1\r\n");
  const LoadData data = read_load_index(index);
  EXPECT_EQ(data.loads[0].p_kw, (std::vector<double>{0.1, 2.0}));
}

TEST_F(LoadDataTest, SynthesizesMissingQByIsuRuleDeterministically) {
  std::ostringstream p;
  p << "hour,BusA,BusB\n";
  for (int h = 1; h <= 500; ++h) p << h << ',' << (1.0 + h % 7) << ',' << (1.0 + h % 7) << '\n';
  write("p.csv", p.str());
  // BusA: no Q_file at all; BusB: the ISU index's "MISSING(...)" marker.
  const std::string index = write("index.csv",
                                  "load,P_file,column,Q_file\n"
                                  "a,p.csv,BusA,\n"
                                  "b,p.csv,BusB,MISSING(not recovered)\n");
  const LoadData first = read_load_index(index);
  const LoadData again = read_load_index(index);
  LoadDataOptions other_seed;
  other_seed.q_seed = 2018;
  const LoadData reseeded = read_load_index(index, other_seed);

  for (std::size_t i = 0; i < 2; ++i) {
    const LoadSeries& s = first.loads[i];
    EXPECT_TRUE(s.q_synthesized);
    EXPECT_EQ(s.q_synthesized_hours, 500);
    EXPECT_EQ(s.q_kvar, again.loads[i].q_kvar) << "same seed, same values";
    EXPECT_NE(s.q_kvar, reseeded.loads[i].q_kvar) << "different seed, different values";
    for (int h = 0; h < 500; ++h) {
      const double ratio = s.q_kvar[h] / s.p_kw[h];
      EXPECT_GE(ratio, kRatioMin - 1e-12) << s.load_name << " hour " << h;
      EXPECT_LE(ratio, kRatioMax + 1e-12) << s.load_name << " hour " << h;
    }
  }
  // Same P, different names: independent power factor streams.
  EXPECT_NE(first.loads[0].q_kvar, first.loads[1].q_kvar);
  EXPECT_EQ(first.synthesized_loads(), 2);
  EXPECT_EQ(first.synthesized_hours(), 1000);
}

TEST_F(LoadDataTest, PowerFactorsAreUniformOverTheWholeRange) {
  const std::vector<double> pf = synthesized_power_factors(2017, "load_1003", 20000, 0.9, 0.99);
  double lo = 1, hi = 0, sum = 0;
  for (double x : pf) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
    sum += x;
  }
  EXPECT_GE(lo, 0.9);
  EXPECT_LT(hi, 0.99);
  EXPECT_LT(lo, 0.9005);
  EXPECT_GT(hi, 0.9895);
  EXPECT_NEAR(sum / pf.size(), 0.945, 0.001);
  // The stream depends only on the seed and the name (ignoring case), never on the platform.
  EXPECT_EQ(pf, synthesized_power_factors(2017, "LOAD_1003", 20000, 0.9, 0.99));
  EXPECT_EQ(stable_name_hash(""), 0xCBF29CE484222325ULL);
  EXPECT_EQ(stable_name_hash("a"), 0xAF63DC4C8601EC8CULL);  // FNV-1a test vector
  EXPECT_DOUBLE_EQ(q_per_p(0.9), std::tan(std::acos(0.9)));
}

TEST_F(LoadDataTest, PartialQFileKeepsGivenHoursAndSynthesizesTheRest) {
  write("p.csv", "hour,Bus1,Bus2\n1,1,1\n2,2,2\n3,3,3\n4,4,4\n5,5,5\n");
  // Like FeederC_Q_kvar_PARTIAL.csv: a text column, only some hours, and one empty cell.
  write("q.csv", "hour,source,Bus1\n1,Load.dss,0.1\n3,other,\n4,other,0.4\n");
  const std::string index = write("index.csv",
                                  "load,P_file,column,Q_file\n"
                                  "l1,p.csv,Bus1,q.csv\n"
                                  "l2,p.csv,Bus2,q.csv\n");  // q.csv has no Bus2
  const LoadData data = read_load_index(index);
  const LoadSeries& l1 = data.loads[0];
  EXPECT_TRUE(l1.q_synthesized);
  EXPECT_EQ(l1.q_synthesized_hours, 3);  // hours 2, 3 (empty cell) and 5
  EXPECT_EQ(l1.q_kvar[0], 0.1);
  EXPECT_EQ(l1.q_kvar[3], 0.4);
  for (int h : {1, 2, 4}) {
    EXPECT_GE(l1.q_kvar[h] / l1.p_kw[h], kRatioMin - 1e-12);
    EXPECT_LE(l1.q_kvar[h] / l1.p_kw[h], kRatioMax + 1e-12);
  }
  EXPECT_EQ(data.loads[1].q_synthesized_hours, 5);
  // A synthesized hour does not depend on which other hours the file provides.
  const std::vector<double> pf = synthesized_power_factors(2017, "l1", 5, 0.9, 0.99);
  EXPECT_DOUBLE_EQ(l1.q_kvar[4], 5 * q_per_p(pf[4]));
}

TEST_F(LoadDataTest, LoadWithoutDataIsKeptWithZeroSeries) {
  write("p.csv", kP);
  const std::string index = write("index.csv",
                                  "load,P_file,column,has_data\n"
                                  "empty,p.csv,NoSuchColumn,no\n"
                                  "l1,p.csv,Bus1,yes\n");
  const LoadData data = read_load_index(index);
  ASSERT_EQ(data.loads.size(), 2u);
  EXPECT_EQ(data.loads[0].p_kw, std::vector<double>(3, 0.0));
  EXPECT_EQ(data.loads[0].q_kvar, std::vector<double>(3, 0.0));
  EXPECT_FALSE(data.loads[0].q_synthesized);
  EXPECT_EQ(data.loads[0].peak_p_kw(), 0.0);
}

// ---- errors: each names the file, the line and the column ----

TEST_F(LoadDataTest, ErrorMissingIndex) {
  EXPECT_NE(error_of((dir_ / "nope.csv").string()).find("nope.csv: load index not found"),
            std::string::npos);
}

TEST_F(LoadDataTest, ErrorMissingIndexColumn) {
  const std::string index = write("index.csv", "load,column\nl1,Bus1\n");
  EXPECT_EQ(error_of(index), index +
                                 ":1: load index has no column 'P_file' (needs load, P_file, "
                                 "column; optional Q_file, has_data)");
}

TEST_F(LoadDataTest, ErrorMissingPFile) {
  const std::string index =
      write("index.csv", "load,P_file,column\nl1,p.csv,Bus1\nl2,x.csv,Bus1\n");
  write("p.csv", kP);
  const std::string message = error_of(index);
  EXPECT_EQ(message.rfind(index + ":3: column 'P_file': file 'x.csv' of load 'l2' not found", 0),
            0u)
      << message;
}

TEST_F(LoadDataTest, ErrorMissingQFile) {
  write("p.csv", kP);
  const std::string index = write("index.csv", "load,P_file,column,Q_file\nl1,p.csv,Bus1,q.csv\n");
  const std::string message = error_of(index);
  EXPECT_EQ(message.rfind(index + ":2: column 'Q_file': file 'q.csv' of load 'l1' not found", 0),
            0u)
      << message;
}

TEST_F(LoadDataTest, ErrorMissingColumnInPFile) {
  const std::string p = write("p.csv", kP);
  const std::string index = write("index.csv", "load,P_file,column\nl1,p.csv,Bus9\n");
  EXPECT_EQ(error_of(index), p + ":1: no column 'Bus9' for load 'l1' (listed at " + index + ":2)");
}

TEST_F(LoadDataTest, ErrorMissingHourColumn) {
  const std::string p = write("p.csv", "h,Bus1\n1,1\n");
  const std::string index = write("index.csv", "load,P_file,column\nl1,p.csv,Bus1\n");
  EXPECT_EQ(error_of(index), p + ":1: no 'hour' column in the header");
}

TEST_F(LoadDataTest, ErrorNonNumericCell) {
  const std::string p = write("p.csv", "hour,Bus1\n1,1\n2,abc\n");
  const std::string index = write("index.csv", "load,P_file,column\nl1,p.csv,Bus1\n");
  EXPECT_EQ(error_of(index), p + ":3: column 'Bus1': 'abc' is not a number");
}

TEST_F(LoadDataTest, ErrorNaNCell) {
  const std::string p = write("p.csv", "hour,Bus1\n1,1\n2,2\n3,NaN\n");
  const std::string index = write("index.csv", "load,P_file,column\nl1,p.csv,Bus1\n");
  EXPECT_EQ(error_of(index), p + ":4: column 'Bus1': 'NaN' is not a finite number");
}

TEST_F(LoadDataTest, ErrorNaNInQFile) {
  write("p.csv", kP);
  const std::string q = write("q.csv", "hour,Bus1\n1,nan\n");
  const std::string index = write("index.csv", "load,P_file,column,Q_file\nl1,p.csv,Bus1,q.csv\n");
  EXPECT_EQ(error_of(index), q + ":2: column 'Bus1': 'nan' is not a finite number");
}

TEST_F(LoadDataTest, ErrorEmptyPCell) {
  const std::string p = write("p.csv", "hour,Bus1,Bus2\n1,1,\n");
  const std::string index = write("index.csv", "load,P_file,column\nl1,p.csv,Bus2\n");
  EXPECT_EQ(error_of(index), p + ":2: column 'Bus2': empty cell");
}

TEST_F(LoadDataTest, ErrorNegativeKw) {
  const std::string p = write("p.csv", "hour,Bus1\n1,1\n2,-0.5\n");
  const std::string index = write("index.csv", "load,P_file,column\nl1,p.csv,Bus1\n");
  EXPECT_EQ(error_of(index), p + ":3: column 'Bus1': '-0.5' kW is negative (load P must be >= 0)");
}

TEST_F(LoadDataTest, ErrorHoursOutOfOrder) {
  const std::string p = write("p.csv", "hour,Bus1\n1,1\n3,1\n");
  const std::string index = write("index.csv", "load,P_file,column\nl1,p.csv,Bus1\n");
  EXPECT_EQ(error_of(index), p + ":3: column 'hour': expected hour 2, found 3 (P files must list "
                                 "hours 1..N in order)");
}

TEST_F(LoadDataTest, ErrorPFilesOfDifferentLength) {
  write("p.csv", kP);
  const std::string p2 = write("p2.csv", "hour,Bus1\n1,1\n2,1\n");
  const std::string index =
      write("index.csv", "load,P_file,column\nl1,p.csv,Bus1\nl2,p2.csv,Bus1\n");
  const std::string message = error_of(index);
  EXPECT_EQ(message.rfind(p2 + ":3: ends after hour 2, but ", 0), 0u) << message;
  EXPECT_NE(message.find("p.csv has 3 hours"), std::string::npos) << message;
}

TEST_F(LoadDataTest, ErrorQHoursBeyondP) {
  write("p.csv", kP);
  const std::string q = write("q.csv", "hour,Bus1\n2,1\n4,1\n");
  const std::string index = write("index.csv", "load,P_file,column,Q_file\nl1,p.csv,Bus1,q.csv\n");
  EXPECT_EQ(error_of(index),
            q + ":3: column 'hour': hour 4 is out of order or beyond the P files' 3 hours");
}

TEST_F(LoadDataTest, ErrorLoadListedTwice) {
  write("p.csv", kP);
  const std::string index = write(
      "index.csv", "load,P_file,column\nLoad_1,p.csv,Bus1\nl2,p.csv,Bus2\nload_1,p.csv,Bus3\n");
  EXPECT_EQ(error_of(index),
            index + ":4: column 'load': 'load_1' is listed twice (first at line 2)");
}

TEST_F(LoadDataTest, ErrorRaggedRow) {
  const std::string p = write("p.csv", "hour,Bus1\n1,1\n2,1,7\n");
  const std::string index = write("index.csv", "load,P_file,column\nl1,p.csv,Bus1\n");
  EXPECT_EQ(error_of(index), p + ":3: row has 3 fields, the header has 2");
}

TEST_F(LoadDataTest, ErrorBadHasData) {
  write("p.csv", kP);
  const std::string index =
      write("index.csv", "load,P_file,column,has_data\nl1,p.csv,Bus1,maybe\n");
  EXPECT_EQ(error_of(index), index + ":2: column 'has_data': 'maybe' is not yes or no");
}

TEST_F(LoadDataTest, ErrorBadPowerFactorRange) {
  write("p.csv", kP);
  const std::string index = write("index.csv", "load,P_file,column\nl1,p.csv,Bus1\n");
  LoadDataOptions options;
  options.pf_min = 0.99;
  options.pf_max = 0.9;
  EXPECT_NE(error_of(index, options).find("must satisfy 0 < pf_min <= pf_max <= 1"),
            std::string::npos);
}

TEST(CsvTable, RejectsQuotedFieldsAndDuplicateHeaders) {
  EXPECT_THROW(CsvTable::parse("x.csv", "a,b\n\"1,2\",3\n"), Error);
  try {
    CsvTable::parse("x.csv", "hour,Bus1,BUS1\n");
    FAIL();
  } catch (const Error& error) {
    EXPECT_STREQ(error.what(), "x.csv:1: duplicate column 'BUS1' in header");
  }
}

TEST(LoadDataBuiltin, WrapsBuiltinProfiles) {
  std::vector<feeders::BuiltinLoadProfile> profiles(2);
  profiles[0] = {"Load_001", {1, 2, 3}, {0.1, 0.2, 0.3}};
  profiles[1] = {"load_002", {4, 5, 6}, {0.4, 0.5, 0.6}};
  const LoadData data = from_builtin_profiles(profiles);
  EXPECT_EQ(data.rows, 3);
  EXPECT_EQ(data.loads[0].load_name, "load_001");
  EXPECT_EQ(data.loads[1].q_kvar, profiles[1].q_kvar);
  EXPECT_DOUBLE_EQ(data.find("LOAD_002")->peak_p_kw(), 6.0);
  EXPECT_FALSE(data.loads[0].q_synthesized);
  profiles[1].q_kvar.pop_back();
  EXPECT_THROW(from_builtin_profiles(profiles), Error);
  EXPECT_THROW(from_builtin_profiles({}), Error);
}

TEST(LoadDataBuiltin, MatchesTheBuiltinFeeder) {
  feeders::BuiltinFeederOptions options;
  options.profile_days = 2;
  const feeders::BuiltinFeeder feeder = feeders::make_builtin_feeder(options);
  const LoadData data = from_builtin_profiles(feeder.profiles);
  ASSERT_EQ(data.loads.size(), feeder.profiles.size());
  EXPECT_EQ(data.rows, 48);
  for (const LoadSeries& s : data.loads) EXPECT_GT(s.peak_p_kw(), 0.0);
}

// ---- the real ISU 240-node data, when present ----

TEST(LoadDataIowa, ReadsTheIsuYear) {
  GRIDRL_SHARED_PATH_OR_SKIP(iowa_index, "data/iowa240/loads/csv/load_index.csv");
  const auto start = std::chrono::steady_clock::now();
  const LoadData data = read_load_index(iowa_index);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "[ iowa240 ] read %zu loads x %d h from %zu files in %.3f s; Q synthesized for "
      "%d loads, %lld load-hours\n",
      data.loads.size(), data.rows, data.files_read.size(), seconds, data.synthesized_loads(),
      data.synthesized_hours());
  // The time is printed, not asserted: a timed unit test fails on a busy machine (it did, 6.5 s
  // under the sanitizers with two builds beside it); speed is measured in benchmarks.
  RecordProperty("read_seconds", std::to_string(seconds));

  EXPECT_EQ(data.loads.size(), 194u);
  EXPECT_EQ(data.rows, 8760);
  EXPECT_EQ(data.files_read.size(), 5u);  // A, B, C P files and A, B Q files, once each
  int feeder_c = 0;
  for (const LoadSeries& s : data.loads) {
    ASSERT_EQ(s.p_kw.size(), 8760u);
    ASSERT_EQ(s.q_kvar.size(), 8760u);
    const bool in_c = s.load_name.rfind("load_3", 0) == 0;
    if (in_c && s.load_name != "load_3139") {
      ++feeder_c;
      EXPECT_TRUE(s.q_synthesized) << s.load_name;
      EXPECT_EQ(s.q_synthesized_hours, 8760) << s.load_name;
    } else {
      EXPECT_FALSE(s.q_synthesized) << s.load_name;
    }
  }
  EXPECT_EQ(feeder_c, 134);
  const LoadSeries* load_1003 = data.find("Load_1003");
  ASSERT_NE(load_1003, nullptr);
  EXPECT_NEAR(load_1003->p_kw[0], 15.29, 1e-9);          // kW= in its Load.dss
  EXPECT_NEAR(load_1003->q_kvar[0], 3.832035216, 1e-9);  // FeederA_Q_kvar.csv hour 1
  const LoadSeries* load_3139 = data.find("load_3139");
  ASSERT_NE(load_3139, nullptr);
  EXPECT_EQ(load_3139->peak_p_kw(), 0.0);
  for (double q : load_3139->q_kvar) ASSERT_EQ(q, 0.0);
}

// With an index (written to a temp dir, pointing at the shared files) that gives feeder C the
// partial Q file, the known hours (1 and 1512..1535) come from it and the rest are synthesized.
TEST(LoadDataIowa, UsesThePartialFeederCQ) {
  GRIDRL_SHARED_PATH_OR_SKIP(iowa_index, "data/iowa240/loads/csv/load_index.csv");
  const fs::path csv_dir = fs::path(iowa_index).parent_path();
  std::ifstream in(iowa_index);
  std::ostringstream out;
  std::string line;
  std::getline(in, line);
  out << "load,P_file,column,Q_file,has_data\n";
  while (std::getline(in, line)) {
    // Only feeder C loads with data: load, feeder, ..., P_file(13), column(14), ..., has_data(18).
    std::vector<std::string> f;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) f.push_back(cell);
    ASSERT_EQ(f.size(), 19u);
    if (f[1] != "C" || f[18] != "yes") continue;
    out << f[0] << ',' << (csv_dir / f[13]).string() << ',' << f[14] << ','
        << (csv_dir / "FeederC_Q_kvar_PARTIAL.csv").string() << ",yes\n";
  }
  const fs::path index = fs::temp_directory_path() / ("gridrl_load_data_iowa_partial_index_" +
                                                      std::to_string(::getpid()) + ".csv");
  std::ofstream(index) << out.str();
  const LoadData data = read_load_index(index.string());
  fs::remove(index);
  ASSERT_EQ(data.loads.size(), 134u);
  for (const LoadSeries& s : data.loads) {
    EXPECT_EQ(s.q_synthesized_hours, 8760 - 25) << s.load_name;
  }
  const LoadSeries* load_3002 = data.find("load_3002");
  ASSERT_NE(load_3002, nullptr);
  EXPECT_NEAR(load_3002->q_kvar[0], 7.13018289, 1e-9);  // hour 1, from Load.dss
  EXPECT_NEAR(load_3002->q_kvar[1511], 0.6348, 1e-9);   // hour 1512
}

}  // namespace
}  // namespace gridrl::data

namespace gridrl::data {
namespace {

TEST(LoadIndexGroups, FeederColumnBecomesTheGroup) {
  GRIDRL_SHARED_PATH_OR_SKIP(index, "data/iowa240/loads/csv/load_index.csv");
  const LoadData data = read_load_index(index);
  ASSERT_NE(data.find("Load_1003"), nullptr);
  EXPECT_EQ(data.find("Load_1003")->group, "a");
  EXPECT_EQ(data.find("load_2002")->group, "b");
}

}  // namespace
}  // namespace gridrl::data
