// gridrl against OpenDSS itself, step by step: tests/opendss/timeseries_reference.py runs a
// script and commands through dss-python and writes every node's pu voltage (and every
// RegControl's tap) per step; these helpers solve the same in gridrl and compare every node of
// every step. A missing dss-python makes the comparison report steps = -1 (the test skips,
// saying why).
//
// And every capacitor's steps in service; Comparison counts OpenDSS's tap changes and
// switchings over the run, so that a case can show it exercises them.
//
// Header-only, as test_support.h (tests/CMakeLists.txt compiles only *_test.cc).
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
#include "common/error.h"
#include "powerflow/control_devices.h"
#include "powerflow/controls.h"
#include "session/session.h"

namespace gridrl::powerflow::opendss_series {

namespace ts = test_support;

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

// Runs tests/opendss/timeseries_reference.py; "" on success, else why the test must skip
// (exit status 3: no dss-python) or fail.
inline std::string run_opendss(const std::string& script, const std::vector<std::string>& cmds,
                               int steps, const std::string& out, const std::string& taps,
                               const std::string& caps, bool* skip) {
  const std::string args = "--steps " + std::to_string(steps) + " --out " + ts::shell_quote(out) +
                           " --taps " + ts::shell_quote(taps) + " --caps " + ts::shell_quote(caps);
  const std::string err = out + ".err";
  const int rc = ts::run_opendss_reference("timeseries_reference.py", script, cmds, args, err);
  const std::string why = ts::joined_lines(err, " ");
  *skip = rc == 3;
  if (rc == 0) return "";
  return why.empty() ? "timeseries_reference.py failed (status " + std::to_string(rc) + ")" : why;
}

struct Comparison {
  double max_dv_pu = 0;
  std::string worst;
  int tap_mismatches = 0;
  int capacitor_mismatches = 0;
  int tap_changes = 0;  // taps OpenDSS moved over the run
  int switchings = 0;   // capacitor steps OpenDSS switched over the run
  int steps = 0;        // compared; -1: OpenDSS is not available (worst says why)
};

// OpenDSS's answers for a run, or none (c->steps = -1, or a failure added) when it did not run.
struct Reference {
  Series voltages, taps, caps;
  bool ok = false;
};

inline Reference opendss_reference(const std::string& script, const std::vector<std::string>& cmds,
                                   int steps, Comparison* c) {
  Reference ref;
  // Named after this process: test runs of other checkouts share the temporary directory.
  const std::string stem = ::testing::TempDir() + "/gridrl_ts_" + std::to_string(getpid());
  const std::string out = stem + "_ref.csv", taps_out = stem + "_taps.csv",
                    caps_out = stem + "_caps.csv";
  bool skip = false;
  const std::string why = run_opendss(script, cmds, steps, out, taps_out, caps_out, &skip);
  if (skip) {
    c->steps = -1;
    c->worst = why;
    return ref;
  }
  if (!why.empty()) {
    ADD_FAILURE() << why;
    return ref;
  }
  ref.voltages = read_series(out);
  ref.taps = read_series(taps_out);
  ref.caps = read_series(caps_out);
  for (const std::string& f : {out, taps_out, caps_out, out + ".err"}) std::remove(f.c_str());
  ref.ok = true;
  // Operations: each step's change from the one before (columns after hour and sec).
  auto count = [](const Series& series) {
    int n = 0;
    for (size_t row = 1; row < series.rows.size(); ++row) {
      for (size_t k = 0; k < series.rows[row].size(); ++k) {
        n += static_cast<int>(std::fabs(series.rows[row][k] - series.rows[row - 1][k]));
      }
    }
    return n;
  };
  c->tap_changes = count(ref.taps);
  c->switchings = count(ref.caps);
  return ref;
}

// Every node and tap of gridrl's present solution against OpenDSS's row `row` (0-based).
inline void compare_row(PowerFlow& pf, const Reference& ref, size_t row, Comparison* c) {
  const std::vector<double>& r = ref.voltages.rows[row];
  const std::vector<std::string>& names = ref.voltages.names;
  const auto index = ts::node_index(pf.network());
  for (size_t k = 2; k < names.size(); ++k) {
    const auto it = index.find(ts::lower(names[k]));
    if (it == index.end()) {
      ADD_FAILURE() << "OpenDSS node " << names[k] << " missing in gridrl";
      continue;
    }
    const double dv = std::fabs(pf.vmag_pu(it->second) - r[k]);
    if (dv > c->max_dv_pu) {
      c->max_dv_pu = dv;
      c->worst = names[k] + " at step " + std::to_string(row + 1);
    }
  }
  const model::Circuit& circuit = pf.circuit();
  for (size_t k = 0; k < ref.taps.names.size() && row < ref.taps.rows.size(); ++k) {
    const model::RegControl* rc = circuit.regcontrols.find(ts::lower(ref.taps.names[k]));
    ASSERT_NE(rc, nullptr) << ref.taps.names[k];
    const model::Transformer* t = circuit.transformers.find(rc->transformer);
    const int w = regulated_winding(*rc);
    const int tap = tap_position(*t, w);
    if (tap != static_cast<int>(ref.taps.rows[row][k])) {
      ++c->tap_mismatches;
      ADD_FAILURE() << rc->name << " step " << row + 1 << ": gridrl tap " << tap << ", OpenDSS "
                    << ref.taps.rows[row][k];
    }
  }
  for (size_t k = 0; k < ref.caps.names.size() && row < ref.caps.rows.size(); ++k) {
    const model::Capacitor* cap = circuit.capacitors.find(ts::lower(ref.caps.names[k]));
    ASSERT_NE(cap, nullptr) << ref.caps.names[k];
    const int in = capacitor_steps_in(*cap);
    if (in != static_cast<int>(ref.caps.rows[row][k])) {
      ++c->capacitor_mismatches;
      ADD_FAILURE() << "Capacitor." << cap->name << " step " << row + 1 << ": gridrl " << in
                    << " step(s) in, OpenDSS " << ref.caps.rows[row][k];
    }
  }
}

inline void run_commands(session::Session* s, const std::vector<std::string>& cmds) {
  for (const std::string& cmd : cmds) s->interpreter().run_command(cmd, SourceLocation{"test", 0});
}

// gridrl on the same script and commands, `steps` steps of the mode they set; every node of
// every step against OpenDSS's row.
inline Comparison compare_with_opendss(const std::string& script,
                                       const std::vector<std::string>& cmds, int steps) {
  Comparison c;
  const Reference ref = opendss_reference(script, cmds, steps, &c);
  if (!ref.ok) return c;
  session::Session s;
  s.run_file(script);
  run_commands(&s, cmds);
  s.interpreter().run_command("Set number=" + std::to_string(steps), SourceLocation{"test", 0});
  s.on_step = [&](const TimeStep& step, PowerFlow& pf) {
    const size_t row = static_cast<size_t>(c.steps++);
    if (row >= ref.voltages.rows.size()) return;
    const std::vector<double>& r = ref.voltages.rows[row];
    EXPECT_EQ(step.time.hour, static_cast<int>(r[0])) << "step " << row + 1;
    EXPECT_NEAR(step.time.sec, r[1], 1e-6) << "step " << row + 1;
    compare_row(pf, ref, row, &c);
  };
  s.interpreter().run_command("Solve", SourceLocation{"test", 0});
  EXPECT_EQ(static_cast<size_t>(c.steps), ref.voltages.rows.size());
  return c;
}

// The same for snapshot solves: the commands (which leave the mode at snapshot), then
// `solves` Solves, each compared with OpenDSS's solve of the same number (the script's steps
// are then snapshot Solves, hour and sec staying 0).
inline Comparison compare_snapshots_with_opendss(const std::string& script,
                                                 const std::vector<std::string>& cmds, int solves) {
  Comparison c;
  const Reference ref = opendss_reference(script, cmds, solves, &c);
  if (!ref.ok) return c;
  session::Session s;
  s.run_file(script);
  run_commands(&s, cmds);
  for (int k = 0; k < solves && static_cast<size_t>(k) < ref.voltages.rows.size(); ++k) {
    s.interpreter().run_command("Solve", SourceLocation{"test", 0});
    compare_row(s.powerflow(), ref, static_cast<size_t>(k), &c);
    ++c.steps;
  }
  EXPECT_EQ(static_cast<size_t>(c.steps), ref.voltages.rows.size());
  return c;
}

}  // namespace gridrl::powerflow::opendss_series
