// voltage_profile (distribution of final bus voltages per controller, with the 1 +- delta
// band) and p_over_penv_histogram (P/p_env per bus for the controllers that curtail).
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "common/atomic_file.h"
#include "report/csv_readers.h"
#include "report/report.h"
#include "report/run_settings.h"
#include "report/style.h"

namespace gridrl::report {
namespace {

constexpr double kDefaultDelta = 0.03;  // the problem's default, when summary.json does not say
constexpr double kCurtailsBelow = 0.999;
// The histogram's range: 0.80..1.00 by 0.01 (what Volt-Watt and a light-handed policy do),
// or the whole 0..1 by 0.02 when more than kWideAbove of some controller's states lie below.
struct HistRange {
  double low, bin;
  int bins;
};
constexpr HistRange kNarrowHist{0.80, 0.01, 20}, kWideHist{0.0, 0.02, 50};
constexpr double kWideAbove = 5.0;  // percent

// More controllers than this: tic labels rotated, the figure wider.
constexpr size_t kManyControllers = 6;

struct Controller {
  std::string name;  // the folder's
  std::string base;  // the controller summary.json records for a baseline, else name
  double delta = kDefaultDelta;
  RunSettings settings;
  std::vector<FinalStateRow> finals;
};

std::vector<RunSettings> settings_of(const std::vector<Controller>& cs) {
  std::vector<RunSettings> out;
  for (const Controller& c : cs) out.push_back(c.settings);
  return out;
}

std::vector<RunSettings> settings_of(const std::vector<const Controller*>& cs) {
  std::vector<RunSettings> out;
  for (const Controller* c : cs) out.push_back(c->settings);
  return out;
}

// "MPPT (none)" and, when the runs differ in settings, this one's ("k 4, δ 0.05").
std::string label(const std::string& name, const std::vector<RunSettings>& all, size_t i) {
  const std::string own = own_text(all, i);
  return display_name(name) + (own.empty() ? "" : " (" + own + ")");
}

// The settings every run shares, as the end of a title line ("" when none is known).
std::string settings_suffix(const std::vector<RunSettings>& all) {
  const std::string shared = shared_text(all);
  return shared.empty() ? "" : "\n" + shared;
}

// The baseline controller summary.json names (none, voltvar, ...), or `fallback` for a policy
// or when there is no summary.
std::string baseline_of(const std::string& summary, const std::string& fallback) {
  const std::string c = read_json_string(summary, "controller", fallback);
  return c.rfind("policy:", 0) == 0 ? fallback : c;
}

std::vector<Controller> load(const std::vector<EvaluationRun>& runs) {
  std::vector<Controller> out;
  for (const EvaluationRun& r : runs) {
    Controller c;
    c.name = r.controller;
    c.delta = read_json_number(r.dir + "/summary.json", "delta", kDefaultDelta);
    c.settings = settings_from_summary(r.dir + "/summary.json");
    c.base = baseline_of(r.dir + "/summary.json", c.name);
    c.finals = read_final_states_csv(r.dir + "/final_states.csv");
    out.push_back(std::move(c));
  }
  return out;
}

// Linear interpolation between order statistics (gnuplot's and numpy's default).
double quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

struct VoltageStats {
  double min, q1, median, q3, max, mean, outside;  // outside: share beyond 1 +- delta
};

VoltageStats voltage_stats(const Controller& c) {
  std::vector<double> v;
  double sum = 0;
  int outside = 0;
  for (const FinalStateRow& f : c.finals) {
    v.push_back(f.v_pu);
    sum += f.v_pu;
    if (std::abs(f.v_pu - 1.0) > c.delta) ++outside;
  }
  std::sort(v.begin(), v.end());
  const double n = static_cast<double>(v.size());
  return {v.front(), quantile(v, 0.25), quantile(v, 0.5), quantile(v, 0.75),
          v.back(),  sum / n,           outside / n};
}

// "750 bus-states each", or the count per controller when they differ.
std::string states_text(const std::vector<Controller>& cs) {
  bool same = true;
  for (const Controller& c : cs) same = same && c.finals.size() == cs[0].finals.size();
  if (same) return std::to_string(cs[0].finals.size()) + " bus-states each";
  std::string text = "bus-states:";
  for (const Controller& c : cs) {
    text += " " + display_name(c.name) + " " + std::to_string(c.finals.size());
  }
  return text;
}

// The controller's label: "MPPT (none)", with the settings that differ between the runs
// ("k 4, δ 0.05"). A baseline named by its folder (experiments/scenarios.sh writes
// none-paper-0.03-2) is named by the controller summary.json records; if two labels would
// then be the same, folder names are used.
std::vector<std::string> labels(const std::vector<Controller>& cs) {
  const std::vector<RunSettings> all = settings_of(cs);
  std::vector<std::string> out;
  for (size_t i = 0; i < cs.size(); ++i) {
    const std::string own = own_text(all, i);
    out.push_back(display_name(cs[i].base) + (own.empty() ? "" : " (" + own + ")"));
  }
  std::set<std::string> seen(out.begin(), out.end());
  if (seen.size() < out.size()) {
    for (size_t i = 0; i < cs.size(); ++i) {
      const std::string own = own_text(all, i);
      out[i] = display_name(cs[i].name) + (own.empty() ? "" : " (" + own + ")");
    }
  }
  return out;
}

// One tic per controller: its label and the share of final voltages outside its band. Tic
// labels are format strings to gnuplot, so the percent sign is written %%.
std::string tic_labels(const std::vector<Controller>& cs, const std::vector<VoltageStats>& st,
                       bool one_line) {
  const std::vector<std::string> names = labels(cs);
  std::ostringstream tics;
  for (size_t i = 0; i < cs.size(); ++i) {
    std::string text = names[i];
    if (!one_line) {
      const size_t paren = text.find(" (");
      if (paren != std::string::npos) text = text.substr(0, paren) + "\n" + text.substr(paren + 1);
    }
    if (!one_line) text += "\n" + fmt("%.1f", 100 * st[i].outside) + "%% outside";
    tics << (i ? ", " : "") << gp_string(text) << " " << i + 1;
  }
  return tics.str();
}

// The distinct deltas of the controllers, ascending, each with its band lines' colour.
std::vector<std::pair<double, std::string>> band_colors(const std::vector<Controller>& cs) {
  std::set<double> deltas;
  for (const Controller& c : cs) deltas.insert(c.delta);
  std::vector<std::pair<double, std::string>> out;
  for (double d : deltas) {
    out.emplace_back(d, out.empty() ? std::string("#cc0000") : series_color(out.size() + 3));
  }
  return out;
}

// The 1 +- delta lines, horizontal (`vertical` false) or vertical, one colour per delta.
std::string band_lines(const std::vector<Controller>& cs, bool vertical) {
  std::ostringstream s;
  for (const auto& [d, color] : band_colors(cs)) {
    if (vertical) {
      for (double v : {1 + d, 1 - d}) {
        s << "set arrow from " << fmt("%.6g", v) << ", graph 0 to " << fmt("%.6g", v)
          << ", graph 1 nohead dt 2 lw 1.5 lc rgb '" << color << "'\n";
      }
    } else {
      s << ", \\\n  " << fmt("%.6g", 1 + d) << " with lines dt 2 lw 1.5 lc rgb '" << color
        << "' title " << gp_string("1 ± δ, δ = " + fmt("%.3g", d)) << ", \\\n  "
        << fmt("%.6g", 1 - d) << " with lines dt 2 lw 1.5 lc rgb '" << color << "' notitle";
    }
  }
  return s.str();
}

// The legend entries of vertical band lines (NaN plots that only draw a key sample).
std::string band_keys(const std::vector<Controller>& cs) {
  std::ostringstream s;
  for (const auto& [d, color] : band_colors(cs)) {
    s << ", \\\n  NaN with lines dt 2 lw 1.5 lc rgb '" << color << "' title "
      << gp_string("1 ± δ, δ = " + fmt("%.3g", d));
  }
  return s.str();
}

// Characters (UTF-8 code points) in the longest one-line tic label.
int label_columns(const std::vector<Controller>& cs) {
  size_t longest = 0;
  for (const std::string& l : labels(cs)) {
    size_t n = 0;
    for (unsigned char c : l) n += (c & 0xC0) != 0x80 ? 1 : 0;
    longest = std::max(longest, n);
  }
  return static_cast<int>(longest);
}

std::string voltage_title(const std::vector<Controller>& cs, const std::string& under) {
  return "set title " +
         gp_string("Bus voltages at the final step of each episode (" + states_text(cs) + ")" +
                   settings_suffix(settings_of(cs)) +
                   "\nbox = quartiles, bar = median, whiskers = min–max, dot = mean\n" + under +
                   ": share of final voltages outside 1 ± δ") +
         "\n";
}

std::string voltage_script(const std::vector<Controller>& cs, const std::vector<VoltageStats>& st) {
  double lo = 1e9, hi = -1e9;
  for (size_t i = 0; i < cs.size(); ++i) {
    lo = std::min({lo, st[i].min, 1.0 - cs[i].delta});
    hi = std::max({hi, st[i].max, 1.0 + cs[i].delta});
  }
  const double pad = 0.08 * (hi - lo);
  std::ostringstream s;
  if (cs.size() > kManyControllers) {
    // Many controllers: one row each, labels readable on the left.
    s << voltage_title(cs, "right") << "set lmargin " << label_columns(cs) + 4
      << "\nset bmargin 7\n"
      << "set xlabel 'bus voltage (pu)'\nset xtics format '%.2f'\n"
      << "set ytics nomirror (" << tic_labels(cs, st, true) << ")\nset yrange [" << cs.size() + 0.6
      << ":0.4]\n"
      << "set xrange [" << fmt("%.4f", lo - pad) << ":" << fmt("%.4f", hi + 3 * pad) << "]\n"
      << "set grid xtics\nset key below horizontal box\n"
      << band_lines(cs, true)
      << "plot 'voltage_profile.dat' using 4:1:2:6 with xerrorbars pt -1 lc rgb '#0072b2' "
         "lw 1.5 notitle, \\\n"
      << "  '' using (($3+$5)/2):1:3:5:($1-0.25):($1+0.25) with boxxyerror fs solid 0.35 "
         "lc rgb '#0072b2' lw 1.5 title 'quartiles, min–max', \\\n"
      << "  '' using 4:($1-0.25):(0):(0.5) with vectors nohead lc rgb 'black' lw 2.5 "
         "title 'median', \\\n"
      << "  '' using 7:1 with points pt 7 ps 0.8 lc rgb '#d55e00' title 'mean', \\\n"
      << "  '' using (" << fmt("%.4f", hi + 0.4 * pad)
      << "):1:(sprintf('%.1f%% outside', 100 * $8)) with labels left notitle" << band_keys(cs)
      << "\n";
    return s.str();
  }
  s << voltage_title(cs, "under each controller")
    << "set ylabel 'bus voltage (pu)'\nset ytics format '%.2f'\n"
    << "set xtics (" << tic_labels(cs, st, false) << ")\nset xrange [0.4:" << cs.size() + 0.6
    << "]\n"
    << "set yrange [" << fmt("%.4f", lo - pad) << ":" << fmt("%.4f", hi + pad) << "]\n"
    << "set grid ytics\nset key below horizontal box\nset bmargin 7\nset boxwidth 0.45\n"
    << "plot 'voltage_profile.dat' using 1:3:2:6:5 with candlesticks whiskerbars 0.5 "
       "fs solid 0.35 lc rgb '#0072b2' lw 1.5 title 'quartiles, min–max', \\\n"
    << "  '' using 1:4:4:4:4 with candlesticks lc rgb 'black' lw 2.5 title 'median', \\\n"
    << "  '' using 1:7 with points pt 7 ps 0.8 lc rgb '#d55e00' title 'mean'"
    << band_lines(cs, false) << "\n";
  return s.str();
}

bool curtails(const Controller& c) {
  return std::any_of(c.finals.begin(), c.finals.end(),
                     [](const FinalStateRow& f) { return f.p_over_penv < kCurtailsBelow; });
}

// Shares (percent) per bin of [low, 1.00]; the last bin includes 1.00 (and rounding above it).
std::vector<double> histogram(const Controller& c, const HistRange& r, double* below_share) {
  std::vector<double> bins(static_cast<size_t>(r.bins), 0.0);
  int below = 0;
  for (const FinalStateRow& f : c.finals) {
    if (f.p_over_penv < r.low) {
      ++below;
      continue;
    }
    const int b = static_cast<int>(std::floor((f.p_over_penv - r.low) / r.bin + 1e-9));
    bins[static_cast<size_t>(std::min(b, r.bins - 1))] += 1;
  }
  const double n = static_cast<double>(c.finals.size());
  for (double& x : bins) x *= 100.0 / n;
  *below_share = 100.0 * below / n;
  return bins;
}

std::string histogram_script(const std::vector<const Controller*>& cs, const HistRange& r,
                             const std::vector<double>& below) {
  const double width = r.bin * 0.85 / static_cast<double>(cs.size());
  std::ostringstream s;
  s << "set title "
    << gp_string(
           "Active power relative to available PV power, per bus, at the "
           "final step" +
           settings_suffix(settings_of(cs)) + "\nbins of " + fmt("%.2f", r.bin) +
           "; share of all final bus-states")
    << "\nset xlabel 'P / p_env (1 = no curtailment)'\n"
    << "set ylabel 'share of final bus-states (%)'\n"
    << "set xrange [" << fmt("%.3f", r.low - r.bin / 2) << ":" << fmt("%.3f", 1 + r.bin / 2)
    << "]\nset xtics " << fmt("%.2f", r.low) << ", " << fmt("%.2f", r.low > 0 ? 0.02 : 0.1)
    << ", 1.00 format '%.2f'\nset yrange [0:*]\n"
    << "set grid ytics\nset key top left box opaque\nset style fill solid 0.7 border -1\n"
    << "set boxwidth " << fmt("%.6f", width) << " absolute\nplot ";
  for (size_t i = 0; i < cs.size(); ++i) {
    const double offset = (static_cast<double>(i) - (cs.size() - 1) / 2.0) * width;
    std::string title = label(cs[i]->base, settings_of(cs), i);
    if (below[i] > 0) {
      title += " (" + fmt("%.1f", below[i]) + "% below " + fmt("%.2f", r.low) + ", not shown)";
    }
    s << (i ? ", \\\n  " : "") << "'p_over_penv_histogram.dat' using ($1+" << fmt("%.6f", offset)
      << "):" << i + 2 << " with boxes lc rgb '" << series_color(i) << "' title "
      << gp_string(title);
  }
  s << "\n";
  return s.str();
}

}  // namespace

Figure plot_voltage_profile(const std::vector<EvaluationRun>& runs, const std::string& figures_dir,
                            const Gnuplot& gp) {
  const std::vector<Controller> cs = load(runs);
  std::vector<VoltageStats> st;
  std::ostringstream d;
  d << "# voltage_profile.dat: final bus voltages (pu) per controller\n"
       "# index min q1 median q3 max mean outside_share delta bus_states controller\n";
  for (size_t i = 0; i < cs.size(); ++i) {
    st.push_back(voltage_stats(cs[i]));
    const VoltageStats& v = st.back();
    d << i + 1 << fmt(" %.6f", v.min) << fmt(" %.6f", v.q1) << fmt(" %.6f", v.median)
      << fmt(" %.6f", v.q3) << fmt(" %.6f", v.max) << fmt(" %.6f", v.mean)
      << fmt(" %.6f", v.outside) << fmt(" %.4g", cs[i].delta) << " " << cs[i].finals.size() << " "
      << cs[i].name << "\n";
  }
  write_file_atomic(figures_dir + "/voltage_profile.dat", d.str());
  // Many controllers: one row each, so the figure grows with them.
  const int height = cs.size() > kManyControllers
                         ? std::max(gp.height(), 34 * static_cast<int>(cs.size()) + 220)
                         : gp.height();
  const int width =
      cs.size() > kManyControllers ? std::max(gp.width(), 8 * label_columns(cs) + 700) : gp.width();
  return gp.render(figures_dir, "voltage_profile", voltage_script(cs, st), width, height);
}

bool plot_p_over_penv_histogram(const std::vector<EvaluationRun>& runs,
                                const std::string& figures_dir, const Gnuplot& gp, Figure* out) {
  const std::vector<Controller> all = load(runs);
  std::vector<const Controller*> cs;
  for (const Controller& c : all) {
    if (curtails(c)) cs.push_back(&c);
  }
  if (cs.empty()) return false;
  std::vector<std::vector<double>> bins;
  std::vector<double> below(cs.size());
  HistRange range = kNarrowHist;
  for (size_t i = 0; i < cs.size(); ++i) {
    histogram(*cs[i], kNarrowHist, &below[i]);
    if (below[i] > kWideAbove) range = kWideHist;
  }
  for (size_t i = 0; i < cs.size(); ++i) bins.push_back(histogram(*cs[i], range, &below[i]));
  std::ostringstream d;
  d << "# p_over_penv_histogram.dat: share (%) of final bus-states per P/p_env bin\n# bin_centre";
  for (const Controller* c : cs) d << " " << c->name;
  d << "\n";
  for (int b = 0; b < range.bins; ++b) {
    d << fmt("%.3f", range.low + (b + 0.5) * range.bin);
    for (const auto& h : bins) d << fmt(" %.4f", h[static_cast<size_t>(b)]);
    d << "\n";
  }
  write_file_atomic(figures_dir + "/p_over_penv_histogram.dat", d.str());
  *out = gp.render(figures_dir, "p_over_penv_histogram", histogram_script(cs, range, below));
  return true;
}

}  // namespace gridrl::report
