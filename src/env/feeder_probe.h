// What-if power flows and voltage sensitivities on an environment's feeder, for what sees the
// whole feeder (the oracle, the stability certificate, the rules' gain design, the neighbour
// coupling) rather than one agent's measurement. Each leaves the environment exactly as it
// found it; PvEnv itself is only the control problem's API.
//
//   FeederProbe probe(&env);
//   probe.probe(p_kw, q_kvar, 1e-10, v_pu, &reward);   // the reward of other setpoints
//   VoltageSensitivities x = probe.sensitivities_now(); // dV/dP, dV/dQ at the present state
#pragma once

#include <vector>

#include "env/pv_env.h"

namespace gridrl::env {

// The agents' voltage sensitivities at one state, from the power flow's exact linearization
// (powerflow/linearization.h): dv_dp[i * n + j] = dV_i / d(P_j / S_j) and dv_dq likewise for
// Q_j, in pu per pu of agent j's rating (P and Q injected).
struct VoltageSensitivities {
  int n = 0;
  std::vector<double> dv_dp, dv_dq;
  double dv_dq_at(int i, int j) const { return dv_dq[static_cast<size_t>(i * n + j)]; }
};

class FeederProbe {
 public:
  explicit FeederProbe(PvEnv* env) : env_(env) {}

  // A what-if power flow: the agents' voltages (pu, into v_pu) and the global reward the state
  // would have with these setpoints in place of the present ones, solved to `tolerance` (pu).
  // The setpoints are used as given: the caller keeps them within the inverter limits.
  // Everything is left exactly as it was, the power flow's voltages included, so what follows
  // does not depend on a probe. False when the power flow does not converge (v_pu and reward
  // are then not written). With `sensitivities`, also the exact voltage sensitivities at that
  // state (one factorization and one transpose solve per agent; throws Error if the Jacobian is
  // singular).
  bool probe(const double* p_kw, const double* q_kvar, double tolerance, double* v_pu,
             double* reward, VoltageSensitivities* sensitivities = nullptr);
  // The exact sensitivities at the present setpoints (solved to 1e-10 pu; the state is left
  // as it was). Throws Error when that power flow fails.
  VoltageSensitivities sensitivities_now();
  // How much each agent's reactive power moves the others' voltages at the present state:
  // row i holds dV_j / d(Q_i / S_i) in pu for every agent j (a 1% of S_i probe of Q_i, one
  // power flow per agent; the present state is solved again after). The setpoints and the
  // observation are left as they were. Throws Error when a probe's power flow fails.
  std::vector<double> voltage_sensitivity();

 private:
  void linearize(VoltageSensitivities* out) const;  // at the power flow's present voltages

  static constexpr int kProbeMaxIterations = 100;  // a tight probe may need more than a step
  PvEnv* env_;
  std::vector<powerflow::cplx> saved_voltages_;  // probe(): the voltages to restore
};

}  // namespace gridrl::env
