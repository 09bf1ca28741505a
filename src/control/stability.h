// The stability certificate of a local controller on a feeder (docs/stability.md).
//
// Each agent's law, linearized where it is steepest, maps its own last setpoints and its own
// voltage to its next setpoints; z_i = (P_i / S_i, Q_i / S_i):
//   z_i(t) = A_i z_i(t-1) + b_i V_i(t) + const,   V(t) = V0 + X_P P(t-1) + X_Q Q(t-1)
// with X = dV/dz the feeder's exact sensitivities (PvEnv::sensitivities_now). The closed
// loop's map z(t-1) -> z(t) has the Jacobian M = A + B X; it settles from any small
// disturbance when the spectral radius rho(M) < 1, and a controller with rho(M) > 1 at a
// state oscillates there with a growing amplitude until its limits stop it. An incremental
// law dQ = -g(V) has A = I and b = -g': rho(I - X G), the classic condition.
//
// The slopes are each law's steepest (its gain, not its slope where it happens to sit: an
// integral rule inside its dead band has slope 0 but leaves it at the first disturbance), and
// the step limits and saturations are ignored: a linearized worst case, not a proof for the
// nonlinear loop.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "env/feeder_probe.h"
#include "env/pv_env.h"

namespace gridrl::control {

// Per agent i: memory[4 i .. 4 i + 3] = dP/dP_prev, dP/dQ_prev, dQ/dP_prev, dQ/dQ_prev and
// per_v[2 i], per_v[2 i + 1] = dP/dV, dQ/dV (pu of S per pu of voltage).
struct LoopSlopes {
  std::vector<double> memory, per_v;
  explicit LoopSlopes(int n = 0)
      : memory(static_cast<size_t>(4 * n), 0.0), per_v(static_cast<size_t>(2 * n), 0.0) {}
  int agents() const { return static_cast<int>(per_v.size() / 2); }
  // An incremental law on Q alone: Q integrates, dQ/dV = -gain.
  void set_integral_q(int i, double gain_pu);
  // Whether any slope reads the voltage: without, the loop does not go through the feeder.
  bool reads_voltage() const;
};

// A local incremental policy's slopes, measured: `mean_action(obs, actions)` maps the
// environment's observations (per agent s_P, s_V) to its deterministic actions (per agent a_P,
// a_Q, applied as increments of dp_max_frac and dq_max_frac of S). Every agent's voltage is
// swept over 0.85-1.15 pu in steps of 0.005 pu at once, so the policy must be local (each
// agent's action a function of its own observation); the steepest slope of each action is
// taken, and the memory from d(action)/d(s_P) at the present observation.
using MeanAction = std::function<void(const double* observation, double* actions)>;
LoopSlopes incremental_policy_slopes(const env::PvEnv& env, const MeanAction& mean_action);

// rho(A + B X). The rows of setpoints that are constant (no memory, no voltage slope) add an
// eigenvalue 0 and are dropped; when every other channel integrates (A = I on it, no cross
// terms) or has no memory (A = 0), the 2n x 2n problem reduces to n x n: rho = max |c + eig(X B)|
// with c = 1 or 0 (the modes of several integrators per agent that the voltages do not see
// keep eigenvalue c and are left out). Modes of integrators with eigenvalue 1 (to 1e-9
// relative) are neutral, not unstable: integrators whose combined change no agent's voltage
// sees, such as several inverters on one bus trading Q; they are left out too. `x` may be
// empty when no slope reads the voltage (it is not used then). Throws Error for mismatched
// sizes.
double loop_spectral_radius(const LoopSlopes& slopes, const env::VoltageSensitivities& x);

// Per agent j, how far its own full-rating Q moves the agents' voltages: sum_i |dV_i/dQ_j|
// (pu per pu of S_j), the column sums of X_Q. A gain g_j <= gamma / c_j for every j bounds the
// eigenvalues of X_Q G by gamma (the matrix 1-norm).
std::vector<double> q_column_sums(const env::VoltageSensitivities& x);
// The same for active power: sum_i |dV_i/dP_j|, the column sums of X_P.
std::vector<double> p_column_sums(const env::VoltageSensitivities& x);

// Gains designed for stability sit at this fraction of the stability edge of their worst mode
// at the design state: 0.5 is where that mode decays fastest, and it leaves room for the
// operating points of the episodes, whose sensitivities differ from the design state's.
inline constexpr double kStableGainMargin = 0.5;

// The largest factor alpha <= 1 such that integral laws with gains alpha * gains stay inside
// the stability region with a margin: every mode mu of X_Q diag(q_gains) + X_P diag(p_gains)
// (p_gains empty: no P channel; left out: the neutral modes, |mu| ~ 0) has |1 - alpha mu| < 1
// exactly when alpha < 2 Re(mu) / |mu|^2, and alpha is `margin` times the smallest such edge.
// Modes with Re(mu) <= 0 cannot be stabilized by positive gains and are left out of the choice
// (the certificate still reports them).
double stable_gain_scale(const env::VoltageSensitivities& x, const std::vector<double>& q_gains,
                         const std::vector<double>& p_gains, double margin);
// The edge itself: the factor on the gains at which the first mode leaves the unit circle,
// min 2 Re(mu) / |mu|^2 over the modes of X_Q diag(q_gains) + X_P diag(p_gains) (infinite when
// no mode can leave it).
double stability_edge(const env::VoltageSensitivities& x, const std::vector<double>& q_gains,
                      const std::vector<double>& p_gains);

// Worst and median of per-episode spectral radii (NaN where there were none).
struct CertificateSummary {
  int episodes = 0;
  double worst = 0, median = 0;
  bool stable() const { return episodes > 0 && worst < 1.0; }
};
CertificateSummary summarize_certificate(std::vector<double> radii);
// One line: "stable: rho worst 0.62, median 0.41 over 10 episodes", "UNSTABLE: ...", or
// "not available (...)".
std::string describe(const CertificateSummary& c);

}  // namespace gridrl::control
