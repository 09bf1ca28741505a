// `gridrl report DIR`: finds what the other commands wrote under DIR and draws the figures
// into DIR/figures (see docs/report.md for the directory conventions).
#pragma once

#include <string>
#include <vector>

#include "report/gnuplot.h"

namespace gridrl::report {

// A training run: DIR/metrics.csv (label = DIR's name), DIR/<label>/metrics.csv or
// DIR/<label>/<seed>/metrics.csv.
struct TrainingRun {
  std::string label, seed, metrics_csv;
};
std::vector<TrainingRun> find_training_runs(const std::string& dir);

// An evaluation: DIR/final_states.csv (controller = DIR's name) or
// DIR/<controller>/final_states.csv, with summary.json next to it when present.
struct EvaluationRun {
  std::string controller, dir;
};
// In the paper's order (none, voltvar, voltvar-integral, ...), then by name.
std::vector<EvaluationRun> find_evaluations(const std::string& dir);

// A gridrl simulate run: DIR/steps.csv (name = DIR's name) or DIR/<controller>/steps.csv,
// with summary.json next to it when present.
struct SimulationRun {
  std::string name, dir;
};
// In the paper's order (none, voltvar, voltvar-integral, ...), then by name.
std::vector<SimulationRun> find_simulations(const std::string& dir);
// day_voltages, day_taps (when the feeder has regulators) and day_pv, the runs one above the
// other. Throws Error naming a steps.csv without the columns they draw.
std::vector<Figure> plot_simulations(const std::vector<SimulationRun>& runs,
                                     const std::string& figures_dir, const Gnuplot& gp);

// What the training figure draws besides its curves.
struct TrainingFigureOptions {
  // The paper's criterion, mean episode reward 0, as a dashed line. Off unless asked: under
  // other settings (mu, delta, k, the reward) 0 marks nothing in particular, and a line far
  // from the curves only squeezes them.
  bool reward_zero = false;
};

// Each draws one figure into `figures_dir` and returns it.
Figure plot_training_curves(const std::vector<TrainingRun>& runs, const std::string& figures_dir,
                            const Gnuplot& gp, const TrainingFigureOptions& options = {});
Figure plot_voltage_profile(const std::vector<EvaluationRun>& runs, const std::string& figures_dir,
                            const Gnuplot& gp);
// Only controllers that curtail (some final P/p_env below 0.999) are drawn; returns false and
// draws nothing when none does.
bool plot_p_over_penv_histogram(const std::vector<EvaluationRun>& runs,
                                const std::string& figures_dir, const Gnuplot& gp, Figure* out);

// The joint-vs-Q study (DIR/sensitivity.csv): sensitivity_violations and
// sensitivity_curtailment, one bar per controller per case.
std::vector<Figure> plot_sensitivity(const std::string& csv, const std::string& figures_dir,
                                     const Gnuplot& gp);

struct ReportSummary {
  std::vector<Figure> figures;
  std::vector<std::string> notes;  // what was skipped and why
};

// Draws every figure DIR's contents allow into OUT/figures (created). A DIR holding
// sensitivity.csv is the joint-vs-Q study: its figures only (its case folders' training runs
// are reported one by one). Throws Error when DIR holds nothing to report.
ReportSummary report_directory(const std::string& dir, const std::string& out, const Gnuplot& gp,
                               const TrainingFigureOptions& training = {});

}  // namespace gridrl::report
