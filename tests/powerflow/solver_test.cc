// The optimized solve paths give the same answers as the plain ones: the triangular solves on
// factors extracted from KLU against klu_z_solve, on a real feeder's admittance matrix.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "powerflow/session.h"
#include "powerflow/sparse_lu.h"

namespace gridrl::powerflow {
namespace {

const std::string kIowa =
    std::string(GRIDRL_SOURCE_DIR) + "/../shared/data/iowa240/opendss/Master.dss";

TEST(SparseLU, ExtractedSolveMatchesKluSolve) {
  Session session;
  session.run_file(kIowa);
  const Network& net = session.powerflow().network();
  std::vector<std::complex<double>> y;
  net.assemble(&y);
  SparseLU lu;
  lu.analyze(net.num_nodes(), net.col_ptr(), net.row_idx());
  ASSERT_TRUE(lu.factor(y));
  const size_t n = static_cast<size_t>(net.num_nodes());
  std::vector<std::complex<double>> a(n), b(n);
  for (size_t k = 0; k < n; ++k) {
    a[k] = b[k] = std::complex<double>(std::sin(1.0 + static_cast<double>(k)),
                                       std::cos(3.0 * static_cast<double>(k)));
  }
  lu.solve(a.data());
  lu.set_use_klu_solve(true);
  lu.solve(b.data());
  double diff = 0, scale = 0;
  for (size_t k = 0; k < n; ++k) {
    diff = std::max(diff, std::abs(a[k] - b[k]));
    scale = std::max(scale, std::abs(b[k]));
  }
  EXPECT_LE(diff, 1e-12 * scale);
}

TEST(PowerFlow, RandomLoadStepsConvergeAndRestore) {
  Session session;
  session.run_file(kIowa);
  PowerFlow& pf = session.powerflow();
  const std::vector<std::complex<double>> base = pf.voltages();
  const SolveOptions options = session.options();
  const int k = pf.load_injection(0);
  const double p = pf.injection_p_kw(k), q = pf.injection_q_kvar(k);
  pf.set_injection_power(k, 1.2 * p, 0.8 * q);
  ASSERT_TRUE(pf.solve(options).converged());
  pf.set_injection_power(k, p, q);
  SolveOptions tight = options;
  tight.tolerance = 1e-12;
  tight.max_iterations = 100;
  ASSERT_TRUE(pf.solve(tight).converged());
  for (size_t i = 0; i < base.size(); ++i) {
    EXPECT_LE(
        std::abs(pf.voltages()[i] - base[i]) / std::max(1.0, pf.node_vbase_v(static_cast<int>(i))),
        1e-6);
  }
}

}  // namespace
}  // namespace gridrl::powerflow
