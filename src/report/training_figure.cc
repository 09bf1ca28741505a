// training_curves: mean episode reward per PPO iteration, mean over seeds with the min-max
// spread as a band, on whole-iteration tics; the paper's criterion (reward 0) as a dashed line
// when asked (TrainingFigureOptions).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "common/atomic_file.h"
#include "report/csv_readers.h"
#include "report/report.h"
#include "report/run_settings.h"
#include "report/style.h"

namespace gridrl::report {
namespace {

struct Point {
  double mean = 0, min = 0, max = 0;
  int seeds = 0;
};

struct Curve {
  std::string label;
  RunSettings settings;  // of its first run (policy.json next to metrics.csv)
  int seeds = 0;
  std::map<int, Point> points;  // by iteration
};

// Groups runs by label (keeping first-seen order) and aggregates over their seeds. A seed that
// stopped early simply does not count at later iterations; the .dat file says how many did.
std::vector<Curve> aggregate(const std::vector<TrainingRun>& runs) {
  std::vector<Curve> curves;
  std::map<std::string, std::map<int, std::vector<double>>> values;
  for (const TrainingRun& run : runs) {
    auto it = std::find_if(curves.begin(), curves.end(),
                           [&](const Curve& c) { return c.label == run.label; });
    if (it == curves.end()) {
      const std::string policy =
          (std::filesystem::path(run.metrics_csv).parent_path() / "policy.json").string();
      it = curves.insert(curves.end(), Curve{run.label, settings_from_policy(policy), 0, {}});
    }
    ++it->seeds;
    for (const MetricsRow& m : read_metrics_csv(run.metrics_csv)) {
      values[run.label][m.iteration].push_back(m.mean_episode_reward);
    }
  }
  for (Curve& c : curves) {
    for (const auto& [iteration, v] : values[c.label]) {
      Point p;
      p.min = *std::min_element(v.begin(), v.end());
      p.max = *std::max_element(v.begin(), v.end());
      for (double x : v) p.mean += x / static_cast<double>(v.size());
      p.seeds = static_cast<int>(v.size());
      c.points[iteration] = p;
    }
  }
  return curves;
}

std::string data_file(const std::vector<Curve>& curves) {
  std::ostringstream s;
  s << "# training_curves.dat: one block per label (gnuplot index 0, 1, ...)\n"
    << "# iteration mean_reward min_reward max_reward seeds\n";
  char line[160];
  for (const Curve& c : curves) {
    s << "# label " << c.label << "\n";
    for (const auto& [iteration, p] : c.points) {
      std::snprintf(line, sizeof line, "%d %.8g %.8g %.8g %d\n", iteration, p.mean, p.min, p.max,
                    p.seeds);
      s << line;
    }
    s << "\n\n";
  }
  return s.str();
}

// The step between x tics: whole iterations, 1, 2 or 5 x 10^k, at most 10 steps over the span.
int iteration_tic_step(int first, int last) {
  const int span = std::max(1, last - first);
  for (int scale = 1;; scale *= 10) {
    for (int m : {1, 2, 5}) {
      if (span <= 10 * m * scale) return m * scale;
    }
  }
}

std::string script(const std::vector<Curve>& curves, const TrainingFigureOptions& options) {
  std::vector<RunSettings> all;
  std::set<int> iterations;
  for (const Curve& c : curves) {
    all.push_back(c.settings);
    for (const auto& point : c.points) iterations.insert(point.first);
  }
  const std::string shared = shared_text(all);
  std::ostringstream s;
  s << "set title "
    << gp_string("Training curves: mean episode reward per PPO iteration" +
                 (shared.empty() ? std::string() : "\n" + shared) +
                 "\nline = mean over seeds, band = min–max over seeds")
    << "\nset xlabel 'PPO iteration'\n"
    << "set ylabel 'mean episode reward (sum of step rewards, dimensionless)'\n"
    << (iterations.size() == 1  // one iteration: gnuplot cannot make a range of one point
            ? "set xrange [" + std::to_string(*iterations.begin() - 1) + ":" +
                  std::to_string(*iterations.begin() + 1) + "]\n"
            : std::string());
  // Iterations are whole numbers: gnuplot's own tics would fall between them on short runs.
  if (!iterations.empty()) {
    s << "set xtics " << iteration_tic_step(*iterations.begin(), *iterations.rbegin())
      << "\nset format x '%.0f'\n";
  }
  s << "set grid\nset key bottom right box opaque\nset offsets 0, 0, graph 0.05, graph 0.05\n"
    << "plot \\\n";
  std::vector<std::string> items;
  for (size_t i = 0; i < curves.size(); ++i) {
    const std::string color = series_color(i);
    const Curve& c = curves[i];
    const std::string own = own_text(all, i);
    const std::string title = c.label + " (" + (own.empty() ? "" : own + "; ") +
                              std::to_string(c.seeds) + (c.seeds == 1 ? " seed)" : " seeds)");
    items.push_back("  'training_curves.dat' index " + std::to_string(i) +
                    " using 1:3:4 with filledcurves fc rgb '" + color +
                    "' fs transparent solid 0.2 noborder notitle");
    items.push_back("  '' index " + std::to_string(i) +
                    " using 1:2 with linespoints lw 2 pt 7 ps 0.5 lc rgb '" + color + "' title " +
                    gp_string(title));
  }
  if (options.reward_zero) {
    items.push_back(
        "  0 with lines dt 2 lw 1.5 lc rgb 'black' title 'reward = 0 (the paper''s criterion)'");
  }
  for (size_t i = 0; i < items.size(); ++i) {
    s << items[i] << (i + 1 < items.size() ? ", \\\n" : "\n");
  }
  return s.str();
}

}  // namespace

Figure plot_training_curves(const std::vector<TrainingRun>& runs, const std::string& figures_dir,
                            const Gnuplot& gp, const TrainingFigureOptions& options) {
  const std::vector<Curve> curves = aggregate(runs);
  write_file_atomic(figures_dir + "/training_curves.dat", data_file(curves));
  return gp.render(figures_dir, "training_curves", script(curves, options));
}

}  // namespace gridrl::report
