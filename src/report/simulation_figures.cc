// The figures of gridrl simulate runs (DIR/steps.csv or DIR/<controller>/steps.csv), the
// controllers one above the other on the same time axis (the day of the data):
//   day_voltages  the agents' voltage envelope per step (min and max lines, the 5-95%
//                 band), ANSI Range A shaded and Range B's limits dashed
//   day_taps      every regulator's tap position per step
//   day_pv        the PV power available (the first run's sky) and each controller's delivered
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "control/series_metrics.h"
#include "report/csv_readers.h"
#include "report/report.h"
#include "report/run_settings.h"
#include "report/style.h"

namespace gridrl::report {
namespace {

const char* const kRequired[] = {"time_h",   "v_min_pu", "v_p05_pu", "v_p95_pu",
                                 "v_max_pu", "p_env_kw", "p_kw"};

// The header of a steps.csv, checked for the columns the figures draw.
std::vector<std::string> read_header(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) throw Error(path + ": cannot read its header line");
  std::vector<std::string> cols;
  std::stringstream s(line);
  for (std::string c; std::getline(s, c, ',');) cols.push_back(c);
  const std::set<std::string> have(cols.begin(), cols.end());
  for (const char* c : kRequired) {
    if (!have.count(c)) throw Error(path + ":1: no column '" + c + "' (not a simulate steps.csv?)");
  }
  return cols;
}

std::string label_of(const SimulationRun& r) {
  const std::string c = read_json_string(r.dir + "/summary.json", "controller", r.name);
  return display_name(c.rfind("policy:", 0) == 0 ? r.name : c);
}

// Gnuplot's plot prologue for the steps.csv files: comma-separated, headers by name, the day
// of the data on x.
const char* const kPrologue =
    "set datafile separator comma\n"
    "set datafile missing ''\n"
    "set grid\n"
    "day(t) = t / 24.0 + 1\n";

// Absolute: gnuplot runs in the figures directory.
std::string file_of(const SimulationRun& r) {
  return gp_string(std::filesystem::absolute(r.dir + "/steps.csv").string());
}

Figure voltages(const std::vector<SimulationRun>& runs, const std::string& dir, const Gnuplot& gp) {
  std::ostringstream s;
  s << kPrologue << "set multiplot layout " << runs.size() << ",1\n"
    << "set ylabel 'agent voltage, pu'\n";
  for (size_t i = 0; i < runs.size(); ++i) {
    // Range A always in view, Range B's limits where the voltages come near them.
    const std::string summary = runs[i].dir + "/summary.json";
    const double v_lo = std::min(0.94, read_json_number(summary, "figures/v_min_pu", 1.0) - 0.005);
    const double v_hi = std::max(1.06, read_json_number(summary, "figures/v_max_pu", 1.0) + 0.005);
    s << "set title " << gp_string(label_of(runs[i])) << "\n"
      << "set yrange [" << v_lo << ":" << v_hi << "]\n"
      << "set object 1 rect from graph 0, first " << control::kAnsiRangeA.low_pu
      << " to graph 1, first " << control::kAnsiRangeA.high_pu
      << " fc rgb '#e8f4e8' fs solid 1.0 noborder behind\n"
      << "unset arrow\n";
    int arrow = 2;
    for (double b : {control::kAnsiRangeB.low_pu, control::kAnsiRangeB.high_pu}) {
      if (b <= v_lo || b >= v_hi) continue;
      s << "set arrow " << arrow++ << " from graph 0, first " << b << " to graph 1, first " << b
        << " nohead dt 2 lc rgb '#888888'\n";
    }
    if (i + 1 == runs.size()) s << "set xlabel 'day of the data'\n";
    const std::string color = series_color(i);
    s << "plot " << file_of(runs[i])
      << " using (day(column('time_h'))):'v_p05_pu':'v_p95_pu' with filledcurves fc rgb '" << color
      << "' fs transparent solid 0.3 title '5-95% of agents', \\\n  " << file_of(runs[i])
      << " using (day(column('time_h'))):'v_min_pu' with lines lc rgb '" << color
      << "' title 'min, max', \\\n  " << file_of(runs[i])
      << " using (day(column('time_h'))):'v_max_pu' with lines lc rgb '" << color << "' notitle\n";
  }
  s << "unset multiplot\n";
  return gp.render(dir, "day_voltages", s.str(), gp.width(),
                   std::max(gp.height(), static_cast<int>(260 * runs.size())));
}

bool taps(const std::vector<SimulationRun>& runs, const std::string& dir, const Gnuplot& gp,
          Figure* out) {
  std::vector<std::string> regulators;
  for (const std::string& c : read_header(runs[0].dir + "/steps.csv")) {
    if (c.rfind("tap_", 0) == 0) regulators.push_back(c);
  }
  if (regulators.empty()) return false;
  std::ostringstream s;
  s << kPrologue << "set multiplot layout " << runs.size() << ",1\n"
    << "set ylabel 'tap position'\n";
  for (size_t i = 0; i < runs.size(); ++i) {
    s << "set title " << gp_string(label_of(runs[i])) << "\n";
    if (i + 1 == runs.size()) s << "set xlabel 'day of the data'\n";
    s << "plot ";
    for (size_t k = 0; k < regulators.size(); ++k) {
      s << (k ? ", \\\n  " : "") << file_of(runs[i]) << " using (day(column('time_h'))):'"
        << regulators[k] << "' with steps lc rgb '" << series_color(k) << "' title "
        << gp_string(regulators[k].substr(4));
    }
    s << "\n";
  }
  s << "unset multiplot\n";
  *out = gp.render(dir, "day_taps", s.str(), gp.width(),
                   std::max(gp.height(), static_cast<int>(220 * runs.size())));
  return true;
}

Figure pv(const std::vector<SimulationRun>& runs, const std::string& dir, const Gnuplot& gp) {
  std::ostringstream s;
  s << kPrologue << "set ylabel 'PV power, MW'\nset xlabel 'day of the data'\n"
    << "set title "
    << gp_string("PV available (the sky of the " + label_of(runs[0]) + " run) and delivered")
    << "\n"
    << "plot " << file_of(runs[0])
    << " using (day(column('time_h'))):(column('p_env_kw') / 1000) with lines lw 3 "
       "lc rgb '#bbbbbb' title 'available'";
  for (size_t i = 0; i < runs.size(); ++i) {
    s << ", \\\n  " << file_of(runs[i])
      << " using (day(column('time_h'))):(column('p_kw') / 1000) with lines lc rgb '"
      << series_color(i) << "' title " << gp_string(label_of(runs[i]));
  }
  s << "\n";
  return gp.render(dir, "day_pv", s.str());
}

}  // namespace

std::vector<Figure> plot_simulations(const std::vector<SimulationRun>& runs,
                                     const std::string& figures_dir, const Gnuplot& gp) {
  for (const SimulationRun& r : runs) read_header(r.dir + "/steps.csv");
  std::vector<Figure> out = {voltages(runs, figures_dir, gp)};
  Figure t;
  if (taps(runs, figures_dir, gp, &t)) out.push_back(t);
  out.push_back(pv(runs, figures_dir, gp));
  return out;
}

}  // namespace gridrl::report
