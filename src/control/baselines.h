// The controllers utilities run today, acting through the same environment step as the
// learned policy so that all are compared on identical scenarios:
//   none              MPPT, unity power factor
//   voltvar           proportional IEEE 1547 Volt-VAR: Q = S q(V)
//   voltvar-integral  incremental Volt-VAR: Q moves each step toward driving V into the
//                     curve's dead band [v2, v3] (integral action, zero steady-state error
//                     while Q lasts)
//   voltvar-stable    the same law with each inverter's gain chosen from the feeder's
//                     sensitivities so that the closed loop is stable (stability.h): gain_j =
//                     min(integral_gain, stable_gain_budget / c_j), c_j = sum_i |dV_i/dQ_j|
//   voltwatt          IEEE 1547 Volt-Watt cap on P, Q = 0
//   voltvar-voltwatt  both
// Priority decides who yields when P^2 + Q^2 would exceed S^2: reactive priority (1547's
// usual setting) curtails P to make room for Q; active priority limits Q.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "control/curves.h"
#include "control/stability.h"
#include "env/feeder_probe.h"
#include "env/pv_env.h"

namespace gridrl::control {

enum class Priority { kReactive, kActive };

struct BaselineOptions {
  VoltVarCurve volt_var;
  VoltWattCurve volt_watt;
  Priority priority = Priority::kReactive;
  double integral_gain = 5.0;      // voltvar-integral: Q change per step = gain S (V error)
  double integral_max_step = 0.2;  // ... at most this fraction of S per step
  // voltvar-stable: the bound on the eigenvalues of X_Q G its gains keep (below 2 the
  // incremental loop is stable when those eigenvalues are real and positive; 1 is deadbeat
  // for a common-mode error).
  double stable_gain_budget = 1.0;
};

// A local controller: each inverter's setpoints depend only on its own measurements.
class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string name() const = 0;
  // Called once before the first episode, with design-time access to the feeder (a rule
  // whose gains come from the feeder's sensitivities computes them here).
  virtual void design(env::PvEnv* env) { (void)env; }
  // Called after env.reset().
  virtual void reset(const env::PvEnv& env) { (void)env; }
  // Called in runs over time (simulation.h) when the loads, the sun and the taps have moved
  // on, before the controller's steps at the new conditions. A local rule or policy needs
  // nothing (its state is the setpoints the environment carries); the oracle solves anew.
  virtual void conditions_changed(const env::PvEnv& env) { (void)env; }
  // The law linearized at its steepest, per agent (stability.h); false when the controller
  // cannot say (the oracle: it is not a local feedback law).
  virtual bool loop_slopes(const env::PvEnv& env, LoopSlopes* out) const {
    (void)env;
    (void)out;
    return false;
  }
  // Setpoints for the next step (kW, kvar injected), one per agent.
  virtual void act(const env::PvEnv& env, double* p_kw, double* q_kvar) = 0;
  // Learned policies act through the environment's integral controller instead: they
  // return true here and fill 2 actions per agent in act_incremental().
  virtual bool incremental() const { return false; }
  virtual void act_incremental(const env::PvEnv& env, double* actions) {
    (void)env;
    (void)actions;
  }
};

// Throws Error for an unknown name (listing the known ones).
std::unique_ptr<Controller> make_baseline(const std::string& name, const BaselineOptions& options);
std::vector<std::string> baseline_names();
Priority parse_priority(const std::string& text);

// voltvar-stable's gains (pu of S per pu of voltage error), one per agent: min(rule_gain,
// budget / c_j) with c_j the column sums of X_Q (q_column_sums).
std::vector<double> stable_integral_gains(const env::VoltageSensitivities& x, double rule_gain,
                                          double budget);
// The state voltvar-stable designs its gains at: the environment reset with `seed`, every
// inverter off (P = Q = 0), exact sensitivities there. The environment is left reset.
env::VoltageSensitivities design_sensitivities(env::PvEnv* env, std::uint64_t seed = 0);

}  // namespace gridrl::control
