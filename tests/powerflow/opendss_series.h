// Every node's voltage, every tap and every capacitor state at every step of a time-series
// run, gridrl against OpenDSS itself: tests/opendss/timeseries_reference.py runs the script
// through dss-python step by step; compare_with_opendss runs it through gridrl's Session and
// reports the largest difference and every mismatch (as test failures). Used by the time-mode
// tests; a Comparison with steps = -1 means OpenDSS is not available (the caller skips).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "../test_support.h"
#include "powerflow/control_devices.h"
#include "session/session.h"

namespace gridrl::powerflow::opendss_series {

namespace ts = test_support;
using session::Session;

struct Series {
  std::vector<std::string> names;         // columns after step,hour,sec
  std::vector<std::vector<double>> rows;  // hour, sec, then the columns
};

inline Series read_series(const std::string& path) {
  Series s;
  const std::vector<std::string> lines = ts::read_lines(path);
  if (lines.empty()) return s;
  std::vector<std::string> head = ts::split(lines[0], ',');
  s.names.assign(head.begin() + 1, head.end());
  if (!s.names.empty() && s.names.back().empty()) s.names.pop_back();  // "step," (no columns)
  for (size_t i = 1; i < lines.size(); ++i) {
    if (ts::trim(lines[i]).empty()) continue;
    std::vector<double> row;
    const std::vector<std::string> cells = ts::split(lines[i], ',');
    for (size_t k = 1; k < cells.size(); ++k) {
      if (!cells[k].empty()) row.push_back(ts::parse_double(cells[k], path));
    }
    s.rows.push_back(row);
  }
  return s;
}

inline std::string quote(const std::string& s) { return "'" + s + "'"; }

// Runs tests/opendss/timeseries_reference.py; "" on success, else why the test must skip
// (exit status 3: no dss-python) or fail.
inline std::string run_opendss(const std::string& script, const std::vector<std::string>& cmds,
                               int steps, const std::string& out, const std::string& taps,
                               const std::string& caps, bool* skip) {
  std::string command =
      std::string(GRIDRL_OPENDSS_PYTHON) + " " +
      quote(std::string(GRIDRL_SOURCE_DIR) + "/tests/opendss/timeseries_reference.py") + " " +
      quote(script) + " --steps " + std::to_string(steps) + " --out " + quote(out) + " --taps " +
      quote(taps) + " --caps " + quote(caps);
  for (const std::string& c : cmds) command += " -c " + quote(c);
  const std::string err = out + ".err";
  const int rc = std::system((command + " 2>" + quote(err)).c_str());
  const std::vector<std::string> lines = ts::read_lines(err);
  std::string why;
  for (const std::string& l : lines) why += l + " ";
  *skip = WIFEXITED(rc) && WEXITSTATUS(rc) == 3;
  if (rc == 0) return "";
  return why.empty() ? "timeseries_reference.py failed (status " + std::to_string(rc) + ")" : why;
}

struct Comparison {
  double max_dv_pu = 0;
  std::string worst;
  int tap_mismatches = 0;
  int capacitor_mismatches = 0;
  int tap_changes = 0;  // taps OpenDSS moved over the run (so a case shows it tests some)
  int switchings = 0;   // capacitor steps OpenDSS switched over the run
  int steps = 0;
};

// gridrl on the same script and commands; every node of every step against OpenDSS's row.
inline Comparison compare_with_opendss(const std::string& script,
                                       const std::vector<std::string>& cmds, int steps) {
  Comparison c;
  // Named by process: ctest runs the comparisons of several tests at once.
  const std::string stem = ::testing::TempDir() + "/gridrl_ts_" + std::to_string(::getpid());
  const std::string out = stem + "_ref.csv", taps_out = stem + "_taps.csv",
                    caps_out = stem + "_caps.csv";
  bool skip = false;
  const std::string why = run_opendss(script, cmds, steps, out, taps_out, caps_out, &skip);
  if (skip) {
    c.steps = -1;
    c.worst = why;
    return c;
  }
  if (!why.empty()) {
    ADD_FAILURE() << why;
    return c;
  }
  const Series ref = read_series(out);
  const Series ref_taps = read_series(taps_out);
  const Series ref_caps = read_series(caps_out);
  for (size_t row = 1; row < ref_taps.rows.size(); ++row) {
    for (size_t k = 0; k < ref_taps.rows[row].size(); ++k) {
      c.tap_changes +=
          static_cast<int>(std::fabs(ref_taps.rows[row][k] - ref_taps.rows[row - 1][k]));
    }
  }
  for (size_t row = 1; row < ref_caps.rows.size(); ++row) {
    for (size_t k = 0; k < ref_caps.rows[row].size(); ++k) {
      c.switchings +=
          static_cast<int>(std::fabs(ref_caps.rows[row][k] - ref_caps.rows[row - 1][k]));
    }
  }
  Session s;
  s.run_file(script);
  for (const std::string& cmd : cmds) s.interpreter().run_command(cmd, SourceLocation{"test", 0});
  s.interpreter().run_command("Set number=" + std::to_string(steps), SourceLocation{"test", 0});
  s.on_step = [&](const TimeStep& step, PowerFlow& pf) {
    const size_t row = static_cast<size_t>(c.steps++);
    if (row >= ref.rows.size()) return;
    const std::vector<double>& r = ref.rows[row];
    EXPECT_EQ(step.time.hour, static_cast<int>(r[0])) << "step " << row + 1;
    EXPECT_NEAR(step.time.sec, r[1], 1e-6) << "step " << row + 1;
    const auto index = ts::node_index(pf.network());
    for (size_t k = 2; k < ref.names.size(); ++k) {
      const auto it = index.find(ts::lower(ref.names[k]));
      if (it == index.end()) {
        ADD_FAILURE() << "OpenDSS node " << ref.names[k] << " missing in gridrl";
        continue;
      }
      const double dv = std::fabs(pf.vmag_pu(it->second) - r[k]);
      if (dv > c.max_dv_pu) {
        c.max_dv_pu = dv;
        c.worst = ref.names[k] + " at step " + std::to_string(row + 1);
      }
    }
    const model::Circuit& circuit = pf.circuit();
    for (size_t k = 0; k < ref_taps.names.size() && row < ref_taps.rows.size(); ++k) {
      const model::RegControl* rc = circuit.regcontrols.find(ts::lower(ref_taps.names[k]));
      ASSERT_NE(rc, nullptr) << ref_taps.names[k];
      const model::Transformer* t = circuit.transformers.find(rc->transformer);
      const int w = (rc->tap_winding > 0 ? rc->tap_winding : rc->winding) - 1;
      const int tap = tap_position(*t, w);
      if (tap != static_cast<int>(ref_taps.rows[row][k])) {
        ++c.tap_mismatches;
        ADD_FAILURE() << rc->name << " step " << row + 1 << ": gridrl tap " << tap << ", OpenDSS "
                      << ref_taps.rows[row][k];
      }
    }
    for (size_t k = 0; k < ref_caps.names.size() && row < ref_caps.rows.size(); ++k) {
      const model::Capacitor* cap = circuit.capacitors.find(ts::lower(ref_caps.names[k]));
      ASSERT_NE(cap, nullptr) << ref_caps.names[k];
      const int in = capacitor_steps_in(*cap);
      if (in != static_cast<int>(ref_caps.rows[row][k])) {
        ++c.capacitor_mismatches;
        ADD_FAILURE() << "Capacitor." << cap->name << " step " << row + 1 << ": gridrl " << in
                      << " step(s) in, OpenDSS " << ref_caps.rows[row][k];
      }
    }
  };
  s.interpreter().run_command("Solve", SourceLocation{"test", 0});
  EXPECT_EQ(static_cast<size_t>(c.steps), ref.rows.size());
  for (const std::string& f : {out, taps_out, caps_out, out + ".err"}) std::remove(f.c_str());
  return c;
}

}  // namespace gridrl::powerflow::opendss_series
