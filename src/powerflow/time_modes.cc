#include "powerflow/time_modes.h"

#include <cmath>
#include <string>

#include "common/error.h"
#include "common/strings.h"
#include "model/pv_output.h"
#include "powerflow/inv_controls.h"
#include "powerflow/pv_injections.h"

namespace gridrl::powerflow {
namespace {

using model::Load;
using model::SolveMode;

const std::string& shape_name(const Load& load, SolveMode mode) {
  switch (mode) {
    case SolveMode::kYearly:
      return load.yearly;
    case SolveMode::kDuty:
      return trim(load.duty).empty() ? load.daily : load.duty;
    case SolveMode::kDaily:
    case SolveMode::kSnapshot:
      break;
  }
  return load.daily;
}

const model::LoadShape* find_shape(const model::Circuit& c, const std::string& name,
                                   const std::string& element, const SourceLocation& where) {
  const std::string n = to_lower(trim(name));
  if (n.empty()) return nullptr;
  const model::LoadShape* shape = c.loadshapes.find(n);
  if (shape == nullptr) {
    throw Error(where,
                element + " follows LoadShape '" + n + "', which the script does not define");
  }
  model::check_shape_for_time(*shape);
  return shape;
}

// Q of a useactual point without a non-zero qmult: P at the load's given pf, else 0.
double actual_q_from_pf(const Load& load, double p_kw) {
  if (!load.pf_given || load.pf == 1.0) return 0.0;
  const double q = p_kw * std::sqrt(1.0 / (load.pf * load.pf) - 1.0);
  return load.pf < 0 ? -q : q;
}

}  // namespace

LoadSchedule::LoadSchedule(const model::Circuit& circuit, SolveMode mode) : mode_(mode) {
  for (const model::PVSystem& pv : circuit.pvsystems.items()) {
    if (pv.enabled) model::check_pv_inputs(pv, circuit, mode);
  }
  const std::vector<Load>& loads = circuit.loads.items();
  for (size_t i = 0; i < loads.size(); ++i) {
    const Load& load = loads[i];
    if (!load.enabled) continue;
    Entry e;
    e.load = i;
    e.factor = model::load_nominal_factor(circuit, load);
    if (load.status != Load::Status::kFixed) {
      e.shape = find_shape(circuit, shape_name(load, mode), "Load." + load.name, load.defined_at);
    }
    entries_.push_back(e);
  }
}

void LoadSchedule::apply(PowerFlow* pf, double hour) const {
  const model::Circuit& c = pf->circuit();
  for (const Entry& e : entries_) {
    const int k = pf->load_injection(e.load);
    if (k < 0) continue;
    const Load& load = c.loads.items()[e.load];
    double kw = 0, kvar = 0;
    model::load_kw_kvar(load, &kw, &kvar);
    const double factor = e.factor;
    if (load.status == Load::Status::kFixed) {
      pf->set_injection_power(k, kw * factor, kvar * factor);
      continue;
    }
    const model::ShapeFactor f =
        e.shape != nullptr ? model::shape_factor_at(*e.shape, hour) : model::ShapeFactor{};
    if (e.shape != nullptr && e.shape->use_actual) {
      pf->set_injection_power(k, f.p, f.q != 0 ? f.q : actual_q_from_pf(load, f.p));
      continue;
    }
    pf->set_injection_power(k, kw * factor * f.p, kvar * factor * f.q);
  }
  apply_pvsystems(pf, mode_, hour);
}

void LoadSchedule::apply_snapshot(PowerFlow* pf) {
  const model::Circuit& c = pf->circuit();
  for (size_t i = 0; i < c.loads.size(); ++i) {
    const int k = pf->load_injection(i);
    if (k < 0) continue;
    const model::Load& load = c.loads.items()[i];
    double kw = 0, kvar = 0;
    model::load_kw_kvar(load, &kw, &kvar);
    const double factor = model::load_nominal_factor(c, load);
    pf->set_injection_power(k, kw * factor, kvar * factor);
  }
}

TimeStepper::TimeStepper(PowerFlow* pf, TimeControls* time_controls)
    : pf_(pf), time_controls_(time_controls) {
  const model::SolutionSettings& s = pf->circuit().settings;
  if (s.mode == SolveMode::kSnapshot) throw Error("a time series in the snapshot mode");
  timed_ = model::uses_control_queue(s.control_mode);
  if (timed_ && time_controls == nullptr) {
    throw Error("a time series in ControlMode=Time or Event needs the circuit's TimeControls");
  }
  if (!(s.step_s > 0)) throw Error("the step size must be positive");
  state_ = device_state();
  summary_.tap_operations.assign(state_.taps.size(), 0);
  summary_.capacitor_switchings.assign(state_.capacitor_steps.size(), 0);
  summary_.last.last.status = SolveStatus::kConverged;  // no step yet is no failure
}

TimeStepper::DeviceState TimeStepper::device_state() const {
  const model::Circuit& c = pf_->circuit();
  DeviceState d;
  for (const model::RegControl& rc : c.regcontrols.items()) {
    const model::Transformer* t = c.transformers.find(rc.transformer);
    d.taps.push_back(t == nullptr ? 0 : tap_position(*t, regulated_winding(rc)));
  }
  for (const model::Capacitor& cap : c.capacitors.items()) {
    d.capacitor_steps.push_back(capacitor_steps_in(cap));
  }
  return d;
}

void TimeStepper::finish_step() {
  if (!step_open_) return;
  step_open_ = false;
  end_invcontrol_step(pf_, pf_->circuit().settings.step_s);
}

void TimeStepper::advance() {
  finish_step();
  model::SolutionSettings& s = pf_->circuit().settings;
  s.time.sec += s.step_s;
  while (s.time.sec >= 3600.0) {
    ++s.time.hour;
    s.time.sec -= 3600.0;
  }
}

const ControlSummary& TimeStepper::solve(const SolveOptions& options) {
  model::SolutionSettings& s = pf_->circuit().settings;
  summary_.last = timed_ ? time_controls_->solve_step(pf_, options, &s.time)
                         : solve_with_controls(pf_, options);
  summary_.total_iterations += summary_.last.total_iterations;
  if (!summary_.last.last.converged()) return summary_.last;
  step_open_ = true;
  // Operations from one step's state to the next (the state before the first step included).
  const DeviceState now = device_state();
  for (size_t k = 0; k < now.taps.size(); ++k) {
    summary_.tap_operations[k] += std::abs(now.taps[k] - state_.taps[k]);
  }
  for (size_t k = 0; k < now.capacitor_steps.size(); ++k) {
    summary_.capacitor_switchings[k] +=
        std::abs(now.capacitor_steps[k] - state_.capacitor_steps[k]);
  }
  state_ = now;
  ++summary_.steps;
  if (!summary_.last.controls_settled) ++summary_.unsettled_steps;
  return summary_.last;
}

TimeSeriesSummary solve_time_series(PowerFlow* pf, const SolveOptions& options,
                                    TimeControls* time_controls, const StepObserver& on_step) {
  model::Circuit& c = pf->circuit();
  TimeStepper stepper(pf, time_controls);
  const LoadSchedule schedule(c, c.settings.mode);
  for (int n = 1; n <= c.settings.number; ++n) {
    stepper.advance();
    schedule.apply(pf, c.settings.time.hours());
    if (!stepper.solve(options).last.converged()) break;
    if (on_step) on_step(TimeStep{n, c.settings.time, &stepper.summary().last});
  }
  stepper.finish_step();
  return stepper.summary();
}

}  // namespace gridrl::powerflow
