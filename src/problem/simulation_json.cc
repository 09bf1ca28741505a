#include "problem/simulation_json.h"

#include <cmath>

namespace gridrl::problem {
namespace {

nlohmann::json figures_json(const control::SimulationResult& r) {
  const control::SeriesFigures& f = r.figures;
  nlohmann::json taps = nlohmann::json::object(), caps = nlohmann::json::object();
  for (size_t k = 0; k < r.regcontrols.size(); ++k) taps[r.regcontrols[k]] = f.tap_operations[k];
  for (size_t k = 0; k < r.capacitors.size(); ++k)
    caps[r.capacitors[k]] = f.capacitor_switchings[k];
  auto number = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); };
  return {{"steps", f.steps},
          {"failed_steps", f.failed_steps},
          {"hours", f.hours},
          {"agent_minutes_outside_range_a", f.agent_minutes_outside_a},
          {"agent_minutes_outside_range_b", f.agent_minutes_outside_b},
          {"v_min_pu", number(f.v_min_pu)},
          {"v_max_pu", number(f.v_max_pu)},
          {"pv_available_kwh", f.pv_available_kwh},
          {"pv_delivered_kwh", f.pv_delivered_kwh},
          {"pv_curtailed_kwh", f.pv_curtailed_kwh()},
          {"curtailment_fraction", f.curtailment_fraction()},
          {"q_injected_kvarh", f.q_injected_kvarh},
          {"q_absorbed_kvarh", f.q_absorbed_kvarh},
          {"losses_kwh", f.losses_kwh},
          {"source_kwh", f.source_kwh},
          {"mean_reward", f.mean_reward},
          {"violation_fraction", f.violation_fraction},
          {"tap_operations", taps},
          {"capacitor_switchings", caps}};
}

}  // namespace

nlohmann::json simulation_json(const control::SimulationResult& r, const ProblemSettings& problem,
                               const control::SimulationOptions& so) {
  nlohmann::json j = to_json(problem);
  j["controller"] = r.controller;
  j["agents"] = r.agents;
  j["start_hours"] = so.start_hours;
  j["period_hours"] = so.hours;
  j["step_s"] = so.step_s;
  j["control_steps"] = r.control_steps;
  j["regulators"] = control::regulator_mode_name(so.regulators);
  j["initial_controls"] = so.settled_start ? "settled" : "script";
  j["cloud_minutes"] = so.cloud_tau_s / 60;
  j["seed"] = so.seed;
  j["measurement_noise_pu"] = so.measurement_noise_pu;
  j["load_scale"] = so.load_scale;
  j["outage_fraction"] = so.outage_fraction;
  j["outage_hours"] = so.outage_hours;
  j["stopped"] = r.stopped;
  j["end_hours"] = r.end_hours;
  j["wall_s"] = r.wall_s;
  j["figures"] = figures_json(r);
  return j;
}

}  // namespace gridrl::problem
