// A session runs an OpenDSS script with the power flow attached: `Solve` solves (static
// controls included), `CalcVoltageBases` computes bases. This is what the CLI and the
// environments use to load a feeder. It sits above both the reader (dss) and the power flow,
// which know nothing of each other.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "dss/interpreter.h"
#include "powerflow/controls.h"
#include "powerflow/energy_meters.h"
#include "powerflow/monitors.h"
#include "powerflow/solver.h"
#include "powerflow/time_modes.h"

namespace gridrl::session {

using powerflow::ControlSummary;
using powerflow::PowerFlow;
using powerflow::SolveOptions;

class Session {
 public:
  Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // Runs a script file (as Compile). Throws Error on bad input or a failed solve.
  void run_file(const std::string& path);
  void run_text(const std::string& text, const std::string& origin, const std::string& directory);
  // Called after every step of a daily/yearly/duty Solve, with the power flow at that step.
  std::function<void(const powerflow::TimeStep&, PowerFlow&)> on_step;

  // Solves now (building the power flow if the circuit changed), controls included: a
  // snapshot, or in Mode=Daily/Yearly/Duty `number` time steps (powerflow/time_modes.h), whose
  // last step is returned.
  const ControlSummary& solve();
  // Solves if the script never did; computes voltage bases first if it never did.
  void ensure_solved();

  dss::Interpreter& interpreter() { return interpreter_; }
  model::Circuit& circuit() { return interpreter_.circuit(); }
  PowerFlow& powerflow();
  bool solved() const { return solved_; }
  const ControlSummary& last() const { return last_; }
  // The last time-mode Solve (steps 0 before any).
  const powerflow::TimeSeriesSummary& last_series() const { return series_; }
  // Taps moved and capacitor steps switched by ControlMode=Time so far (null before a solve).
  const powerflow::TimeControls* time_controls() const { return time_controls_.get(); }
  // The Monitors' samples (null before the first time step).
  const powerflow::MonitorRecorder* monitors() const { return monitors_.get(); }
  // The EnergyMeters' registers (null before the first time step), resets the script asked
  // for since the last sample applied.
  const powerflow::EnergyMeterRecorder* meters();
  SolveOptions options() const;

 private:
  void rebuild_if_needed();
  // Makes meters_ for the present power flow (at a time step), keeping the registers.
  void refresh_meters();

  dss::Interpreter interpreter_;
  std::string origin_;  // the script (or text origin) last run, for messages
  std::unique_ptr<PowerFlow> pf_;
  // ControlMode=Time's control queue and control states, as long as the power flow lives.
  std::unique_ptr<powerflow::TimeControls> time_controls_;
  // Sampled after every time step (made at the first one; reset when the circuit is rebuilt).
  std::unique_ptr<powerflow::MonitorRecorder> monitors_;
  // Made at the first time step; remade (registers kept) when the circuit is rebuilt, dropped
  // with a new circuit.
  std::unique_ptr<powerflow::EnergyMeterRecorder> meters_;
  bool meters_stale_ = false;  // the circuit was rebuilt since meters_ was made
  int meters_generation_ = -1;
  int built_revision_ = -1;
  bool solved_ = false;
  ControlSummary last_;
  powerflow::TimeSeriesSummary series_;
};

}  // namespace gridrl::session
