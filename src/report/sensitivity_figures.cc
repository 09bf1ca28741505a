// A study's sensitivity.csv (the joint-vs-Q and learning studies) as figures: per case (scenario,
// delta, k), the share of bus-steps outside 1 +- delta and the curtailed share of available energy,
// one bar per controller. Two figures, not one multiplot, because each figure is replotted to SVG.
#include <algorithm>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "report/csv_readers.h"
#include "report/report.h"
#include "report/run_settings.h"
#include "report/style.h"

namespace gridrl::report {
namespace {

struct Table {
  std::vector<std::string> cases, controllers;  // in the order they first appear
  std::string feeder;  // ", on iowa240/Master.dss" when every row names the same, else ""
  // value[case][controller], NaN where the CSV has no such row.
  std::vector<std::vector<double>> violation, curtailment, gap;
  bool has_gap = false;  // some row has an optimality gap (a study run with gridrl compare)
};

constexpr double kGapCeilingPercent = 150;

size_t index_of(std::vector<std::string>* names, const std::string& name) {
  for (size_t i = 0; i < names->size(); ++i) {
    if ((*names)[i] == name) return i;
  }
  names->push_back(name);
  return names->size() - 1;
}

std::string case_label(const SensitivityRow& r) {
  return r.scenario + " d=" + r.delta + " k=" + r.k +
         (r.inverter_ratio.empty() ? "" : " R=" + r.inverter_ratio);
}

Table tabulate(const std::vector<SensitivityRow>& rows) {
  Table t;
  for (const SensitivityRow& r : rows) {
    index_of(&t.cases, case_label(r));
    index_of(&t.controllers, r.controller);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  bool same_model = !rows.empty() && !rows[0].model.empty();
  for (const SensitivityRow& r : rows) same_model = same_model && r.model == rows[0].model;
  if (same_model) t.feeder = ", on " + feeder_text(rows[0].model);
  t.violation.assign(t.cases.size(), std::vector<double>(t.controllers.size(), nan));
  t.curtailment = t.violation;
  t.gap = t.violation;
  for (const SensitivityRow& r : rows) {
    const size_t c = index_of(&t.cases, case_label(r));
    const size_t m = index_of(&t.controllers, r.controller);
    t.violation[c][m] = 100 * r.violation_fraction;
    t.curtailment[c][m] = 100 * r.curtailment_fraction;
    // Gaps beyond 150% (a rule far worse than MPPT) are drawn at 150 so the rest stay legible.
    t.gap[c][m] = std::min(100 * r.optimality_gap, kGapCeilingPercent);
    t.has_gap = t.has_gap || r.optimality_gap == r.optimality_gap;
  }
  return t;
}

std::string data_file(const Table& t, const std::vector<std::vector<double>>& values,
                      const std::string& what) {
  std::ostringstream d;
  d << "# " << what << " (%) per case (rows) and controller (columns)\n# case";
  for (const std::string& c : t.controllers) d << " " << c;
  d << "\n";
  for (size_t c = 0; c < t.cases.size(); ++c) {
    d << '"' << t.cases[c] << '"';
    for (double v : values[c]) d << (v == v ? fmt(" %.4f", v) : std::string(" NaN"));
    d << "\n";
  }
  return d.str();
}

std::string bars_script(const Table& t, const std::string& dat, const std::string& title,
                        const std::string& ylabel) {
  std::ostringstream s;
  s << "set title " << gp_string(title) << "\nset ylabel " << gp_string(ylabel) << "\n"
    << "set style data histograms\nset style histogram clustered gap 1\n"
    << "set style fill solid 0.8 border -1\nset boxwidth 0.9\nset yrange [0:*]\n"
    << "set xtics rotate by 30 right scale 0\nset grid ytics\nset key below horizontal box\n"
    << "set bmargin 9\nplot ";
  for (size_t m = 0; m < t.controllers.size(); ++m) {
    s << (m ? ", \\\n  " : "") << "'" << dat << "' using " << m + 2 << (m ? "" : ":xtic(1)")
      << " lc rgb '" << series_color(m) << "' title " << gp_string(display_name(t.controllers[m]));
  }
  s << "\n";
  return s.str();
}

}  // namespace

std::vector<Figure> plot_sensitivity(const std::string& csv, const std::string& figures_dir,
                                     const Gnuplot& gp) {
  const Table t = tabulate(read_sensitivity_csv(csv));
  write_file_atomic(figures_dir + "/sensitivity_violations.dat",
                    data_file(t, t.violation, "bus-steps outside 1 +- delta"));
  write_file_atomic(figures_dir + "/sensitivity_curtailment.dat",
                    data_file(t, t.curtailment, "curtailed share of available PV energy"));
  // The joint-vs-Q study names its runs joint and q_only; other studies (the learning study)
  // compare other controllers, and their titles say only what the bars are.
  bool joint_vs_q = false;
  for (const std::string& c : t.controllers)
    joint_vs_q = joint_vs_q || c == "joint" || c == "q_only";
  const std::string study = joint_vs_q ? "Does joint P/Q pay? " : "";
  const std::string legend =
      joint_vs_q ? "\n(scenario, d = delta, k = PV scale; joint = learned joint P/Q, q_only = "
                   "learned Q only)"
                 : "\n(scenario, d = delta, k = PV scale; same test episodes for every controller)";
  std::vector<Figure> figures;
  if (t.has_gap) {
    write_file_atomic(figures_dir + "/sensitivity_gap.dat",
                      data_file(t, t.gap, "optimality gap (R_oracle - R) / (R_oracle - R_MPPT)"));
    figures.push_back(
        gp.render(figures_dir, "sensitivity_gap",
                  bars_script(t, "sensitivity_gap.dat",
                              "How far from the optimum" + t.feeder +
                                  "\n(0 = the oracle, 100% = MPPT; bars above 150% drawn at 150%)",
                              "optimality gap (%)")));
  }
  std::vector<Figure> bars = {
      gp.render(figures_dir, "sensitivity_violations",
                bars_script(t, "sensitivity_violations.dat",
                            study + "Voltage violations per case" + t.feeder + legend,
                            "bus-steps outside 1 ± delta (%)")),
      gp.render(figures_dir, "sensitivity_curtailment",
                bars_script(t, "sensitivity_curtailment.dat",
                            study + "Curtailment per case" + t.feeder + legend,
                            "curtailed share of available PV energy (%)"))};
  figures.insert(figures.end(), bars.begin(), bars.end());
  return figures;
}

}  // namespace gridrl::report
