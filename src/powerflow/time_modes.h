// OpenDSS's daily, yearly and duty solution modes: one Solve runs `number` steps, each the
// snapshot solve with static controls (solve_with_controls) at a later time. As dss_capi's
// TSolutionAlgs.SolveDaily/SolveYearly/SolveDuty, every step first advances the clock by the
// step size (TSolutionObj.IncrementTime: t += h, whole hours carried into the hour count), then
// gives every Load the power of its shape at that time (TLoadObj.SetNominalLoad), then solves
// from the previous step's voltages; taps and capacitor states carry over between steps.
//
//   circuit.settings.mode = model::SolveMode::kDaily;  // as Set Mode=Daily (3600 s x 24)
//   TimeSeriesSummary s = solve_time_series(&pf, options, [&](const TimeStep& step) {
//     ... pf.voltages() is the solution at step.time ...
//   });
//
// Load power at a step (kW, kvar the load's own after its kW/pf/kvar rules; f = the shape's
// factor at the step's hour, model::shape_factor_at):
//   daily:  shape = daily;                   P = kW x LoadMult x f.p, Q = kvar x LoadMult x f.q
//   yearly: shape = yearly (else the daily one named first)
//   duty:   shape = duty, else daily
// A load without a shape for the mode takes f = (1, 1). status=fixed loads draw kW, kvar (no
// shape, no LoadMult); status=exempt loads skip LoadMult in daily and duty runs (not yearly,
// as OpenDSS). useactual shapes give P = f.p kW and Q = f.q kvar when non-zero, else P at the
// load's given pf (else 0), LoadMult not applied.
#pragma once

#include <functional>
#include <vector>

#include "powerflow/controls.h"
#include "powerflow/solver.h"
#include "powerflow/time_controls.h"

namespace gridrl::powerflow {

struct TimeStep {
  int step = 0;                              // 1..number within this Solve
  model::SolutionTime time;                  // the clock at this step (after the increment)
  const ControlSummary* controls = nullptr;  // this step's solve
};
using StepObserver = std::function<void(const TimeStep&)>;

struct TimeSeriesSummary {
  int steps = 0;             // steps solved (number, unless one failed to converge)
  int total_iterations = 0;  // power-flow iterations over all steps
  int unsettled_steps = 0;   // steps whose controls hit MaxControlIter
  ControlSummary last;       // the last step's solve (not converged: the run stopped there)
  // Operations over the steps, counted from each step's state to the next (the state before
  // the first step included): taps moved per RegControl, steps switched per Capacitor.
  std::vector<int> tap_operations;
  std::vector<int> capacitor_switchings;
};

// The per-load power rule above, resolved once per run: which shape each enabled load follows
// in `mode`; PVSystems follow theirs (powerflow/pv_injections.h, which also carries their
// inverter states over the steps). Throws Error (at the element's or the shape's definition)
// for a shape name that names no LoadShape, a shape unusable in time
// (model::check_shape_for_time), or a PVSystem shape or curve unusable in `mode`
// (model::check_pv_inputs).
class LoadSchedule {
 public:
  LoadSchedule(const model::Circuit& circuit, model::SolveMode mode);
  // Sets every load injection of `pf` to its power at `hour` (its shape's value times
  // model::load_nominal_factor: LoadMult and growth as the circuit had them when the schedule
  // was made), and every PVSystem's (apply_pvsystems).
  void apply(PowerFlow* pf, double hour) const;
  // The snapshot powers (kW, kvar x model::load_nominal_factor), as the circuit has LoadMult
  // and the year now: a Set LoadMult after a solve applies at the next one, as in OpenDSS.
  static void apply_snapshot(PowerFlow* pf);

 private:
  struct Entry {
    size_t load = 0;
    const model::LoadShape* shape = nullptr;  // nullptr: factor (1, 1)
    double factor = 1;  // model::load_nominal_factor: LoadMult and growth stay put in a Solve
  };
  model::SolveMode mode_;
  std::vector<Entry> entries_;
};

// Time steps one at a time, for a caller that sets the injections itself between the clock's
// advance and the solve (gridrl simulate: loads from its data, inverters from its controller);
// solve_time_series is its loop with a LoadSchedule. Controls run as ControlMode says:
// Static (and Off) as in a snapshot at every step, Time and Event on `time_controls` (the
// circuit's control queue, kept from one run to the next; Event moves the clock to each
// action's time, and the next step advances from there).
class TimeStepper {
 public:
  // Throws Error for the snapshot mode, a non-positive step size, and ControlMode=Time or
  // Event without time_controls.
  TimeStepper(PowerFlow* pf, TimeControls* time_controls);
  // The clock (circuit.settings.time) one step size on, whole hours carried (after
  // finish_step for the step solved before).
  void advance();
  // Ends the step last solved, once (OpenDSS's EndOfTimeStepCleanup: the InvControls' end of
  // step, powerflow/inv_controls.h); nothing when no step is open.
  void finish_step();
  // Solves at the present clock with the controls; a converged step is counted in summary()
  // with the operations since the last one. May be called again at the same clock (the
  // controls then sample the new state: their timers still count from when they armed).
  const ControlSummary& solve(const SolveOptions& options);
  const TimeSeriesSummary& summary() const { return summary_; }

 private:
  struct DeviceState {
    std::vector<int> taps, capacitor_steps;
  };
  DeviceState device_state() const;

  PowerFlow* pf_;
  TimeControls* time_controls_;
  bool timed_ = false;
  bool step_open_ = false;  // a step was solved and not yet finished
  DeviceState state_;
  TimeSeriesSummary summary_;
};

// Runs circuit.settings.number steps of circuit.settings.mode (not snapshot), advancing
// circuit.settings.time, with TimeStepper's controls; calls on_step after each converged step.
// Throws TimeStepper's and the LoadSchedule's errors; a step that does not converge ends the
// run (summary.last says so).
[[nodiscard]] TimeSeriesSummary solve_time_series(PowerFlow* pf, const SolveOptions& options,
                                                  TimeControls* time_controls,
                                                  const StepObserver& on_step);

}  // namespace gridrl::powerflow
