// The loop's spectral radius (control/spectral_radius.h): the Arnoldi method large feeders get
// agrees with the dense eigensolver, on matrices shaped like a closed loop's step matrix
// I - X G (X a dense positive sensitivity matrix, G positive gains), stable and unstable, and
// with neutral modes of integrators (two agents sharing a bus: equal rows of X).
#include "control/spectral_radius.h"

#include <gtest/gtest.h>

#include <random>

namespace gridrl::control {
namespace {

// -X G for n agents (the loop's feedback part; the shift 1 adds the integrators' memory).
// With `pairs`, agents 2k and 2k+1 see the same voltage (equal rows and columns of X), so
// their opposite changes of Q form a neutral mode.
Eigen::MatrixXd feedback(int n, double gain, bool pairs, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Eigen::MatrixXd a(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) a(i, j) = u(rng);
  Eigen::MatrixXd x = a * a.transpose() / (static_cast<double>(n) * n);
  for (int i = 0; i < n; ++i) x(i, i) += 0.05 * u(rng);
  if (pairs) {
    for (int i = 0; i + 1 < n; i += 2) {
      x.row(i + 1) = x.row(i);
      x.col(i + 1) = x.col(i);
    }
  }
  Eigen::VectorXd g(n);
  for (int i = 0; i < n; ++i) g(i) = gain * (0.5 + u(rng));
  return -x * g.asDiagonal();
}

TEST(SpectralRadius, ArnoldiAgreesWithTheDenseSolver) {
  for (double gain : {0.5, 2.0, 20.0}) {
    for (bool pairs : {false, true}) {
      const Eigen::MatrixXd m = feedback(300, gain, pairs, 7);
      const double dense = max_abs_eigenvalue(m, 1.0, true, EigenMethod::kDense);
      const double arnoldi = max_abs_eigenvalue(m, 1.0, true, EigenMethod::kArnoldi);
      EXPECT_NEAR(arnoldi, dense, 1e-10 * dense) << "gain " << gain << " pairs " << pairs;
      // Without the shift (a rule with no memory) and without skipping.
      EXPECT_NEAR(max_abs_eigenvalue(m, 0.0, false, EigenMethod::kArnoldi),
                  max_abs_eigenvalue(m, 0.0, false, EigenMethod::kDense), 1e-10 * dense);
    }
  }
}

TEST(SpectralRadius, NeutralModesAreLeftOutAndSmallMatricesStayDense) {
  // Gains so small that every mode is within 1 of the shift: the neutral ones (exactly 1) are
  // the largest, the radius is the largest of the rest, below 1.
  const Eigen::MatrixXd m = feedback(300, 0.05, true, 3);
  const double with_neutral = max_abs_eigenvalue(m, 1.0, false, EigenMethod::kDense);
  const double rho = max_abs_eigenvalue(m, 1.0, true, EigenMethod::kArnoldi);
  EXPECT_NEAR(with_neutral, 1.0, 1e-9);
  EXPECT_LT(rho, 1.0);
  EXPECT_NEAR(rho, max_abs_eigenvalue(m, 1.0, true, EigenMethod::kDense), 1e-10);
  const Eigen::MatrixXd small = feedback(40, 2.0, false, 5);
  EXPECT_EQ(max_abs_eigenvalue(small, 1.0, true),
            max_abs_eigenvalue(small, 1.0, true, EigenMethod::kDense));
  EXPECT_EQ(max_abs_eigenvalue(Eigen::MatrixXd(0, 0), 1.0, true), 1.0);
}

TEST(SpectralRadius, LoopsWithoutFeedbackOrOfRankOneAreAnswered) {
  // No control (every slope 0: m = 0, the loop the identity) and one agent's feedback only
  // (rank 1): Arnoldi's Krylov space collapses (Spectra's Schur step can fail on it); the answer
  // is the dense solver's.
  const Eigen::MatrixXd none = Eigen::MatrixXd::Zero(300, 300);
  EXPECT_EQ(max_abs_eigenvalue(none, 1.0, true), 0.0);  // every mode neutral
  EXPECT_EQ(max_abs_eigenvalue(none, 1.0, false), 1.0);
  EXPECT_EQ(max_abs_eigenvalue(none, 1.0, false, EigenMethod::kArnoldi), 1.0);
  Eigen::MatrixXd one = Eigen::MatrixXd::Zero(300, 300);
  one.col(7) = -feedback(300, 3.0, false, 9).col(7);
  for (bool skip : {true, false}) {
    EXPECT_NEAR(max_abs_eigenvalue(one, 1.0, skip, EigenMethod::kArnoldi),
                max_abs_eigenvalue(one, 1.0, skip, EigenMethod::kDense), 1e-10)
        << (skip ? "neutral modes left out" : "all modes");
  }
}

}  // namespace
}  // namespace gridrl::control
