// A controller over a period of the feeder's load data, as it would run deployed: the loads
// and the sun move, the regulators and capacitors act in time as OpenDSS runs them, and the
// inverters' setpoints carry from one moment to the next (never reset). What gridrl simulate
// runs; docs/simulate.md describes it for users.
//
// Each time step (powerflow::TimeStepper, the time-series engine's own step):
//   1. the clock moves on by the step h (to t);
//   2. the loads take the data at t (env/feeder_loads.h's RowBlend: the data's values at
//      their rows' ends, linear between) and every inverter's available power becomes
//      p_rated x clear-sky irradiance at t - h/2 (the middle of the step's interval) x the
//      cloud factor (env/cloud_process.h);
//   3. the controller takes `control_steps` steps with these conditions held -- each the
//      problem's own step (setpoints chosen from the last measurement, limits, delay) with a
//      plain power flow;
//   4. the regulators and capacitors sample the settled state and act as their mode says
//      (time: OpenDSS's ControlMode=Time with its delays; static: the static control loop;
//      frozen: never), re-solving; the step is measured there.
// A step whose power flow fails is counted, the inverters keep their setpoints, and the next
// step starts again from the sources-only voltages.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "control/baselines.h"
#include "control/series_metrics.h"
#include "env/pv_env.h"

namespace gridrl::control {

enum class RegulatorMode { kTime, kStatic, kFrozen };
RegulatorMode parse_regulator_mode(const std::string& text);  // time | static | frozen
const char* regulator_mode_name(RegulatorMode mode);

struct SimulationOptions {
  double start_hours = 0;  // since the data's start (midnight, January 1st): day d is 24 d
  double hours = 24;       // the period simulated
  double step_s = 3600;    // the time step, seconds
  int control_steps = 0;   // controller steps per time step (0: default_control_steps)
  RegulatorMode regulators = RegulatorMode::kTime;
  // Regulators and capacitors start where the pass through the data left them at the start
  // (env/hourly_controls.h); else as the script leaves them.
  bool settled_start = true;
  double cloud_tau_s = 900;  // the clouds' correlation time (0: a clear sky)
  std::uint64_t seed = 1;    // the sky's, the noise's and the outages'
  // Robustness. Gaussian noise (pu) on every voltage a controller sees (env's
  // set_measurement_noise); the loads times load_scale; inverters offline for random periods
  // (OutageProcess below) a fraction outage_fraction of the time, outage_hours long on average.
  double measurement_noise_pu = 0;
  double load_scale = 1;
  double outage_fraction = 0;
  double outage_hours = 2;
  // Called every few seconds of wall time with the fraction done; true stops the run there.
  std::function<bool(double fraction)> progress;
};

// Each inverter's connection as a two-state Markov process in continuous time: offline
// periods of mean `mean_hours` (exponential), online ones of mean mean_hours (1 - f) / f, so
// that it is offline a fraction f of the time; the first state drawn from that share. Each
// inverter has its own stream of one seeded generator.
class OutageProcess {
 public:
  OutageProcess(int inverters, double fraction, double mean_hours, std::uint64_t seed);
  // Moves every inverter's state on by dt_h hours.
  void advance(double dt_h);
  bool offline(int i) const { return offline_[static_cast<size_t>(i)] != 0; }

 private:
  double fraction_, mean_hours_;
  env::Rng rng_;
  std::vector<char> offline_;
};

// One controller step per simulated second, at most the problem's episode length per step:
// min(max(1, round(step_s)), episode_steps).
int default_control_steps(double step_s, int episode_steps);
// The number of time steps in the options' period (hours x 3600 / step_s, rounded); throws
// Error for a period or step that is not positive, or a period not a whole number of steps.
long long simulation_steps(const SimulationOptions& o);

// What a step hands its observer: the environment at the step's measured state.
struct SimulationStep {
  long long index = 0;  // 1..steps
  double hours = 0;     // the clock: hours since the data's start
  bool failed = false;  // the power flow failed (the env keeps its last valid state)
  double source_kw = 0, losses_kw = 0;
  double cloud_factor = 1;
  const env::PvEnv* env = nullptr;
  const std::vector<int>* taps = nullptr;  // per RegControl: its tap position now
};
using SimulationObserver = std::function<void(const SimulationStep&)>;

struct SimulationResult {
  std::string controller;
  int agents = 0;
  long long steps_planned = 0;
  int control_steps = 0;
  SeriesFigures figures;
  std::vector<std::string> regcontrols, capacitors;  // names, as figures' counts
  bool stopped = false;                              // progress() asked to stop
  double end_hours = 0;                              // the clock at the last step taken
  double wall_s = 0;
};

// Runs `controller` (design() once, then reset() at the start) on `env` over the period.
// Throws Error for bad options and when the start does not solve; a later failed step is
// counted, not thrown.
SimulationResult simulate(env::PvEnv* env, Controller* controller, const SimulationOptions& o,
                          const SimulationObserver& on_step = {});

}  // namespace gridrl::control
