#include "session/session.h"

#include <optional>

#include "common/error.h"
#include "common/log.h"
#include "powerflow/pv_injections.h"
#include "powerflow/voltage_bases.h"

namespace gridrl::session {

using powerflow::calc_voltage_bases;
using powerflow::solve_with_controls;

Session::Session() {
  interpreter_.on_solve = [this](model::Circuit&, const SourceLocation& where) {
    try {
      const ControlSummary& s = solve();
      const model::SolutionSettings& set = circuit().settings;
      if (!s.last.converged() && set.mode != model::SolveMode::kSnapshot) {
        throw Error(where, std::string("Solve: ") + model::solve_mode_name(set.mode) + " step " +
                               std::to_string(series_.steps + 1) + " of " +
                               std::to_string(set.number) + " (hour " +
                               std::to_string(set.time.hour) + ", " + std::to_string(set.time.sec) +
                               " s) did not converge: " + s.last.report());
      }
      if (!s.last.converged()) {
        throw Error(where, "Solve: the power flow did not converge: " + s.last.report());
      }
      if (series_.unsettled_steps > 0 && set.mode != model::SolveMode::kSnapshot) {
        log::warn(where.str() + ": controls did not settle within MaxControlIter=" +
                  std::to_string(set.max_control_iterations) + " in " +
                  std::to_string(series_.unsettled_steps) + " of " + std::to_string(series_.steps) +
                  " steps");
      } else if (!s.controls_settled) {
        log::warn(where.str() + ": controls did not settle within MaxControlIter=" +
                  std::to_string(circuit().settings.max_control_iterations));
      }
    } catch (const Error& e) {
      const std::string msg = e.what();
      if (msg.rfind(where.str(), 0) == 0) throw;
      throw Error(where, std::string("Solve: ") + msg);
    }
  };
  interpreter_.on_calc_voltage_bases = [](model::Circuit& c, const SourceLocation& where) {
    try {
      calc_voltage_bases(&c);
    } catch (const Error& e) {
      throw Error(where, std::string("CalcVoltageBases: ") + e.what());
    }
  };
}

void Session::run_file(const std::string& path) {
  origin_ = path;
  interpreter_.run_file(path);
}

void Session::run_text(const std::string& text, const std::string& origin,
                       const std::string& directory) {
  origin_ = origin;
  interpreter_.run_text(text, origin, directory);
}

SolveOptions Session::options() const {
  SolveOptions o;
  o.tolerance = interpreter_.circuit().settings.tolerance;
  o.max_iterations = interpreter_.circuit().settings.max_iterations;
  return o;
}

void Session::rebuild_if_needed() {
  if (pf_ && built_revision_ == circuit().revision) return;
  if (!interpreter_.has_circuit()) throw Error("no circuit: the script has no 'New Circuit'");
  pf_ = std::make_unique<PowerFlow>(circuit());
  time_controls_ = std::make_unique<powerflow::TimeControls>(circuit());
  monitors_.reset();
  meters_stale_ = true;
  built_revision_ = circuit().revision;
}

const ControlSummary& Session::solve() {
  rebuild_if_needed();
  if (circuit().settings.mode == model::SolveMode::kSnapshot) {
    powerflow::LoadSchedule::apply_snapshot(pf_.get());
    powerflow::apply_pv_snapshot(pf_.get());
    last_ = model::uses_control_queue(circuit().settings.control_mode)
                ? time_controls_->solve_step(pf_.get(), options(), &circuit().settings.time)
                : solve_with_controls(pf_.get(), options());
  } else {
    PowerFlow& pf = *pf_;
    // Made at the first time step, so that a snapshot study never trips on a Monitor.
    if (!monitors_) monitors_ = std::make_unique<powerflow::MonitorRecorder>(pf);
    refresh_meters();
    const double interval_h = circuit().settings.step_s / 3600.0;  // OpenDSS's IntervalHrs
    series_ =
        powerflow::solve_time_series(pf_.get(), options(), time_controls_.get(),
                                     [this, &pf, interval_h](const powerflow::TimeStep& step) {
                                       monitors_->sample(pf, step.time);
                                       if (circuit().settings.sample_meters) {
                                         meters_->apply_resets(circuit());
                                         meters_->sample(pf, interval_h);
                                       }
                                       if (on_step) on_step(step, pf);
                                     });
    last_ = series_.last;
  }
  solved_ = true;
  return last_;
}

void Session::ensure_solved() {
  if (!interpreter_.has_circuit()) {
    throw Error(SourceLocation{origin_, 0},
                "the script defines no circuit (no 'New Circuit.<name>')");
  }
  if (const std::optional<model::IsolatedBus> isolated = model::find_isolated_bus(circuit())) {
    throw Error(isolated->defined_at, "bus '" + isolated->bus + "' of " + isolated->element +
                                          " is not connected to any source (isolated bus; "
                                          "check its lines, transformers and enabled=)");
  }
  if (!circuit().voltage_bases_calculated) {
    log::info("the script never ran CalcVoltageBases; computing voltage bases from " +
              std::string(circuit().voltage_bases_kv.empty() ? "OpenDSS's default list"
                                                             : "Set VoltageBases"));
    calc_voltage_bases(&circuit());
  }
  if (!solved_ || built_revision_ != circuit().revision) solve();
}

void Session::refresh_meters() {
  if (meters_ && !meters_stale_ && meters_generation_ == circuit().generation) return;
  auto fresh = std::make_unique<powerflow::EnergyMeterRecorder>(*pf_);
  if (meters_ && meters_generation_ == circuit().generation) fresh->carry_over(*meters_);
  meters_ = std::move(fresh);
  meters_stale_ = false;
  meters_generation_ = circuit().generation;
}

const powerflow::EnergyMeterRecorder* Session::meters() {
  if (!meters_ || meters_generation_ != circuit().generation) return nullptr;
  meters_->apply_resets(circuit());
  return meters_.get();
}

PowerFlow& Session::powerflow() {
  rebuild_if_needed();
  return *pf_;
}

}  // namespace gridrl::session
