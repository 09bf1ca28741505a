// gridrl export: a policy trained briefly leaves gridrl as a C99 header that replays evaluate's
// own steps bit for bit (check.c, compiled here with the system's C compiler), on the built-in
// feeder and on Iowa 240; the check vectors are evaluate's episodes (their last setpoints are
// evaluate's final states); the plain terms say what the law does; a policy without a plain
// form is a clear error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_run.h"
#include "test_support.h"

namespace gridrl::testing {
namespace {

namespace ts = test_support;

bool have_c_compiler() { return std::system("command -v cc >/dev/null 2>&1") == 0; }

// Compiles OUT/check.c against OUT's headers and runs it on OUT/check_vectors.csv.
CliRun compile_and_check(const ScriptDir& d, const std::string& out) {
  const std::string cmd = "cd '" + d.str() + "' && cc -std=c99 -O2 -Wall -o check '" + out +
                          "/check.c' -lm >cc.txt 2>&1 && ./check '" + out +
                          "/check_vectors.csv' >check.txt 2>&1";
  const int raw = std::system(cmd.c_str());
  CliRun r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(d.path("check.txt"));
  r.err = slurp(d.path("cc.txt"));
  return r;
}

// The last row of each (episode, inverter) of check_vectors.csv: the setpoints it ends at.
struct Final {
  double p_over_avail, q_over_s;
};
std::map<std::pair<int, int>, Final> final_setpoints(const std::string& vectors,
                                                     const std::vector<double>& s_kva) {
  std::map<std::pair<int, int>, Final> out;
  const std::vector<std::string> lines = ts::read_lines(vectors);
  for (size_t k = 1; k < lines.size(); ++k) {
    const std::vector<std::string> f = ts::split(lines[k], ',');
    const int e = std::stoi(f[0]), i = std::stoi(f[2]);
    const double p_avail = std::strtod(f[8].c_str(), nullptr);
    const double p = std::strtod(f[13].c_str(), nullptr), q = std::strtod(f[14].c_str(), nullptr);
    out[{e, i}] = {p_avail > 0 ? p / p_avail : 0.0, q / s_kva[static_cast<size_t>(i)]};
  }
  return out;
}

// Trains (ARGS), exports with 2 episodes of check vectors, replays them in C, and holds the
// vectors' last setpoints to evaluate's final states of the same 2 episodes.
void expect_exported_law_replays(const std::string& train_args) {
  ScriptDir d;
  CliRun r = run_cli(
      d, "train " + train_args + " --iterations 2 --steps-per-update 256 " + "--out run --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_cli(d, "export run --out law --check-episodes 2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("check_vectors.csv"), std::string::npos) << r.out;

  const CliRun c = compile_and_check(d, "law");
  EXPECT_EQ(c.status, 0) << c.err << c.out;
  EXPECT_EQ(c.out.rfind("ok: ", 0), 0u) << c.out;

  // The plain terms: one row per inverter, a Q dead band around 1 pu, positive gains.
  const std::vector<std::string> rows = ts::read_lines(d.path("law/inverters.csv"));
  ASSERT_GT(rows.size(), 1u);
  std::vector<double> s_kva;
  std::map<std::string, int> agent_of_load;
  for (size_t k = 1; k < rows.size(); ++k) {
    const std::vector<std::string> f = ts::split(rows[k], ',');
    ASSERT_EQ(f.size(), 16u) << rows[k];
    agent_of_load[f[1]] = std::stoi(f[0]);
    s_kva.push_back(std::stod(f[5]));
    EXPECT_LT(std::stod(f[7]), 1.0) << rows[k];  // q_deadband_low_pu
    EXPECT_GT(std::stod(f[8]), 1.0) << rows[k];  // q_deadband_high_pu
    EXPECT_GT(std::stod(f[9]), 0.0) << rows[k];
    EXPECT_GT(std::stod(f[10]), 0.0) << rows[k];
  }
  const nlohmann::json law = nlohmann::json::parse(slurp(d.path("law/law.json")));
  ASSERT_EQ(law["inverters"].size(), s_kva.size());
  for (size_t i = 0; i < s_kva.size(); ++i) {  // to every digit (the CSV rounds to 6)
    s_kva[i] = law["inverters"][i]["s_kva"].get<double>();
  }

  // The vectors are evaluate's episodes: where they end is evaluate's final state.
  r = run_cli(d, "-q evaluate --controller policy:run --episodes 2 --out eval");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::map<std::pair<int, int>, Final> ends =
      final_setpoints(d.path("law/check_vectors.csv"), s_kva);
  const std::vector<std::string> finals = ts::read_lines(d.path("eval/final_states.csv"));
  ASSERT_EQ(finals.size(), 1 + 2 * s_kva.size());
  for (size_t k = 1; k < finals.size(); ++k) {
    const std::vector<std::string> f = ts::split(finals[k], ',');
    const int e = std::stoi(f[0]);
    ASSERT_TRUE(agent_of_load.count(f[1])) << finals[k];
    const int i = agent_of_load.at(f[1]);
    ASSERT_TRUE(ends.count({e, i})) << finals[k];
    // final_states.csv rounds to 6 decimals.
    EXPECT_NEAR(ends.at({e, i}).p_over_avail, std::stod(f[3]), 5e-7) << finals[k];
    EXPECT_NEAR(ends.at({e, i}).q_over_s, std::stod(f[4]), 5e-7) << finals[k];
  }
}

TEST(CliExport, TheCHeaderReplaysEvaluatesStepsBitForBitOnTheBuiltinFeeder) {
  if (!have_c_compiler()) GTEST_SKIP() << "no C compiler (cc) on PATH";
  expect_exported_law_replays("--agents 12");
}

TEST(CliExport, TheCHeaderReplaysEvaluatesStepsBitForBitOnIowa) {
  if (!have_c_compiler()) GTEST_SKIP() << "no C compiler (cc) on PATH";
  GRIDRL_SHARED_PATH_OR_SKIP(model, "data/iowa240/opendss/Master.dss");
  GRIDRL_SHARED_PATH_OR_SKIP(loads, "data/iowa240/loads/csv/load_index.csv");
  expect_exported_law_replays("--model '" + model + "' --loads '" + loads + "' --scenario solar");
}

TEST(CliExport, APolicyWithoutAPlainFormAndAMissingPolicyAreClearErrors) {
  ScriptDir d;
  CliRun r = run_cli(d,
                     "train --policy decentralized --agents 4 --iterations 1 "
                     "--steps-per-update 256 --out mlp --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_cli(d, "export mlp --out law");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_NE(r.err.find("dead-band"), std::string::npos) << r.err;
  r = run_cli(d, "export nowhere --out law");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_NE(r.err.find("nowhere"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace gridrl::testing
