#include "control/spectral_radius.h"

#include <Spectra/GenEigsSolver.h>
#include <Spectra/MatOp/DenseGenMatProd.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <optional>
#include <stdexcept>
#include <vector>

// LAPACK (Debian liblapack-dev; OpenBLAS's where libopenblas0 is installed).
extern "C" void dgeev_(const char* jobvl, const char* jobvr, const int* n, double* a,
                       const int* lda, double* wr, double* wi, double* vl, const int* ldvl,
                       double* vr, const int* ldvr, double* work, const int* lwork, int* info);

namespace gridrl::control {

Eigen::VectorXcd dense_eigenvalues(const Eigen::MatrixXd& m) {
  const int n = static_cast<int>(m.rows());
  if (n == 0) return Eigen::VectorXcd();
  Eigen::MatrixXd a = m;  // dgeev overwrites its matrix
  std::vector<double> wr(static_cast<size_t>(n)), wi(static_cast<size_t>(n));
  double no_vectors = 0, work_size = 0;
  const int one = 1;
  int lwork = -1, info = 0;
  dgeev_("N", "N", &n, a.data(), &n, wr.data(), wi.data(), &no_vectors, &one, &no_vectors, &one,
         &work_size, &lwork, &info);
  if (info == 0) {
    lwork = static_cast<int>(work_size);
    std::vector<double> work(static_cast<size_t>(std::max(lwork, 1)));
    dgeev_("N", "N", &n, a.data(), &n, wr.data(), wi.data(), &no_vectors, &one, &no_vectors, &one,
           work.data(), &lwork, &info);
  }
  if (info != 0) return Eigen::EigenSolver<Eigen::MatrixXd>(m, false).eigenvalues();
  Eigen::VectorXcd ev(n);
  for (int k = 0; k < n; ++k) ev[k] = {wr[static_cast<size_t>(k)], wi[static_cast<size_t>(k)]};
  return ev;
}

namespace {

// The largest |mu| over the eigenvalues mu given, leaving out those within `neutral` of 1.
// Empty when every one is neutral.
std::optional<double> largest_non_neutral(const Eigen::VectorXcd& mu, double neutral,
                                          bool skip_neutral) {
  std::optional<double> rho;
  for (Eigen::Index k = 0; k < mu.size(); ++k) {
    if (skip_neutral && std::abs(mu[k] - 1.0) <= neutral) continue;
    rho = std::max(rho.value_or(0.0), std::abs(mu[k]));
  }
  return rho;
}

double dense(const Eigen::MatrixXd& m, double shift, bool skip_neutral) {
  const Eigen::VectorXcd ev = dense_eigenvalues(m);
  double scale = 0;
  for (Eigen::Index k = 0; k < ev.size(); ++k) scale = std::max(scale, std::abs(ev[k]));
  const Eigen::VectorXcd mu = ev.array() + shift;
  return largest_non_neutral(mu, kNeutralTolerance * std::max(scale, 1.0), skip_neutral)
      .value_or(0.0);
}

// The largest eigenvalues of m + shift I by Arnoldi, more of them while all those found are
// neutral; empty when it does not converge (or would need nearly all of them). Spectra throws
// when its Schur step fails, as on a Krylov space that collapses (m of rank 1).
std::optional<double> arnoldi_or_throw(const Eigen::MatrixXd& m, double shift, bool skip_neutral) {
  const Eigen::Index n = m.rows();
  Eigen::MatrixXd shifted = m;
  shifted.diagonal().array() += shift;
  Spectra::DenseGenMatProd<double> op(shifted);
  for (Eigen::Index nev = 6; 2 * nev + 1 < n; nev *= 4) {
    Spectra::GenEigsSolver<Spectra::DenseGenMatProd<double>> solver(op, nev, 2 * nev + 8);
    solver.init();
    solver.compute(Spectra::SortRule::LargestMagn, 1000, 1e-12);
    if (solver.info() != Spectra::CompInfo::Successful) return std::nullopt;
    const Eigen::VectorXcd mu = solver.eigenvalues();
    // The dense solver's tolerance is relative to the largest |eigenvalue of m|; |shift| more
    // than the largest of m + shift I bounds it (the tolerance only has to separate 1 from
    // the rest, so the bound is as good).
    double scale = 0;
    for (Eigen::Index k = 0; k < mu.size(); ++k) scale = std::max(scale, std::abs(mu[k]));
    scale += std::fabs(shift);
    const std::optional<double> rho =
        largest_non_neutral(mu, kNeutralTolerance * std::max(scale, 1.0), skip_neutral);
    if (rho) return rho;
  }
  return std::nullopt;
}

// arnoldi_or_throw, empty where Spectra gives up.
std::optional<double> arnoldi(const Eigen::MatrixXd& m, double shift, bool skip_neutral) {
  try {
    return arnoldi_or_throw(m, shift, skip_neutral);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

double max_abs_eigenvalue(const Eigen::MatrixXd& m, double shift, bool skip_neutral,
                          EigenMethod method) {
  if (m.rows() == 0) return std::fabs(shift);
  // No feedback (a controller without slopes): every eigenvalue of m is 0, as dense() finds.
  if (m.isZero(0.0)) {
    return skip_neutral && std::fabs(shift - 1.0) <= kNeutralTolerance ? 0.0 : std::fabs(shift);
  }
  const bool large = m.rows() >= kArnoldiMinSize;
  if (method == EigenMethod::kArnoldi || (method == EigenMethod::kAuto && large)) {
    if (const std::optional<double> rho = arnoldi(m, shift, skip_neutral)) return *rho;
  }
  return dense(m, shift, skip_neutral);
}

}  // namespace gridrl::control
