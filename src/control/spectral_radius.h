// The spectral radius of a closed loop's linearized step matrix (stability.h), leaving out the
// neutral modes of integrators.
//
// The dense eigensolver costs O(n^3): 5.5 s per episode on IEEE 8500-Node's 1,177 agents with
// Eigen's, about a tenth of that with LAPACK's, every episode of every controller evaluated. Only
// the largest eigenvalues matter, so large matrices go to an implicitly restarted Arnoldi method
// (Spectra, Debian libspectra-dev: O(n^2) per matrix-vector product, a few hundred of them), which
// agrees with the dense solver to rounding; it falls back to the dense solver when it does not
// converge or finds only neutral modes.
#pragma once

#include <Eigen/Dense>

namespace gridrl::control {

// An eigenvalue within this of 1 (relative to the largest one) belongs to a mode the voltages
// do not see: integrators whose combined change moves no agent's measure (several inverters
// on one bus trading Q). Such a mode neither grows nor decays, so it is neutral, not
// unstable, and it is left out of the radius.
inline constexpr double kNeutralTolerance = 1e-9;

// Below this size the dense solver is fast (0.01 s at 200) and gives every eigenvalue.
inline constexpr Eigen::Index kArnoldiMinSize = 200;

enum class EigenMethod { kAuto, kDense, kArnoldi };

// Every eigenvalue of m (order unspecified): LAPACK's dgeev without eigenvectors (blocked
// Hessenberg reduction and multishift QR; 1.3 s at n = 1,177 where Eigen's EigenSolver took
// 12 s, both on one core), Eigen's EigenSolver where LAPACK reports no convergence. The two
// agree to rounding (~1e-14 relative).
Eigen::VectorXcd dense_eigenvalues(const Eigen::MatrixXd& m);

// max |lambda + shift| over the eigenvalues lambda of m, leaving out the neutral modes
// (lambda + shift == 1) when skip_neutral. kAuto: Arnoldi from kArnoldiMinSize on.
double max_abs_eigenvalue(const Eigen::MatrixXd& m, double shift, bool skip_neutral,
                          EigenMethod method = EigenMethod::kAuto);

}  // namespace gridrl::control
