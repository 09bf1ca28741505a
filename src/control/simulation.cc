#include "control/simulation.h"

#include <chrono>
#include <cmath>

#include "common/error.h"
#include "common/strings.h"
#include "control/evaluate.h"
#include "env/cloud_process.h"
#include "powerflow/control_devices.h"
#include "powerflow/time_modes.h"

namespace gridrl::control {
namespace {

model::ControlMode control_mode_of(RegulatorMode mode) {
  switch (mode) {
    case RegulatorMode::kTime:
      return model::ControlMode::kTime;
    case RegulatorMode::kStatic:
      return model::ControlMode::kStatic;
    case RegulatorMode::kFrozen:
      break;
  }
  return model::ControlMode::kOff;
}

// The session's clock set to the start, the step and the control mode the run uses.
void set_clock(model::SolutionSettings* s, const SimulationOptions& o) {
  s->mode = model::SolveMode::kYearly;  // the data's clock runs over the year
  s->step_s = o.step_s;
  s->control_mode = control_mode_of(o.regulators);
  s->time.hour = static_cast<int>(std::floor(o.start_hours));
  s->time.sec = (o.start_hours - s->time.hour) * 3600.0;
}

void tap_positions(const model::Circuit& c, std::vector<int>* taps) {
  taps->clear();
  for (const model::RegControl& rc : c.regcontrols.items()) {
    const model::Transformer* t = c.transformers.find(rc.transformer);
    taps->push_back(t == nullptr ? 0
                                 : powerflow::tap_position(*t, powerflow::regulated_winding(rc)));
  }
}

double losses_kw(const powerflow::PowerFlow& pf, double source_kw) {
  double drawn = 0;
  for (int k = 0; k < pf.num_injections(); ++k) drawn += pf.injection_power_kva(k).real();
  return source_kw - drawn;
}

SeriesStep series_step(const env::PvEnv& env, double hours, double source_kw, double loss_kw,
                       std::vector<double>* scratch) {
  const int n = env.num_agents();
  scratch->resize(static_cast<size_t>(4 * n));
  double* v = scratch->data();
  double* p = v + n;
  double* pe = p + n;
  double* q = pe + n;
  int violations = 0;
  for (int i = 0; i < n; ++i) {
    v[i] = env.v_pu(i);
    p[i] = env.p_kw(i);
    pe[i] = env.p_env_kw(i);
    q[i] = env.q_kvar(i);
    violations += env.violates(i) ? 1 : 0;
  }
  SeriesStep s;
  s.hours = hours;
  s.agents = n;
  s.v_pu = v;
  s.p_kw = p;
  s.p_env_kw = pe;
  s.q_kvar = q;
  s.source_kw = source_kw;
  s.losses_kw = loss_kw;
  s.reward = env.reward_now();
  s.violations = violations;
  return s;
}

}  // namespace

RegulatorMode parse_regulator_mode(const std::string& text) {
  const std::string t = to_lower(trim(text));
  if (t == "time") return RegulatorMode::kTime;
  if (t == "static") return RegulatorMode::kStatic;
  if (t == "frozen") return RegulatorMode::kFrozen;
  throw Error("regulator mode '" + text + "': use time, static or frozen");
}

const char* regulator_mode_name(RegulatorMode mode) {
  switch (mode) {
    case RegulatorMode::kTime:
      return "time";
    case RegulatorMode::kStatic:
      return "static";
    case RegulatorMode::kFrozen:
      break;
  }
  return "frozen";
}

OutageProcess::OutageProcess(int inverters, double fraction, double mean_hours, std::uint64_t seed)
    : fraction_(fraction), mean_hours_(mean_hours), rng_(seed) {
  offline_.assign(static_cast<size_t>(inverters), 0);
  if (fraction_ <= 0) return;
  for (char& o : offline_) o = rng_.uniform() < fraction_ ? 1 : 0;
}

void OutageProcess::advance(double dt_h) {
  if (fraction_ <= 0) return;
  const double back = 1.0 - std::exp(-dt_h / mean_hours_);  // an outage ends
  const double fail =
      fraction_ >= 1 ? 1.0 : 1.0 - std::exp(-dt_h * fraction_ / ((1 - fraction_) * mean_hours_));
  for (char& o : offline_) {
    const double u = rng_.uniform();
    o = o ? (u < back ? 0 : 1) : (u < fail ? 1 : 0);
  }
}

int default_control_steps(double step_s, int episode_steps) {
  const double per_second = std::max(1.0, std::round(step_s));
  return static_cast<int>(std::min(per_second, static_cast<double>(episode_steps)));
}

long long simulation_steps(const SimulationOptions& o) {
  if (!(o.step_s > 0) || !std::isfinite(o.step_s)) throw Error("the time step must be positive");
  if (!(o.hours > 0) || !std::isfinite(o.hours)) throw Error("the period must be positive");
  const double steps = o.hours * 3600.0 / o.step_s;
  const double whole = std::round(steps);
  if (whole < 1 || std::fabs(steps - whole) > 1e-6 * std::max(1.0, whole)) {
    throw Error("a period of " + number_text(o.hours) + " h is not a whole number of " +
                number_text(o.step_s) + " s steps");
  }
  return static_cast<long long>(whole);
}

SimulationResult simulate(env::PvEnv* env, Controller* controller, const SimulationOptions& o,
                          const SimulationObserver& on_step) {
  const auto start = std::chrono::steady_clock::now();
  const long long steps = simulation_steps(o);
  if (!(o.start_hours >= 0) || !std::isfinite(o.start_hours)) {
    throw Error("the start must be at or after the data's start (hour 0)");
  }
  if (o.control_steps < 0) throw Error("control steps per time step must not be negative");
  if (!(o.measurement_noise_pu >= 0)) throw Error("the measurement noise must not be negative");
  if (!(o.load_scale >= 0) || !std::isfinite(o.load_scale)) {
    throw Error("the load scale must not be negative");
  }
  if (!(o.outage_fraction >= 0 && o.outage_fraction < 1)) {
    throw Error("the outage fraction must be in [0, 1)");
  }
  if (!(o.outage_hours > 0)) throw Error("the outages' mean length must be positive");
  SimulationResult result;
  result.controller = controller->name();
  result.agents = env->num_agents();
  result.steps_planned = steps;
  result.control_steps = o.control_steps > 0
                             ? o.control_steps
                             : default_control_steps(o.step_s, env->config().episode_steps);
  const size_t n = static_cast<size_t>(env->num_agents());
  std::vector<double> p_env(n), actions(2 * n), p_kw(n), q_kvar(n), scratch;
  const double step_h = o.step_s / 3600.0;

  controller->design(env);
  env::CloudProcess sky(env->config().cloud_min, o.cloud_tau_s, o.seed);
  // Streams of their own, so that adding noise or outages leaves the sky as it was.
  OutageProcess outages(env->num_agents(), o.outage_fraction, o.outage_hours,
                        o.seed ^ 0x6f75746167657300ULL);
  env->set_measurement_noise(o.measurement_noise_pu, o.seed ^ 0x6e6f697365000000ULL);
  env->solar_p_env(o.start_hours, sky.factor(), p_env.data());
  for (int i = 0; i < env->num_agents(); ++i) env->set_offline(i, outages.offline(i));
  env->begin_series(o.start_hours, p_env.data(), o.settled_start, o.load_scale);
  controller->reset(*env);

  session::Session& session = env->session();
  model::Circuit& circuit = session.circuit();
  for (const model::RegControl& rc : circuit.regcontrols.items())
    result.regcontrols.push_back(rc.name);
  for (const model::Capacitor& cap : circuit.capacitors.items())
    result.capacitors.push_back(cap.name);
  const model::SolutionSettings settings_before = circuit.settings;
  set_clock(&circuit.settings, o);
  // A fresh control queue: nothing armed before the run carries into it.
  powerflow::TimeControls time_controls(circuit);
  powerflow::PowerFlow& pf = env->powerflow();
  powerflow::TimeStepper stepper(&pf, &time_controls);
  powerflow::SolveOptions solve_options;
  solve_options.tolerance = env->config().tolerance_pu;
  solve_options.max_iterations = env->config().max_iterations;

  SeriesTally tally;
  std::vector<int> taps;
  auto last_report = start;
  for (long long k = 1; k <= steps; ++k) {
    stepper.advance();
    const double now = circuit.settings.time.hours();
    const double cloud = sky.advance(o.step_s);
    env->solar_p_env(now - step_h / 2, cloud, p_env.data());
    env->set_conditions(now, p_env.data(), o.load_scale);
    outages.advance(step_h);
    for (int i = 0; i < env->num_agents(); ++i) env->set_offline(i, outages.offline(i));
    controller->conditions_changed(*env);
    bool failed = false;
    for (int c = 0; c < result.control_steps && !failed; ++c) {
      failed = controller_step(env, controller, &actions, &p_kw, &q_kvar).powerflow_failed;
    }
    if (!failed) failed = !stepper.solve(solve_options).last.converged() || !env->remeasure();
    SimulationStep step;
    step.index = k;
    step.hours = now;
    step.failed = failed;
    step.cloud_factor = cloud;
    step.env = env;
    tap_positions(circuit, &taps);
    step.taps = &taps;
    if (failed) {
      tally.add_failed_step();
      pf.reinitialize();
    } else {
      step.source_kw = pf.source_power_kva().real();
      step.losses_kw = losses_kw(pf, step.source_kw);
      tally.add(series_step(*env, step_h, step.source_kw, step.losses_kw, &scratch));
    }
    result.end_hours = now;
    if (on_step) on_step(step);
    const auto t = std::chrono::steady_clock::now();
    if (o.progress && (t - last_report > std::chrono::seconds(2) || k == steps)) {
      last_report = t;
      if (o.progress(static_cast<double>(k) / static_cast<double>(steps)) && k < steps) {
        result.stopped = true;
        break;
      }
    }
  }
  // The environment as episodes expect it: every inverter connected, no noise, the settings.
  for (int i = 0; i < env->num_agents(); ++i) env->set_offline(i, false);
  env->set_measurement_noise(0, 0);
  circuit.settings = settings_before;
  result.figures = tally.figures();
  result.figures.tap_operations = stepper.summary().tap_operations;
  result.figures.capacitor_switchings = stepper.summary().capacitor_switchings;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace gridrl::control
