// The oracle: the setpoints that maximize one step's global reward (docs/problem.md) with full
// information — every load, every p_env, the frozen regulator taps — subject to the exact
// three-phase power flow and each inverter's limits (0 <= P <= p_env, P^2 + Q^2 <= S^2; P at
// p_env under --q-only). A yardstick for every controller (docs/oracle.md), not a controller
// to deploy.
//
// Method: sequential linear programming with a trust region. At the present setpoints x the
// engine's power flow gives the agents' voltages V(x) and, from its exact linearization at x
// (powerflow/linearization.h: one factorization and a transpose solve per agent), their
// sensitivities dV/dx (or, as the tests' reference, finite differences: a solve per setpoint). The
// step's reward is piecewise linear in V and P, so with V linearized the best step within a box
// |dx_i| <= r S_i is a linear program (solved with CLP, linear_program.h); the circle P^2 + Q^2 <=
// S^2 enters as tangent cuts added where the LP's answer leaves it. The step is kept when the exact
// power flow at the new (projected) setpoints gains at least a tenth of the LP's predicted gain,
// and the radius follows the agreement. Each linearization's LP is warm-started from the last
// one's basis (with its tight cuts), which on 8500-Node turns ~1,200 simplex pivots per LP
// into a few hundred or fewer. It stops when the predicted gain is below
// `stationarity_gain`: no step of the linearized problem improves the reward, a stationary
// point of the exact one. Every reward and voltage it reports is the exact power flow's.
#pragma once

#include <string>
#include <vector>

#include "env/pv_env.h"

namespace gridrl::oracle {

struct OracleOptions {
  double probe_tolerance_pu = 1e-10;  // power-flow tolerance of every oracle solve
  // The voltages are kept this far inside 1 +- delta: the environment's own power flow solves
  // to its tolerance (1e-4 pu by default), and a voltage on the band's edge would read as
  // outside about half the time. The reward the margin costs is reported in docs/oracle.md.
  double band_margin_pu = 1e-4;
  // Sensitivities from the power flow's exact linearization (one solve per LP step); off:
  // forward differences, one power flow per setpoint (the reference the tests hold it to).
  bool exact_sensitivities = true;
  double sensitivity_step = 1e-4;  // finite-difference step, fraction of S_i
  double initial_radius = 0.25;    // trust region, fraction of S_i
  double max_radius = 2.0;
  double min_radius = 1e-8;  // stops when rejected steps shrink it below this
  // Stops when the LP predicts less reward gain than this. CLP meets rows and bounds to its
  // feasibility tolerance (1e-7, scaled), which on 8500-Node's 1,177 band rows leaves a predicted
  // gain of a few 1e-8 that no step realizes.
  double stationarity_gain = 1e-7;
  int max_iterations = 200;  // LP steps (kept or not)
  int max_cut_rounds = 50;   // LP re-solves per step while adding circle cuts
  // Each new linearization's LP starts from the last one's basis, with the circle cuts it held
  // tight; off: from a slack basis, without cuts (the tests' reference: same optimum).
  bool carry_basis = true;
};

struct StepOptimum {
  std::vector<double> p_kw, q_kvar;  // the setpoints, within the limits
  std::vector<double> v_pu;          // the agents' voltages there (exact power flow)
  double reward = 0;                 // the step's global reward there
  double start_reward = 0;           // at the start (MPPT, unity power factor)
  int iterations = 0;                // LP steps
  int accepted = 0;                  // ... of which kept
  long long power_flows = 0;         // exact solves (sensitivities included)
  bool stationary = false;           // stopped by the stationarity test
  std::string stop_reason;
};

// The optimum for the environment's present episode (its loads, p_env and taps). The
// environment is left exactly as it was. Throws Error when the power flow fails at the start.
StepOptimum optimize_step(env::PvEnv* env, const OracleOptions& options = {});

}  // namespace gridrl::oracle
