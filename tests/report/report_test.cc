// The report's CSV readers (good and bad input, errors naming file and line) and, when gnuplot
// is installed, that a report on small synthetic CSVs writes non-empty PNG and SVG files.
#include "report/report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/error.h"
#include "report/csv_readers.h"
#include "report/feeder_map.h"
#include "report/run_settings.h"
#include "test_support.h"

namespace gridrl::report {
namespace {

namespace fs = std::filesystem;

// A fresh directory per test under the system temp dir.
std::string scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("gridrl_report_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string write(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << text;
  return path;
}

using test_support::error_of;

const char* const kMetricsHeader =
    "iteration,env_steps,mean_episode_reward,violation_fraction,mean_p_over_penv,mean_q_over_s,"
    "policy_loss,value_loss,approx_kl,clip_fraction,steps_per_s,wall_s\n";

std::string metrics_text(double offset) {
  std::string text = kMetricsHeader;
  for (int i = 1; i <= 8; ++i) {
    const double reward = -4.0 / i + offset;
    text += std::to_string(i) + "," + std::to_string(2048 * i) + "," + std::to_string(reward) +
            ",0.1,0.98,0.01,0.1,0.2,0.01,0.1,5000," + std::to_string(i) + "\n";
  }
  return text;
}

std::string finals_text(double v0, double p_low) {
  std::string text = "episode,load,v_pu,p_over_penv,q_over_s\n";
  for (int e = 0; e < 3; ++e) {
    for (int b = 0; b < 20; ++b) {
      const double v = v0 + 0.002 * b;
      const double p = b < 4 ? p_low + 0.02 * b : 1.0;
      text += std::to_string(e) + ",load_" + std::to_string(b) + "," + std::to_string(v) + "," +
              std::to_string(p) + ",-0.1\n";
    }
  }
  return text;
}

TEST(ReportCsv, ReadsMetrics) {
  const std::string path = write(scratch("metrics") + "/metrics.csv", metrics_text(0));
  const std::vector<MetricsRow> rows = read_metrics_csv(path);
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_EQ(rows[0].iteration, 1);
  EXPECT_NEAR(rows[0].mean_episode_reward, -4.0, 1e-6);
  EXPECT_NEAR(rows[7].mean_p_over_penv, 0.98, 1e-12);
}

TEST(ReportCsv, MetricsMinimalColumnsInAnyOrder) {
  const std::string path =
      write(scratch("metrics_min") + "/metrics.csv", "mean_episode_reward,iteration\n-1.5,3\n");
  const std::vector<MetricsRow> rows = read_metrics_csv(path);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].iteration, 3);
  EXPECT_TRUE(std::isnan(rows[0].violation_fraction));
}

TEST(ReportCsv, MetricsErrorsNameFileAndLine) {
  const std::string dir = scratch("metrics_bad");
  const std::string missing = write(dir + "/a.csv", "iteration,reward\n1,2\n");
  EXPECT_NE(error_of([&] {
              read_metrics_csv(missing);
            }).find(missing + ":1: missing column 'mean_episode_reward'"),
            std::string::npos);
  const std::string bad_number =
      write(dir + "/b.csv", "iteration,mean_episode_reward\n1,-2\n2,oops\n");
  const std::string e = error_of([&] { read_metrics_csv(bad_number); });
  EXPECT_NE(e.find(bad_number + ":3:"), std::string::npos) << e;
  EXPECT_NE(e.find("oops"), std::string::npos) << e;
  const std::string ragged = write(dir + "/c.csv", "iteration,mean_episode_reward\n1,-2,7\n");
  EXPECT_NE(error_of([&] { read_metrics_csv(ragged); }).find(ragged + ":2:"), std::string::npos);
  const std::string fractional = write(dir + "/d.csv", "iteration,mean_episode_reward\n1.5,-2\n");
  EXPECT_NE(error_of([&] { read_metrics_csv(fractional); }).find(fractional + ":2:"),
            std::string::npos);
  const std::string empty = write(dir + "/e.csv", "iteration,mean_episode_reward\n");
  EXPECT_NE(error_of([&] { read_metrics_csv(empty); }).find("no data rows"), std::string::npos);
  EXPECT_NE(error_of([&] { read_metrics_csv(dir + "/absent.csv"); }).find(dir + "/absent.csv"),
            std::string::npos);
}

TEST(ReportCsv, ReadsFinalStates) {
  const std::string path = write(scratch("finals") + "/final_states.csv", finals_text(1.0, 0.85));
  const std::vector<FinalStateRow> rows = read_final_states_csv(path);
  ASSERT_EQ(rows.size(), 60u);
  EXPECT_EQ(rows[1].load, "load_1");
  EXPECT_NEAR(rows[1].v_pu, 1.002, 1e-9);
  EXPECT_NEAR(rows[0].p_over_penv, 0.85, 1e-9);
  EXPECT_EQ(rows[59].episode, 2);
}

TEST(ReportCsv, FinalStatesErrorsNameFileAndLine) {
  const std::string dir = scratch("finals_bad");
  const std::string no_v = write(dir + "/a.csv", "episode,load,p_over_penv,q_over_s\n0,x,1,0\n");
  EXPECT_NE(error_of([&] { read_final_states_csv(no_v); }).find(no_v + ":1: missing column 'v_pu'"),
            std::string::npos);
  const std::string empty_v =
      write(dir + "/b.csv", "episode,load,v_pu,p_over_penv,q_over_s\n0,x,1.01,1,0\n1,y,,1,0\n");
  EXPECT_NE(error_of([&] { read_final_states_csv(empty_v); }).find(empty_v + ":3:"),
            std::string::npos);
}

TEST(ReportJson, DeltaFromSummaryOrFallback) {
  const std::string dir = scratch("json");
  EXPECT_EQ(read_json_number(dir + "/summary.json", "delta", 0.03), 0.03);
  write(dir + "/summary.json", R"({"controller": "voltvar", "delta": 0.05})");
  EXPECT_EQ(read_json_number(dir + "/summary.json", "delta", 0.03), 0.05);
  EXPECT_EQ(read_json_number(dir + "/summary.json", "mu", 7), 7);
  write(dir + "/bad.json", R"({"delta": )");
  EXPECT_NE(error_of([&] { read_json_number(dir + "/bad.json", "delta", 0); }).find("bad.json"),
            std::string::npos);
  write(dir + "/str.json", R"({"delta": "x"})");
  EXPECT_NE(error_of([&] {
              read_json_number(dir + "/str.json", "delta", 0);
            }).find("'delta' is not a number"),
            std::string::npos);
}

TEST(ReportDiscovery, FindsStudiesAndComparisons) {
  const std::string dir = scratch("discover");
  write(dir + "/decentralized/seed1/metrics.csv", metrics_text(0));
  write(dir + "/decentralized/seed2/metrics.csv", metrics_text(1));
  write(dir + "/centralized/seed1/metrics.csv", metrics_text(-1));
  write(dir + "/policy/final_states.csv", finals_text(1.0, 0.85));
  write(dir + "/none/final_states.csv", finals_text(1.02, 1.0));
  const std::vector<TrainingRun> runs = find_training_runs(dir);
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].label, "centralized");
  EXPECT_EQ(runs[2].seed, "seed2");
  const std::vector<EvaluationRun> evals = find_evaluations(dir);
  ASSERT_EQ(evals.size(), 2u);
  EXPECT_EQ(evals[0].controller, "none");  // the paper's order, not the alphabet's
  EXPECT_TRUE(find_training_runs(scratch("nothing")).empty());
}

TEST(ReportGnuplot, MissingProgramSaysHowToInstall) {
  GnuplotOptions o;
  o.program = "gridrl-no-such-gnuplot";
  EXPECT_NE(error_of([&] { Gnuplot g(o); }).find("gnuplot not found: apt-get install gnuplot-nox"),
            std::string::npos);
}

bool non_empty(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec) && fs::file_size(path, ec) > 0;
}

TEST(ReportFigures, SyntheticStudyAndComparisonGiveImages) {
  std::string program;
  if (!find_program("gnuplot", &program)) GTEST_SKIP() << "gnuplot not installed; figures skipped";
  const std::string dir = scratch("figures");
  write(dir + "/decentralized/seed1/metrics.csv", metrics_text(0));
  write(dir + "/decentralized/seed2/metrics.csv", metrics_text(0.5));
  write(dir + "/centralized/seed1/metrics.csv", metrics_text(-1));
  write(dir + "/none/final_states.csv", finals_text(1.02, 1.0));
  write(dir + "/policy/final_states.csv", finals_text(0.99, 0.75));
  write(dir + "/policy/summary.json", R"({"delta": 0.03})");
  const Gnuplot gp;
  const std::string empty = scratch("figures_empty");
  EXPECT_NE(error_of([&] { report_directory(empty, empty, gp); }).find("nothing to report"),
            std::string::npos);
  const ReportSummary s = report_directory(dir, dir, gp);
  ASSERT_EQ(s.figures.size(), 3u);
  for (const Figure& f : s.figures) {
    EXPECT_TRUE(non_empty(f.png)) << f.png;
    EXPECT_TRUE(non_empty(f.svg)) << f.svg;
    EXPECT_TRUE(non_empty(f.script)) << f.script;
  }
  EXPECT_TRUE(non_empty(dir + "/figures/training_curves.dat"));
  // 15% of the policy's states below 0.80 (0.75, 0.77, 0.79): the histogram widens to 0..1 by
  // 0.02 (50 bins, 2 header lines); 5% in the bin of 0.75, 80% at full power.
  std::ifstream hist(dir + "/figures/p_over_penv_histogram.dat");
  std::vector<std::string> lines;
  for (std::string line; std::getline(hist, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 52u);
  EXPECT_EQ(lines[2 + 37].rfind("0.750 5.0000", 0), 0u) << lines[2 + 37];
  EXPECT_EQ(lines[2 + 49].rfind("0.990 80.0000", 0), 0u) << lines[2 + 49];
}

TEST(ReportFigures, SensitivityStudyGivesTwoBarCharts) {
  std::string program;
  if (!find_program("gnuplot", &program)) GTEST_SKIP() << "gnuplot not installed; figures skipped";
  const std::string dir = scratch("sensitivity");
  write(dir + "/sensitivity.csv",
        "scenario,delta,k,controller,mean_episode_reward,violation_fraction,"
        "final_violation_fraction,v_max_pu,mean_p_over_penv,curtailment_fraction,"
        "mean_q_over_s,model\n"
        "paper,0.03,2,none,1.0,0.09,0.09,1.04,1,0,0,d/iowa240/Master.dss\n"
        "paper,0.03,2,joint,0.9,0.001,0.002,1.03,0.7,0.3,-0.1,d/iowa240/Master.dss\n"
        "solar,0.05,4,none,-3,0.19,0.19,1.09,1,0,0,d/iowa240/Master.dss\n");
  write(dir + "/paper-d0.03-k2/joint/metrics.csv", metrics_text(0));  // not drawn here
  const ReportSummary s = report_directory(dir, dir, Gnuplot());
  ASSERT_EQ(s.figures.size(), 2u);
  for (const Figure& f : s.figures) EXPECT_TRUE(non_empty(f.png)) << f.png;
  std::ifstream dat(dir + "/figures/sensitivity_curtailment.dat");
  std::vector<std::string> lines;
  for (std::string line; std::getline(dat, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);  // 2 header lines, 2 cases; solar has no joint row
  EXPECT_EQ(lines[2], "\"paper d=0.03 k=2\" 0.0000 30.0000");
  EXPECT_EQ(lines[3], "\"solar d=0.05 k=4\" 0.0000 NaN");
  const std::string gp = read_text(dir + "/figures/sensitivity_violations.gp");
  EXPECT_NE(gp.find("violations per case, on iowa240/Master.dss"), std::string::npos) << gp;
  EXPECT_NE(gp.find("title \"MPPT (none)\""), std::string::npos) << gp;
  write(dir + "/sensitivity.csv", "scenario,delta\npaper,0.03\n");
  EXPECT_NE(error_of([&] { report_directory(dir, dir, Gnuplot()); }).find("missing column 'k'"),
            std::string::npos);
}

TEST(ReportFigures, FeederMapOfSmallScript) {
  std::string program;
  if (!find_program("gnuplot", &program)) GTEST_SKIP() << "gnuplot not installed; map skipped";
  const std::string dir = scratch("map");
  write(dir + "/coords.csv", "bus,x,y\nsrc,0,0\nb1,100,0\nb2,100,50\n");
  write(dir + "/feeder.dss",
        "Clear\nNew Circuit.tiny basekv=12.47 bus1=src pu=1.0\n"
        "New Line.l1 bus1=src bus2=b1 length=1 units=mi\n"
        "New Line.l2 bus1=b1 bus2=b2 length=0.5 units=mi\n"
        "New Load.ld bus1=b2 kV=12.47 kW=800 kvar=200\n"
        "Set VoltageBases=[12.47]\nCalcVoltageBases\nBusCoords coords.csv\nSolve\n");
  session::Session session;
  session.run_file(dir + "/feeder.dss");
  const FeederMap map = feeder_map(session);
  EXPECT_EQ(map.source_bus, "src");  // the substation is marked
  ASSERT_EQ(map.buses.size(), 3u);
  EXPECT_EQ(map.segments.size(), 2u);
  ASSERT_EQ(map.buses[0].name, "b1");               // sorted by name
  EXPECT_GT(map.buses[0].v_pu, map.buses[1].v_pu);  // the loaded end b2 sags below b1
  fs::create_directories(dir + "/figures");
  const Figure f = plot_feeder_map(map, MapStyle{}, dir + "/figures", Gnuplot{});
  EXPECT_TRUE(non_empty(f.png));
  EXPECT_TRUE(non_empty(f.svg));
  EXPECT_NE(read_text(f.script).find("substation (src)"), std::string::npos);
  EXPECT_NE(read_text(f.script).find("operating point: the script's snapshot solve"),
            std::string::npos);
  EXPECT_EQ(read_text(dir + "/figures/feeder_map_source.dat").find("0 0 src"),
            read_text(dir + "/figures/feeder_map_source.dat").find('\n') + 1);
}

TEST(ReportSettings, TitlesAndLabelsNameWhatRunsShareAndWhatDiffers) {
  EXPECT_EQ(feeder_text(""), "built-in feeder");
  EXPECT_EQ(feeder_text("builtin"), "built-in feeder");
  EXPECT_EQ(feeder_text("../shared/data/iowa240/opendss/Master.dss"), "iowa240/Master.dss");
  EXPECT_EQ(display_name("none"), "MPPT (none)");
  EXPECT_EQ(display_name("voltvar"), "voltvar");
  const std::string dir = scratch("settings");
  const std::vector<RunSettings> runs = {
      settings_from_summary(write(dir + "/a.json", R"({"controller": "none", "model": "",
          "pv_scale": 2.0, "delta": 0.03, "scenario": "paper", "q_only": false})")),
      settings_from_summary(write(dir + "/b.json", R"({"controller": "policy:x", "model": "",
          "pv_scale": 4.0, "delta": 0.03, "scenario": "paper", "q_only": true})")),
      settings_from_summary(dir + "/missing.json")};
  EXPECT_EQ(runs[0].mode, "");  // a baseline has no learning mode
  EXPECT_EQ(runs[1].mode, "Q only");
  EXPECT_EQ(shared_text({runs[0], runs[1]}), "built-in feeder, δ 0.03, paper scenario");
  EXPECT_EQ(own_text({runs[0], runs[1]}, 0), "k 2");
  EXPECT_EQ(own_text({runs[0], runs[1]}, 1), "k 4, Q only");
  EXPECT_EQ(shared_text({runs[2]}), "");
  const RunSettings trained = settings_from_policy(
      write(dir + "/policy.json",
            R"({"problem": {"model": "x/ieee13/IEEE13.dss", "pv_scale": 6, "delta": 0.05,
          "scenario": "solar", "q_only": false}})"));
  EXPECT_EQ(shared_text({trained}), "ieee13/IEEE13.dss, k 6, δ 0.05, solar scenario, joint P/Q");
  write(dir + "/bad.json", "{");
  EXPECT_NE(error_of([&] { settings_from_summary(dir + "/bad.json"); }).find("bad.json"),
            std::string::npos);
}

TEST(ReportFigures, ManyControllersGetOneRowEachAndTheirSettings) {
  std::string program;
  if (!find_program("gnuplot", &program)) GTEST_SKIP() << "gnuplot not installed; figures skipped";
  const std::string dir = scratch("many");
  for (int k = 1; k <= 8; ++k) {
    const std::string c = dir + "/none-paper-" + std::to_string(k);
    write(c + "/final_states.csv", finals_text(1.0 + 0.005 * k, 1.0));
    write(c + "/summary.json",
          R"({"controller": "none", "model": "", "delta": 0.03, "pv_scale": )" + std::to_string(k) +
              R"(, "scenario": "paper"})");
  }
  write(dir + "/voltvar/final_states.csv", finals_text(1.0, 1.0));
  write(dir + "/voltvar/summary.json", R"({"controller": "voltvar", "model": "", "delta": 0.03,
      "pv_scale": 2, "scenario": "paper"})");
  const ReportSummary s = report_directory(dir, dir, Gnuplot());
  ASSERT_EQ(s.figures.size(), 1u);
  const std::string gp = read_text(s.figures[0].script);
  // Rows (controllers on the y axis), MPPT named as such with its k, the shared settings in
  // the title, the voltvar folder ranked after the none-* folders.
  EXPECT_NE(gp.find("set yrange [9.6:0.4]"), std::string::npos) << gp;
  EXPECT_NE(gp.find("\"MPPT (none) (k 3)\" 3"), std::string::npos) << gp;
  EXPECT_NE(gp.find("\"voltvar (k 2)\" 9"), std::string::npos) << gp;
  EXPECT_NE(gp.find("built-in feeder, δ 0.03, paper scenario"), std::string::npos) << gp;
  EXPECT_TRUE(non_empty(s.figures[0].png));
}

TEST(ReportFigures, TrainingCurvesHaveWholeIterationTicsAndTheZeroLineOnlyWhenAsked) {
  std::string program;
  if (!find_program("gnuplot", &program)) GTEST_SKIP() << "gnuplot not installed; figures skipped";
  const std::string dir = scratch("training_tics");
  write(dir + "/short/metrics.csv", metrics_text(0));  // iterations 1..8
  const Figure plain = plot_training_curves(find_training_runs(dir), dir, Gnuplot());
  std::string gp = read_text(plain.script);
  EXPECT_NE(gp.find("set xtics 1\n"), std::string::npos) << gp;
  EXPECT_EQ(gp.find("reward = 0"), std::string::npos) << gp;
  EXPECT_TRUE(non_empty(plain.png));

  TrainingFigureOptions zero;
  zero.reward_zero = true;
  gp = read_text(plot_training_curves(find_training_runs(dir), dir, Gnuplot(), zero).script);
  EXPECT_NE(gp.find("0 with lines dt 2 lw 1.5 lc rgb 'black' title 'reward = 0"), std::string::npos)
      << gp;

  // 1 to 200: tics every 20 iterations (at most ten steps of 1, 2 or 5 x 10^k).
  const std::string longer = scratch("training_tics_long");
  write(longer + "/metrics.csv", "mean_episode_reward,iteration\n-2,1\n-1,200\n");
  gp = read_text(plot_training_curves(find_training_runs(longer), longer, Gnuplot()).script);
  EXPECT_NE(gp.find("set xtics 20\n"), std::string::npos) << gp;
}

}  // namespace
}  // namespace gridrl::report
