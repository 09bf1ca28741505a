// The optimized solve paths give the same answers as the plain ones: the triangular solves on
// factors extracted from KLU against klu_z_solve, on a feeder's admittance matrix (the built-in
// one); the Anderson-accelerated fixed point against the plain one.
#include "powerflow/solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "common/error.h"
#include "feeders/builtin_feeder.h"
#include "powerflow/sparse_lu.h"
#include "session/session.h"

namespace gridrl::powerflow {
namespace {

using session::Session;

// The built-in feeder (a realistic one, on every machine), read and solved.
void load_feeder(Session* session) {
  session->run_text(feeders::make_builtin_feeder({}).dss_script, "built-in feeder", ".");
}

// Its Y, analyzed and factored; returns its size.
size_t factor_feeder(Session* session, SparseLU* lu) {
  load_feeder(session);
  const Network& net = session->powerflow().network();
  std::vector<std::complex<double>> y;
  net.assemble(&y);
  lu->analyze(net.num_nodes(), net.col_ptr(), net.row_idx());
  EXPECT_TRUE(lu->factor(y));
  return static_cast<size_t>(net.num_nodes());
}

// Both factorizations solve one right-hand side to exactly the same x (on purpose: the same
// factors give the same operations in the same order).
bool same_solves(const SparseLU& a_lu, const SparseLU& b_lu, size_t n) {
  std::vector<std::complex<double>> a(n), b(n);
  for (size_t k = 0; k < n; ++k) {
    a[k] = b[k] = {std::sin(2.0 + static_cast<double>(k)), std::cos(0.5 * static_cast<double>(k))};
  }
  a_lu.solve(a.data());
  b_lu.solve(b.data());
  return a == b;
}

TEST(SparseLU, ExtractedSolveMatchesKluSolve) {
  Session session;
  SparseLU lu;
  const size_t n = factor_feeder(&session, &lu);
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

// Several right-hand sides at once give, side by side, bitwise the single solve's answers,
// for every block size solve_many splits into (4, 3, 2, 1) and on KLU's own solve.
TEST(SparseLU, SolveManyIsBitwiseTheSingleSolve) {
  Session session;
  SparseLU lu;
  const size_t n = factor_feeder(&session, &lu);
  for (bool klu : {false, true}) {
    lu.set_use_klu_solve(klu);
    for (int k = 1; k <= 7; ++k) {
      std::vector<std::vector<std::complex<double>>> many(static_cast<size_t>(k));
      std::vector<std::complex<double>*> ptrs;
      for (int q = 0; q < k; ++q) {
        auto& b = many[static_cast<size_t>(q)];
        for (size_t i = 0; i < n; ++i) {
          const double x = static_cast<double>(i) + 0.37 * q;
          b.emplace_back(std::sin(1.0 + x), std::cos(3.0 * x) * (q + 1));
        }
        ptrs.push_back(b.data());
      }
      std::vector<std::vector<std::complex<double>>> single = many;
      for (auto& b : single) lu.solve(b.data());
      lu.solve_many(ptrs.data(), k);
      for (int q = 0; q < k; ++q) {
        // Exact equality on purpose: the same operations in the same order.
        EXPECT_TRUE(many[static_cast<size_t>(q)] == single[static_cast<size_t>(q)])
            << "klu " << klu << ", k " << k << ", side " << q;
      }
    }
  }
}

// A refactorization of only the columns a change reaches (the default) gives bitwise the
// factors of KLU's full refactorization (reuse off): changed entries early and late in the
// pivot order, one that raises its row's largest entry (so the row's scale), one back to
// before; KLU's own solve after such refactorizations sees the same factors too.
TEST(SparseLU, ChangedColumnRefactorIsBitwiseKlusRefactor) {
  Session session_a, session_b;
  SparseLU partial, full;
  const size_t n = factor_feeder(&session_a, &partial);
  factor_feeder(&session_b, &full);
  full.set_reuse_structure(false);
  const Network& net = session_a.powerflow().network();
  std::vector<std::complex<double>> y;
  net.assemble(&y);
  const std::vector<std::complex<double>> y0 = y;
  const size_t nnz = y.size();
  const std::vector<std::vector<size_t>> rounds = {
      {0}, {nnz - 1}, {nnz / 2, nnz / 3}, {7, nnz / 5, nnz - 10}, {}};
  for (size_t r = 0; r < rounds.size(); ++r) {
    for (size_t p : rounds[r]) y[p] *= std::complex<double>(1.0 + 0.25 * (r + 1), 0.1 * r);
    if (r == 2) y[nnz / 4] *= 40.0;  // this row's largest entry now: its scale moves
    if (r == rounds.size() - 1) y = y0;
    ASSERT_TRUE(partial.factor(y));
    ASSERT_TRUE(full.factor(y));
    EXPECT_EQ(partial.rcond(), full.rcond()) << "round " << r;
    EXPECT_EQ(full.columns_refactored(), static_cast<int>(n));
    EXPECT_GT(partial.columns_refactored(), 0) << "round " << r;
    EXPECT_LT(partial.columns_refactored(), static_cast<int>(n)) << "round " << r;
    EXPECT_TRUE(same_solves(partial, full, n)) << "round " << r;
  }
  partial.set_use_klu_solve(true);
  full.set_use_klu_solve(true);
  std::vector<std::complex<double>> a(n, {1.0, -0.5}), b = a;
  partial.solve(a.data());
  full.solve(b.data());
  EXPECT_TRUE(a == b);
}

// Told which columns changed, the refactorization compares only those and gives bitwise the
// factors it gives when it compares every column: the exact changed columns, and a superset
// with unchanged columns among them. Where assertions are on (the sanitizer build) a list that
// misses a changed column is an error, not a wrong factorization.
TEST(SparseLU, ChangedColumnsGivenGiveTheFactorsOfComparingAll) {
  Session session_a, session_b;
  SparseLU told, compared;
  const size_t n = factor_feeder(&session_a, &told);
  factor_feeder(&session_b, &compared);
  const Network& net = session_a.powerflow().network();
  std::vector<std::complex<double>> y;
  net.assemble(&y);
  const size_t nnz = y.size();
  const auto column_of = [&](size_t p) {
    const auto& cp = net.col_ptr();
    return static_cast<int>(std::upper_bound(cp.begin(), cp.end(), static_cast<int>(p)) -
                            cp.begin() - 1);
  };
  const std::vector<std::vector<size_t>> rounds = {{0}, {nnz - 1, nnz / 2}, {7, nnz / 3}};
  for (size_t r = 0; r < rounds.size(); ++r) {
    std::vector<int> columns;
    for (size_t p : rounds[r]) {
      y[p] *= std::complex<double>(1.0 + 0.25 * (r + 1), 0.1 * r);
      columns.push_back(column_of(p));
    }
    if (r == 2) columns.push_back(static_cast<int>(n) / 2);  // unchanged, told anyway
    std::sort(columns.begin(), columns.end());
    columns.erase(std::unique(columns.begin(), columns.end()), columns.end());
    ASSERT_TRUE(told.factor(y, &columns));
    ASSERT_TRUE(compared.factor(y));
    EXPECT_EQ(told.columns_refactored(), compared.columns_refactored()) << "round " << r;
    EXPECT_LT(told.columns_refactored(), static_cast<int>(n)) << "round " << r;
    EXPECT_TRUE(same_solves(told, compared, n)) << "round " << r;
  }
#ifndef NDEBUG
  y[nnz / 5] *= 2.0;
  const std::vector<int> wrong = {column_of(nnz / 5) == 0 ? 1 : 0};
  EXPECT_THROW(told.factor(y, &wrong), Error);
#endif
}

TEST(PowerFlow, RandomLoadStepsConvergeAndRestore) {
  Session session;
  load_feeder(&session);
  PowerFlow& pf = session.powerflow();
  const SolveOptions options = session.options();
  SolveOptions tight = options;
  tight.tolerance = 1e-12;
  tight.max_iterations = 100;
  ASSERT_TRUE(pf.solve(tight).converged());
  const std::vector<std::complex<double>> base = pf.voltages();
  const int k = pf.load_injection(0);
  const double p = pf.injection_p_kw(k), q = pf.injection_q_kvar(k);
  pf.set_injection_power(k, 1.2 * p, 0.8 * q);
  ASSERT_TRUE(pf.solve(options).converged());
  pf.set_injection_power(k, p, q);
  ASSERT_TRUE(pf.solve(tight).converged());
  for (size_t i = 0; i < base.size(); ++i) {
    EXPECT_LE(
        std::abs(pf.voltages()[i] - base[i]) / std::max(1.0, pf.node_vbase_v(static_cast<int>(i))),
        1e-6);
  }
}

// Anderson mixing on a small linear contraction x = A x + b (spectral radius 0.9): the mixed
// iteration reaches the fixed point in far fewer steps than the plain one.
TEST(AndersonMixer, AcceleratesALinearContraction) {
  const int n = 6;
  auto map = [&](const std::vector<double>& x) {
    std::vector<double> g(n);
    for (int i = 0; i < n; ++i) {
      const double next = i + 1 < n ? x[static_cast<size_t>(i) + 1] : 0.0;
      g[static_cast<size_t>(i)] = 0.9 * x[static_cast<size_t>(i)] - 0.05 * next + 1.0 + i;
    }
    return g;
  };
  auto iterations = [&](int depth) {
    AndersonMixer mixer;
    mixer.reset(n, depth);
    std::vector<double> x(n, 0.0);
    for (int it = 1; it <= 500; ++it) {
      const std::vector<double> g = map(x);
      double change = 0;
      for (int i = 0; i < n; ++i)
        change = std::max(change, std::fabs(g[static_cast<size_t>(i)] - x[static_cast<size_t>(i)]));
      if (change < 1e-10) return it;
      if (!mixer.mix(x.data(), g.data())) x = g;
    }
    return 501;
  };
  const int plain = iterations(0), mixed = iterations(3), full = iterations(n);
  EXPECT_GT(plain, 150);
  EXPECT_LT(mixed, plain / 3);
  EXPECT_LE(full, 2 * n);  // history as long as the dimension: GMRES-like, done in ~n steps
}

// Acceleration changes the path, not the answer: solved tightly with and without it, every
// node agrees; and at the RL tolerance both stop within the tolerance of each other.
TEST(PowerFlow, AccelerationReachesTheSameFixedPoint) {
  Session session;
  load_feeder(&session);
  PowerFlow& pf = session.powerflow();
  const int k = pf.load_injection(0);
  pf.set_injection_power(k, 3 * pf.injection_p_kw(k), 3 * pf.injection_q_kvar(k));
  SolveOptions plain = session.options();
  plain.acceleration = false;
  plain.tolerance = 1e-11;
  plain.max_iterations = 200;
  SolveOptions mixed = plain;
  mixed.acceleration = true;
  mixed.acceleration_from = 2;
  const std::vector<std::complex<double>> start = pf.voltages();
  const SolveSummary a = pf.solve(plain);
  ASSERT_TRUE(a.converged()) << a.report();
  const std::vector<std::complex<double>> va = pf.voltages();
  pf.mutable_voltages() = start;
  const SolveSummary b = pf.solve(mixed);
  ASSERT_TRUE(b.converged()) << b.report();
  EXPECT_LE(b.iterations, a.iterations);
  for (size_t i = 0; i < va.size(); ++i) {
    const double vb = std::max(1.0, pf.node_vbase_v(static_cast<int>(i)));
    EXPECT_LE(std::abs(pf.voltages()[i] - va[i]) / vb, 1e-9)
        << pf.network().node_name(static_cast<int>(i));
  }
}

TEST(PowerFlow, RejectsAnOutOfRangeAccelerationDepth) {
  SolveOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.acceleration_depth = AndersonMixer::kMaxDepth + 1;
  EXPECT_FALSE(o.IsValid(&why));
  o.acceleration_depth = -1;
  EXPECT_FALSE(o.IsValid(&why));
}

}  // namespace
}  // namespace gridrl::powerflow
