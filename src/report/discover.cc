// Finding runs under a report directory, and drawing all figures they allow.
#include <algorithm>
#include <filesystem>

#include "common/error.h"
#include "report/report.h"

namespace gridrl::report {
namespace fs = std::filesystem;
namespace {

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

// Subdirectories sorted by name, so figures do not depend on the file system's order.
std::vector<fs::path> subdirectories(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    if (e.is_directory(ec) && e.path().filename() != "figures") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string name_of(const fs::path& dir) {
  const fs::path clean = dir.lexically_normal();
  std::string name = (clean.has_filename() ? clean : clean.parent_path()).filename().string();
  if (name.empty() || name == ".")
    name = fs::absolute(clean).lexically_normal().filename().string();
  return name.empty() ? "run" : name;
}

// The paper's controllers first, in the order its figures show them; a folder named after one
// with a suffix (none-paper-0.03-2, as experiments/scenarios.sh writes) ranks with it.
int controller_rank(const std::string& name) {
  static const char* const kOrder[] = {"none", "voltvar", "voltvar-integral", "voltwatt",
                                       "voltvar-voltwatt"};
  int best = 5;
  size_t best_length = 0;
  for (int i = 0; i < 5; ++i) {
    const std::string c = kOrder[i];
    const bool exact = name == c;
    const bool prefix =
        name.size() > c.size() && name.compare(0, c.size(), c) == 0 && name[c.size()] == '-';
    if ((exact || prefix) && c.size() > best_length) {
      best = i;
      best_length = c.size();
    }
  }
  return best;
}

}  // namespace

std::vector<TrainingRun> find_training_runs(const std::string& dir) {
  std::vector<TrainingRun> runs;
  if (is_file(fs::path(dir) / "metrics.csv")) {
    runs.push_back({name_of(dir), "", (fs::path(dir) / "metrics.csv").string()});
    return runs;
  }
  for (const fs::path& label : subdirectories(dir)) {
    if (is_file(label / "metrics.csv")) {
      runs.push_back({label.filename().string(), "", (label / "metrics.csv").string()});
      continue;
    }
    for (const fs::path& seed : subdirectories(label)) {
      if (is_file(seed / "metrics.csv")) {
        runs.push_back(
            {label.filename().string(), seed.filename().string(), (seed / "metrics.csv").string()});
      }
    }
  }
  return runs;
}

std::vector<EvaluationRun> find_evaluations(const std::string& dir) {
  std::vector<EvaluationRun> runs;
  if (is_file(fs::path(dir) / "final_states.csv")) {
    runs.push_back({name_of(dir), dir});
    return runs;
  }
  for (const fs::path& c : subdirectories(dir)) {
    if (is_file(c / "final_states.csv")) runs.push_back({c.filename().string(), c.string()});
  }
  std::stable_sort(runs.begin(), runs.end(), [](const EvaluationRun& a, const EvaluationRun& b) {
    return controller_rank(a.controller) < controller_rank(b.controller);
  });
  return runs;
}

std::vector<SimulationRun> find_simulations(const std::string& dir) {
  std::vector<SimulationRun> runs;
  if (is_file(fs::path(dir) / "steps.csv")) {
    runs.push_back({name_of(dir), dir});
    return runs;
  }
  for (const fs::path& c : subdirectories(dir)) {
    if (is_file(c / "steps.csv")) runs.push_back({c.filename().string(), c.string()});
  }
  std::stable_sort(runs.begin(), runs.end(), [](const SimulationRun& a, const SimulationRun& b) {
    return controller_rank(a.name) < controller_rank(b.name);
  });
  return runs;
}

ReportSummary report_directory(const std::string& dir, const std::string& out, const Gnuplot& gp,
                               const TrainingFigureOptions& training_options) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error("report: no such directory: " + dir);
  const std::string figures = (fs::path(out) / "figures").string();
  const std::string sensitivity = (fs::path(dir) / "sensitivity.csv").string();
  if (fs::is_regular_file(sensitivity, ec)) {
    fs::create_directories(figures);
    ReportSummary summary;
    summary.figures = plot_sensitivity(sensitivity, figures, gp);
    summary.notes.push_back(
        "a joint-vs-Q study: training runs of its cases are not drawn here "
        "(gridrl report DIR/<case>/joint)");
    return summary;
  }
  const std::vector<TrainingRun> training = find_training_runs(dir);
  const std::vector<EvaluationRun> evaluations = find_evaluations(dir);
  const std::vector<SimulationRun> simulations = find_simulations(dir);
  if (training.empty() && evaluations.empty() && simulations.empty()) {
    throw Error(dir +
                ": nothing to report: expected metrics.csv, <label>/<seed>/metrics.csv, "
                "final_states.csv, <controller>/final_states.csv, steps.csv or "
                "<controller>/steps.csv (see docs/report.md)");
  }
  fs::create_directories(figures);
  ReportSummary summary;
  if (!simulations.empty()) {
    for (const Figure& f : plot_simulations(simulations, figures, gp)) {
      summary.figures.push_back(f);
    }
  }
  if (!training.empty()) {
    summary.figures.push_back(plot_training_curves(training, figures, gp, training_options));
  }
  if (!evaluations.empty()) {
    summary.figures.push_back(plot_voltage_profile(evaluations, figures, gp));
    Figure hist;
    if (plot_p_over_penv_histogram(evaluations, figures, gp, &hist)) {
      summary.figures.push_back(hist);
    } else {
      summary.notes.push_back(
          "p_over_penv_histogram not drawn: no controller curtails "
          "(every final P/p_env is 1)");
    }
  }
  return summary;
}

}  // namespace gridrl::report
