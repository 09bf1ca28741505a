// KLU factors Y; the repeated solves use our own triangular solves on factors extracted from
// KLU once per factorization.
//
// Why not klu_z_solve: the fixed-point iteration solves with the same factors 2-20 times per
// RL step, and the solve was ~55% of a step (perf, Iowa 240 and 8500-Node). klu_z_solve
// divides by U's diagonal with a scaled complex division on every solve, walks KLU's packed
// block storage, and applies the row scaling and both permutations in separate passes. The
// extracted form below keeps L and U in compressed rows (each row one dot product kept in
// registers), stores 1/U_kk, and folds the row scaling into the input permutation. Iowa 240
// step: ~56 -> ~47 us from this alone (docs/benchmarks.md).
#include <klu.h>

#include <string>

#include "common/error.h"
#include "common/log.h"
#include "powerflow/sparse_lu.h"

namespace gridrl::powerflow {
namespace {

// Compressed-row strictly-triangular part of L or U (interleaved re, im values).
struct Triangle {
  std::vector<int> row_ptr, col;
  std::vector<double> val;  // 2 per entry
};

// Converts one extracted compressed-column factor (split real and imaginary parts) to compressed
// rows without its diagonal; U's diagonal entries go to *diag (L's are 1).
Triangle to_rows(int n, const std::vector<int>& cp, const std::vector<int>& ri,
                 const std::vector<double>& x, const std::vector<double>& z,
                 std::vector<double>* diag) {
  Triangle t;
  t.row_ptr.assign(static_cast<size_t>(n) + 1, 0);
  for (int j = 0; j < n; ++j) {
    for (int p = cp[static_cast<size_t>(j)]; p < cp[static_cast<size_t>(j) + 1]; ++p) {
      if (ri[static_cast<size_t>(p)] != j)
        ++t.row_ptr[static_cast<size_t>(ri[static_cast<size_t>(p)]) + 1];
    }
  }
  for (int i = 0; i < n; ++i)
    t.row_ptr[static_cast<size_t>(i) + 1] += t.row_ptr[static_cast<size_t>(i)];
  t.col.resize(static_cast<size_t>(t.row_ptr.back()));
  t.val.resize(2 * t.col.size());
  std::vector<int> next(t.row_ptr.begin(), t.row_ptr.end() - 1);
  for (int j = 0; j < n; ++j) {
    for (int p = cp[static_cast<size_t>(j)]; p < cp[static_cast<size_t>(j) + 1]; ++p) {
      const int i = ri[static_cast<size_t>(p)];
      const double re = x[static_cast<size_t>(p)], im = z[static_cast<size_t>(p)];
      if (i == j) {
        if (diag) {
          (*diag)[2 * static_cast<size_t>(j)] = re;
          (*diag)[2 * static_cast<size_t>(j) + 1] = im;
        }
        continue;
      }
      const size_t q = static_cast<size_t>(next[static_cast<size_t>(i)]++);
      t.col[q] = j;
      t.val[2 * q] = re;
      t.val[2 * q + 1] = im;
    }
  }
  return t;
}

}  // namespace

struct SparseLU::Impl {
  int n = 0;
  std::vector<int> col_ptr, row_idx;
  klu_common common{};
  klu_symbolic* symbolic = nullptr;
  klu_numeric* numeric = nullptr;
  bool use_klu_solve = false;

  // Extracted factors: P (R \ A) Q = L U.
  bool extracted = false;
  Triangle lower, upper;
  std::vector<double> inv_diag;      // 1 / U_kk, interleaved
  std::vector<int> row_perm;         // P: permuted row k is original row row_perm[k]
  std::vector<double> row_scale;     // 1 / Rs of original row row_perm[k]
  std::vector<int> col_perm;         // Q: unknown k is original unknown col_perm[k]
  mutable std::vector<double> work;  // permuted right-hand side, interleaved

  ~Impl() {
    if (numeric) klu_z_free_numeric(&numeric, &common);
    if (symbolic) klu_free_symbolic(&symbolic, &common);
  }

  void extract();
  void solve_extracted(std::complex<double>* b) const;
};

void SparseLU::Impl::extract() {
  extracted = false;
  // One diagonal block only (btf off, see SparseLU()); otherwise keep KLU's own solve.
  if (symbolic->nblocks != 1 || numeric->nzoff != 0) return;
  const size_t nn = static_cast<size_t>(n);
  std::vector<int> lp(nn + 1), li(static_cast<size_t>(numeric->lnz));
  std::vector<int> up(nn + 1), ui(static_cast<size_t>(numeric->unz));
  // klu_z_extract fills L and U only when given split real and imaginary arrays.
  std::vector<double> lx(li.size()), lz(li.size()), ux(ui.size()), uz(ui.size()), rs(nn);
  std::vector<int> fp(nn + 1), p(nn), q(nn), r(nn + 1);
  if (!klu_z_extract(numeric, symbolic, lp.data(), li.data(), lx.data(), lz.data(), up.data(),
                     ui.data(), ux.data(), uz.data(), fp.data(), nullptr, nullptr, nullptr,
                     p.data(), q.data(), rs.data(), r.data(), &common)) {
    return;
  }
  std::vector<double> diag(2 * nn);
  lower = to_rows(n, lp, li, lx, lz, nullptr);
  upper = to_rows(n, up, ui, ux, uz, &diag);
  inv_diag.resize(2 * nn);
  for (size_t k = 0; k < nn; ++k) {
    const std::complex<double> d = 1.0 / std::complex<double>(diag[2 * k], diag[2 * k + 1]);
    inv_diag[2 * k] = d.real();
    inv_diag[2 * k + 1] = d.imag();
  }
  row_perm = p;
  col_perm = q;
  row_scale.resize(nn);
  // Row scaling (common.scale > 0): KLU divides the k-th pivot row by rs[k] as extracted here
  // (verified against klu_z_solve in tests/powerflow/solver_test.cc).
  for (size_t k = 0; k < nn; ++k) {
    row_scale[k] = common.scale > 0 ? 1.0 / rs[k] : 1.0;
  }
  work.assign(2 * nn, 0.0);
  extracted = true;
  log::info("sparse LU: n " + std::to_string(n) + ", nnz(A) " + std::to_string(col_ptr.back()) +
            ", ordering " + std::to_string(common.ordering) + ", nnz(L) " +
            std::to_string(lower.col.size() + nn) + ", nnz(U) " +
            std::to_string(upper.col.size() + nn));
}

// x = Q U^-1 L^-1 P R^-1 b with plain real arithmetic (no std::complex operator*, which
// carries NaN-recovery branches, and no complex division at all).
void SparseLU::Impl::solve_extracted(std::complex<double>* b) const {
  const size_t nn = static_cast<size_t>(n);
  double* y = work.data();
  const double* bd = reinterpret_cast<const double*>(b);
  for (size_t k = 0; k < nn; ++k) {
    const size_t i = static_cast<size_t>(row_perm[k]);
    y[2 * k] = bd[2 * i] * row_scale[k];
    y[2 * k + 1] = bd[2 * i + 1] * row_scale[k];
  }
  const int* lrp = lower.row_ptr.data();
  const int* lc = lower.col.data();
  const double* lv = lower.val.data();
  for (size_t k = 0; k < nn; ++k) {  // forward: L has a unit diagonal
    double re = y[2 * k], im = y[2 * k + 1];
    for (int p = lrp[k]; p < lrp[k + 1]; ++p) {
      const size_t j = static_cast<size_t>(lc[p]);
      const double ar = lv[2 * p], ai = lv[2 * p + 1];
      re -= ar * y[2 * j] - ai * y[2 * j + 1];
      im -= ar * y[2 * j + 1] + ai * y[2 * j];
    }
    y[2 * k] = re;
    y[2 * k + 1] = im;
  }
  const int* urp = upper.row_ptr.data();
  const int* uc = upper.col.data();
  const double* uv = upper.val.data();
  const double* dinv = inv_diag.data();
  for (size_t k = nn; k-- > 0;) {  // backward
    double re = y[2 * k], im = y[2 * k + 1];
    for (int p = urp[k]; p < urp[k + 1]; ++p) {
      const size_t j = static_cast<size_t>(uc[p]);
      const double ar = uv[2 * p], ai = uv[2 * p + 1];
      re -= ar * y[2 * j] - ai * y[2 * j + 1];
      im -= ar * y[2 * j + 1] + ai * y[2 * j];
    }
    const double dr = dinv[2 * k], di = dinv[2 * k + 1];
    y[2 * k] = re * dr - im * di;
    y[2 * k + 1] = re * di + im * dr;
  }
  double* xd = reinterpret_cast<double*>(b);
  for (size_t k = 0; k < nn; ++k) {
    const size_t i = static_cast<size_t>(col_perm[k]);
    xd[2 * i] = y[2 * k];
    xd[2 * i + 1] = y[2 * k + 1];
  }
}

SparseLU::SparseLU() : impl_(std::make_unique<Impl>()) {
  klu_defaults(&impl_->common);
  // No block triangular form: a connected network's Y is one irreducible block anyway, and a
  // single block is what the extracted solve handles (KLU's own solve covers any other case).
  impl_->common.btf = 0;
}
SparseLU::~SparseLU() = default;

void SparseLU::analyze(int n, const std::vector<int>& col_ptr, const std::vector<int>& row_idx) {
  Impl& m = *impl_;
  if (m.numeric) klu_z_free_numeric(&m.numeric, &m.common);
  if (m.symbolic) klu_free_symbolic(&m.symbolic, &m.common);
  m.extracted = false;
  m.n = n;
  m.col_ptr = col_ptr;
  m.row_idx = row_idx;
  m.symbolic = klu_analyze(n, m.col_ptr.data(), m.row_idx.data(), &m.common);
  if (m.symbolic == nullptr) throw Error("KLU could not analyze the admittance matrix");
}

bool SparseLU::factor(const std::vector<std::complex<double>>& values) {
  Impl& m = *impl_;
  m.extracted = false;
  auto* ax = const_cast<double*>(reinterpret_cast<const double*>(values.data()));
  if (m.numeric) {
    // Same pattern: refactor reuses the pivot order, then check it stayed well conditioned.
    if (klu_z_refactor(m.col_ptr.data(), m.row_idx.data(), ax, m.symbolic, m.numeric, &m.common)) {
      klu_z_rcond(m.symbolic, m.numeric, &m.common);
      if (m.common.rcond > 1e-14) {
        m.extract();
        return true;
      }
    }
    klu_z_free_numeric(&m.numeric, &m.common);
  }
  m.numeric = klu_z_factor(m.col_ptr.data(), m.row_idx.data(), ax, m.symbolic, &m.common);
  if (m.numeric == nullptr || m.common.status == KLU_SINGULAR) {
    if (m.numeric) klu_z_free_numeric(&m.numeric, &m.common);
    return false;
  }
  klu_z_rcond(m.symbolic, m.numeric, &m.common);
  m.extract();
  return true;
}

void SparseLU::solve(std::complex<double>* b) const {
  Impl& m = *impl_;
  if (m.extracted && !m.use_klu_solve) {
    m.solve_extracted(b);
    return;
  }
  klu_z_solve(m.symbolic, m.numeric, m.n, 1, reinterpret_cast<double*>(b), &m.common);
}

void SparseLU::set_use_klu_solve(bool use_klu) { impl_->use_klu_solve = use_klu; }
bool SparseLU::factored() const { return impl_->numeric != nullptr; }
double SparseLU::rcond() const { return impl_->common.rcond; }

}  // namespace gridrl::powerflow
