// KLU factors Y; the repeated solves use our own triangular solves on factors extracted from
// KLU once per factorization.
//
// Why not klu_z_solve: the fixed-point iteration solves with the same factors 2-20 times per
// RL step, and the solve was ~55% of a step (perf, Iowa 240 and 8500-Node). klu_z_solve
// divides by U's diagonal with a scaled complex division on every solve, walks KLU's packed
// block storage, and applies the row scaling and both permutations in separate passes. The
// extracted form below keeps L and U in compressed rows (each row one dot product kept in
// registers), stores 1/U_kk, and folds the row scaling into the input permutation. Iowa 240
// step: ~56 -> ~47 us from this alone (docs/benchmarks.md). Visiting the rows in level order
// (see level_order) then took the Iowa step 27.8 -> 22.2 us and 8500-Node 1551 -> 1052 us with
// bitwise-identical results.
#include <klu.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <string>

#include "common/error.h"
#include "common/log.h"
#include "powerflow/lu_refactor.h"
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

// The order in which a triangular solve visits its rows: by level (a row's level is one more
// than the highest level among the rows it reads), so that consecutive rows are independent
// and the CPU overlaps them. In natural order a radial feeder's rows form long dependency
// chains (row k reads row k-1), and the solve ran at the latency of one complex
// multiply-subtract chain per row. Any topological order gives bitwise the same result: each
// row still sums its own entries in the same order.
std::vector<int> level_order(const Triangle& t, bool forward, int* levels) {
  const int n = static_cast<int>(t.row_ptr.size()) - 1;
  std::vector<int> level(static_cast<size_t>(n), 0);
  int top = 0;
  for (int s = 0; s < n; ++s) {
    const size_t k = static_cast<size_t>(forward ? s : n - 1 - s);
    int lv = 0;
    for (int p = t.row_ptr[k]; p < t.row_ptr[k + 1]; ++p)
      lv = std::max(lv, level[static_cast<size_t>(t.col[static_cast<size_t>(p)])] + 1);
    level[k] = lv;
    top = std::max(top, lv);
  }
  *levels = top + 1;
  std::vector<int> start(static_cast<size_t>(top) + 2, 0), order(static_cast<size_t>(n));
  for (int lv : level) ++start[static_cast<size_t>(lv) + 1];
  for (size_t l = 1; l < start.size(); ++l) start[l] += start[l - 1];
  for (int s = 0; s < n; ++s) {
    const int k = forward ? s : n - 1 - s;
    order[static_cast<size_t>(start[static_cast<size_t>(level[static_cast<size_t>(k)])]++)] = k;
  }
  return order;
}

// Rows of a triangle re-stored in visiting order. Row r writes unknown row[r] (permuted
// numbering) and moves it from or to the caller's vector at ext[r] (the original numbering):
// the row permutation and scaling are folded into the forward solve's first read, the column
// permutation into the backward solve's last write, so no separate passes over the vector.
struct ScheduledRows {
  std::vector<int> row_ptr, col, row, ext;
  std::vector<double> val;   // 2 per entry
  std::vector<double> coef;  // forward: row scale; backward: 1 / U_kk (2 per row)
};

ScheduledRows schedule(const Triangle& t, const std::vector<int>& order) {
  ScheduledRows s;
  s.row_ptr.reserve(order.size() + 1);
  s.row_ptr.push_back(0);
  s.col.reserve(t.col.size());
  s.val.reserve(t.val.size());
  for (int k : order) {
    for (int p = t.row_ptr[static_cast<size_t>(k)]; p < t.row_ptr[static_cast<size_t>(k) + 1];
         ++p) {
      s.col.push_back(t.col[static_cast<size_t>(p)]);
      s.val.push_back(t.val[2 * static_cast<size_t>(p)]);
      s.val.push_back(t.val[2 * static_cast<size_t>(p) + 1]);
    }
    s.row_ptr.push_back(static_cast<int>(s.col.size()));
    s.row.push_back(k);
  }
  return s;
}

// Destination of each column-order entry of a factor in its scheduled (row, level order)
// arrays, as schedule(to_rows(...), order) lays them out; diagonal entries map to
// -1 - (scheduled row) so that U's can reach upper.coef.
std::vector<int> scheduled_positions(int n, const std::vector<int>& cp, const std::vector<int>& ri,
                                     const ScheduledRows& s) {
  std::vector<int> scheduled_row(static_cast<size_t>(n));
  for (size_t r = 0; r < s.row.size(); ++r)
    scheduled_row[static_cast<size_t>(s.row[r])] = static_cast<int>(r);
  // to_rows keeps each row's entries in column order; schedule copies rows whole.
  std::vector<int> next(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k)
    next[static_cast<size_t>(k)] =
        s.row_ptr[static_cast<size_t>(scheduled_row[static_cast<size_t>(k)])];
  std::vector<int> dest(ri.size());
  for (int j = 0; j < n; ++j) {
    for (int p = cp[static_cast<size_t>(j)]; p < cp[static_cast<size_t>(j) + 1]; ++p) {
      const int i = ri[static_cast<size_t>(p)];
      dest[static_cast<size_t>(p)] =
          i == j ? -1 - scheduled_row[static_cast<size_t>(j)] : next[static_cast<size_t>(i)]++;
    }
  }
  return dest;
}

}  // namespace

struct SparseLU::Impl {
  int n = 0;
  std::vector<int> col_ptr, row_idx;
  klu_common common{};
  klu_symbolic* symbolic = nullptr;
  klu_numeric* numeric = nullptr;
  bool use_klu_solve = false;
  std::uint64_t generation = 0;  // SparseLU::generation()
  void new_generation();

  // Extracted factors: P (R \ A) Q = L U.
  bool extracted = false;
  ScheduledRows lower, upper;             // L (unit diagonal) and U, rows in level order
  mutable std::vector<double> work;       // permuted right-hand side, interleaved
  mutable std::vector<double> work_many;  // solve_many's own scratch (see solve_extracted_many)

  // A refactorization keeps KLU's pivot order and the patterns of L and U, so the schedule
  // above stays valid and only its values change. These map klu_z_extract's output (column
  // order) straight into the scheduled arrays: entry p of L goes to lower.val entry
  // l_dest[p] (-1: the unit diagonal); entry p of U to upper.val entry u_dest[p], or, for a
  // diagonal entry, to upper.coef row -1 - u_dest[p]. lower_row_of[k] is the scheduled row of
  // pivot row k (its scale factor). Filled by extract(), used by refresh_values().
  bool reuse_structure = true;
  std::vector<int> l_dest, u_dest, lower_row_of;
  ExtractedFactors buffers;  // klu_z_extract's output arrays, kept between calls

  // Refactorizations of only the columns a change reaches (lu_refactor.h), on `buffers`; KLU's
  // own numeric object is then behind (numeric_behind) until KLU refactors again.
  ChangedColumnRefactor changed_columns;
  bool changed_columns_ready = false;
  bool numeric_behind = false;
  std::vector<int> columns_done, scale_rows_done;
  int columns_refactored = 0;

  ~Impl() {
    if (numeric) klu_z_free_numeric(&numeric, &common);
    if (symbolic) klu_free_symbolic(&symbolic, &common);
  }

  bool run_extract();
  void extract();
  void refresh_values();
  bool refactor_changed_columns(const double* ax, const std::vector<int>* candidates);
  void write_column(int k);
  void write_row_scale(int k);
  void sync_numeric();
  void solve_extracted(std::complex<double>* b) const;
  template <int K>
  void solve_extracted_many(std::complex<double>* const* b, std::vector<double>* scratch) const;
};

// klu_z_extract into `buffers`; false when KLU refuses.
bool SparseLU::Impl::run_extract() {
  ExtractedFactors& b = buffers;
  b.size(static_cast<size_t>(n), static_cast<size_t>(numeric->lnz),
         static_cast<size_t>(numeric->unz));
  return klu_z_extract(numeric, symbolic, b.lp.data(), b.li.data(), b.lx.data(), b.lz.data(),
                       b.up.data(), b.ui.data(), b.ux.data(), b.uz.data(), b.fp.data(), nullptr,
                       nullptr, nullptr, b.p.data(), b.q.data(), b.rs.data(), b.r.data(),
                       &common) != 0;
}

namespace {

// The row scale of forward row k and 1 / U_kk of backward row k, from the extracted arrays.
// KLU divides the k-th pivot row by rs[k] as extracted here (common.scale > 0; verified
// against klu_z_solve in solver_test.cc).
double row_scale(const klu_common& common, const std::vector<double>& rs, int k) {
  return common.scale > 0 ? 1.0 / rs[static_cast<size_t>(k)] : 1.0;
}
std::complex<double> inverse_pivot(double re, double im) {
  return 1.0 / std::complex<double>(re, im);
}

}  // namespace

void SparseLU::Impl::extract() {
  extracted = false;
  // One diagonal block only (btf off, see SparseLU()); otherwise keep KLU's own solve.
  if (symbolic->nblocks != 1 || numeric->nzoff != 0) return;
  if (!run_extract()) return;
  const size_t nn = static_cast<size_t>(n);
  const ExtractedFactors& b = buffers;
  std::vector<double> diag(2 * nn);
  const Triangle l_rows = to_rows(n, b.lp, b.li, b.lx, b.lz, nullptr);
  const Triangle u_rows = to_rows(n, b.up, b.ui, b.ux, b.uz, &diag);
  int l_levels = 0, u_levels = 0;
  lower = schedule(l_rows, level_order(l_rows, true, &l_levels));
  upper = schedule(u_rows, level_order(u_rows, false, &u_levels));
  // Forward row k reads original row p[k], scaled.
  for (int k : lower.row) {
    lower.ext.push_back(b.p[static_cast<size_t>(k)]);
    lower.coef.push_back(row_scale(common, b.rs, k));
  }
  // Backward row k is unknown q[k]; 1/U_kk precomputed (no complex division per solve).
  for (int k : upper.row) {
    upper.ext.push_back(b.q[static_cast<size_t>(k)]);
    const std::complex<double> d =
        inverse_pivot(diag[2 * static_cast<size_t>(k)], diag[2 * static_cast<size_t>(k) + 1]);
    upper.coef.push_back(d.real());
    upper.coef.push_back(d.imag());
  }
  l_dest = scheduled_positions(n, b.lp, b.li, lower);
  u_dest = scheduled_positions(n, b.up, b.ui, upper);
  lower_row_of.assign(nn, 0);
  for (size_t r = 0; r < nn; ++r)
    lower_row_of[static_cast<size_t>(lower.row[r])] = static_cast<int>(r);
  work.assign(2 * nn, 0.0);
  extracted = true;
  log::info("sparse LU: n " + std::to_string(n) + ", nnz(A) " + std::to_string(col_ptr.back()) +
            ", ordering " + std::to_string(common.ordering) + ", nnz(L) " +
            std::to_string(lower.col.size() + nn) + " (" + std::to_string(l_levels) +
            " levels), nnz(U) " + std::to_string(upper.col.size() + nn) + " (" +
            std::to_string(u_levels) + " levels)");
}

// After klu_z_refactor: the same pivot order and patterns, so only the values are written into
// the existing schedule, bitwise what extract() would store (the same arithmetic on the same
// numbers). This skipped the row conversion, the level orders and the allocations that made
// up ~20% of the 8500-Node regulator pass (docs/benchmarks.md).
void SparseLU::Impl::refresh_values() {
  const size_t lnz = buffers.li.size(), unz = buffers.ui.size();
  if (!extracted || static_cast<size_t>(numeric->lnz) != lnz ||
      static_cast<size_t>(numeric->unz) != unz || !run_extract()) {
    extract();
    return;
  }
  for (int k = 0; k < n; ++k) {
    write_column(k);
    write_row_scale(k);
  }
}

// Pivot column k of the extracted L and U into the schedule: L's entries, U's, and 1 / U_kk.
void SparseLU::Impl::write_column(int k) {
  const ExtractedFactors& b = buffers;
  for (int p = b.lp[static_cast<size_t>(k)]; p < b.lp[static_cast<size_t>(k) + 1]; ++p) {
    const int q = l_dest[static_cast<size_t>(p)];
    if (q < 0) continue;  // L's unit diagonal
    lower.val[2 * static_cast<size_t>(q)] = b.lx[static_cast<size_t>(p)];
    lower.val[2 * static_cast<size_t>(q) + 1] = b.lz[static_cast<size_t>(p)];
  }
  for (int p = b.up[static_cast<size_t>(k)]; p < b.up[static_cast<size_t>(k) + 1]; ++p) {
    const int q = u_dest[static_cast<size_t>(p)];
    if (q >= 0) {
      upper.val[2 * static_cast<size_t>(q)] = b.ux[static_cast<size_t>(p)];
      upper.val[2 * static_cast<size_t>(q) + 1] = b.uz[static_cast<size_t>(p)];
    } else {
      const size_t r = static_cast<size_t>(-1 - q);
      const std::complex<double> d =
          inverse_pivot(b.ux[static_cast<size_t>(p)], b.uz[static_cast<size_t>(p)]);
      upper.coef[2 * r] = d.real();
      upper.coef[2 * r + 1] = d.imag();
    }
  }
}

// The scale of pivot row k into the forward solve's row.
void SparseLU::Impl::write_row_scale(int k) {
  lower.coef[static_cast<size_t>(lower_row_of[static_cast<size_t>(k)])] =
      row_scale(common, buffers.rs, k);
}

// x = Q U^-1 L^-1 P R^-1 b with plain real arithmetic (no std::complex operator*, which
// carries NaN-recovery branches, and no complex division at all). Two passes, rows in level
// order; the permutations and the row scaling happen on the first read and the last write.
void SparseLU::Impl::solve_extracted(std::complex<double>* b) const {
  const size_t nn = static_cast<size_t>(n);
  double* y = work.data();
  double* bd = reinterpret_cast<double*>(b);
  {
    const int* rp = lower.row_ptr.data();
    const int* c = lower.col.data();
    const double* v = lower.val.data();
    for (size_t r = 0; r < nn; ++r) {  // forward: L has a unit diagonal
      const size_t i = static_cast<size_t>(lower.ext[r]);
      const double s = lower.coef[r];
      double re = bd[2 * i] * s, im = bd[2 * i + 1] * s;
      for (int p = rp[r]; p < rp[r + 1]; ++p) {
        const size_t j = static_cast<size_t>(c[p]);
        const double ar = v[2 * p], ai = v[2 * p + 1];
        re -= ar * y[2 * j] - ai * y[2 * j + 1];
        im -= ar * y[2 * j + 1] + ai * y[2 * j];
      }
      const size_t k = static_cast<size_t>(lower.row[r]);
      y[2 * k] = re;
      y[2 * k + 1] = im;
    }
  }
  const int* rp = upper.row_ptr.data();
  const int* c = upper.col.data();
  const double* v = upper.val.data();
  const double* dinv = upper.coef.data();
  for (size_t r = 0; r < nn; ++r) {  // backward
    const size_t k = static_cast<size_t>(upper.row[r]);
    double re = y[2 * k], im = y[2 * k + 1];
    for (int p = rp[r]; p < rp[r + 1]; ++p) {
      const size_t j = static_cast<size_t>(c[p]);
      const double ar = v[2 * p], ai = v[2 * p + 1];
      re -= ar * y[2 * j] - ai * y[2 * j + 1];
      im -= ar * y[2 * j + 1] + ai * y[2 * j];
    }
    const double dr = dinv[2 * r], di = dinv[2 * r + 1];
    const double xr = re * dr - im * di, xi = re * di + im * dr;
    y[2 * k] = xr;
    y[2 * k + 1] = xi;
    const size_t i = static_cast<size_t>(upper.ext[r]);
    bd[2 * i] = xr;
    bd[2 * i + 1] = xi;
  }
}

// solve_extracted for K right-hand sides at once: the same operations on each, in the same
// order (so each result is bitwise solve_extracted's), with the factors' indices and values
// loaded once for all K. Entry j of the K permuted vectors sits at scratch[2 K j ...].
template <int K>
void SparseLU::Impl::solve_extracted_many(std::complex<double>* const* b,
                                          std::vector<double>* scratch) const {
  const size_t nn = static_cast<size_t>(n);
  if (scratch->size() < 2 * nn * K) scratch->assign(2 * nn * K, 0.0);
  double* y = scratch->data();
  double* bd[K];
  for (int q = 0; q < K; ++q) bd[q] = reinterpret_cast<double*>(b[q]);
  double re[K], im[K];
  // re, im -= a y_j for the row's entries [p0, p1), on all K vectors.
  auto row_sum = [&](const ScheduledRows& t, int p0, int p1) {
    for (int p = p0; p < p1; ++p) {
      const double* yj = y + 2 * K * static_cast<size_t>(t.col[static_cast<size_t>(p)]);
      const double ar = t.val[2 * static_cast<size_t>(p)];
      const double ai = t.val[2 * static_cast<size_t>(p) + 1];
      for (int q = 0; q < K; ++q) {
        re[q] -= ar * yj[2 * q] - ai * yj[2 * q + 1];
        im[q] -= ar * yj[2 * q + 1] + ai * yj[2 * q];
      }
    }
  };
  for (size_t r = 0; r < nn; ++r) {  // forward: L has a unit diagonal
    const size_t i = static_cast<size_t>(lower.ext[r]);
    const double s = lower.coef[r];
    for (int q = 0; q < K; ++q) {
      re[q] = bd[q][2 * i] * s;
      im[q] = bd[q][2 * i + 1] * s;
    }
    row_sum(lower, lower.row_ptr[r], lower.row_ptr[r + 1]);
    double* yk = y + 2 * K * static_cast<size_t>(lower.row[r]);
    for (int q = 0; q < K; ++q) {
      yk[2 * q] = re[q];
      yk[2 * q + 1] = im[q];
    }
  }
  for (size_t r = 0; r < nn; ++r) {  // backward
    double* yk = y + 2 * K * static_cast<size_t>(upper.row[r]);
    for (int q = 0; q < K; ++q) {
      re[q] = yk[2 * q];
      im[q] = yk[2 * q + 1];
    }
    row_sum(upper, upper.row_ptr[r], upper.row_ptr[r + 1]);
    const double dr = upper.coef[2 * r], di = upper.coef[2 * r + 1];
    const size_t i = static_cast<size_t>(upper.ext[r]);
    for (int q = 0; q < K; ++q) {
      const double xr = re[q] * dr - im[q] * di, xi = re[q] * di + im[q] * dr;
      yk[2 * q] = xr;
      yk[2 * q + 1] = xi;
      bd[q][2 * i] = xr;
      bd[q][2 * i + 1] = xi;
    }
  }
}

// Taken from one counter for all SparseLUs, so that no two factorizations in a process (even
// of an object that reuses a destroyed one's address) ever share a generation.
void SparseLU::Impl::new_generation() {
  static std::atomic<std::uint64_t> next{1};
  generation = next.fetch_add(1, std::memory_order_relaxed);
}

SparseLU::SparseLU() : impl_(std::make_unique<Impl>()) {
  impl_->new_generation();
  klu_defaults(&impl_->common);
  // No block triangular form: a connected network's Y is one irreducible block anyway, and a
  // single block is what the extracted solve handles (KLU's own solve covers any other case).
  impl_->common.btf = 0;
}
SparseLU::~SparseLU() = default;

void SparseLU::analyze(int n, const std::vector<int>& col_ptr, const std::vector<int>& row_idx) {
  Impl& m = *impl_;
  m.new_generation();
  if (m.numeric) klu_z_free_numeric(&m.numeric, &m.common);
  if (m.symbolic) klu_free_symbolic(&m.symbolic, &m.common);
  m.extracted = false;
  m.changed_columns_ready = false;
  m.numeric_behind = false;
  m.n = n;
  m.col_ptr = col_ptr;
  m.row_idx = row_idx;
  m.symbolic = klu_analyze(n, m.col_ptr.data(), m.row_idx.data(), &m.common);
  if (m.symbolic == nullptr) throw Error("KLU could not analyze the admittance matrix");
}

bool SparseLU::factor(const std::vector<std::complex<double>>& values,
                      const std::vector<int>* changed_columns) {
  Impl& m = *impl_;
  auto* ax = const_cast<double*>(reinterpret_cast<const double*>(values.data()));
  m.new_generation();
  m.columns_refactored = m.n;
  if (m.numeric && m.changed_columns_ready && m.reuse_structure && !m.use_klu_solve) {
    if (m.refactor_changed_columns(ax, changed_columns)) {
      m.columns_refactored = static_cast<int>(m.columns_done.size());
      return true;
    }
    m.changed_columns_ready = false;  // a zero pivot or bad conditioning: factor afresh
    m.numeric_behind = false;
    klu_z_free_numeric(&m.numeric, &m.common);
  } else if (m.numeric) {
    m.changed_columns_ready = false;
    m.sync_numeric();
    // Same pattern: refactor reuses the pivot order, then check it stayed well conditioned.
    if (klu_z_refactor(m.col_ptr.data(), m.row_idx.data(), ax, m.symbolic, m.numeric, &m.common)) {
      klu_z_rcond(m.symbolic, m.numeric, &m.common);
      if (m.common.rcond > 1e-14) {
        if (m.reuse_structure) {
          m.refresh_values();
        } else {
          m.extract();
        }
        return true;
      }
    }
    klu_z_free_numeric(&m.numeric, &m.common);
  }
  m.extracted = false;
  m.numeric = klu_z_factor(m.col_ptr.data(), m.row_idx.data(), ax, m.symbolic, &m.common);
  if (m.numeric == nullptr || m.common.status == KLU_SINGULAR) {
    if (m.numeric) klu_z_free_numeric(&m.numeric, &m.common);
    return false;
  }
  klu_z_rcond(m.symbolic, m.numeric, &m.common);
  m.extract();
  m.numeric_behind = false;
  m.changed_columns_ready = m.extracted && m.common.scale == 2 &&
                            m.changed_columns.reset(m.n, m.col_ptr, m.row_idx, ax, m.buffers);
  return true;
}

// The columns a change reaches, refactored on the extracted factors and written into the
// schedule; false (nothing usable) on a zero pivot or an rcond KLU's check would refuse.
bool SparseLU::Impl::refactor_changed_columns(const double* ax,
                                              const std::vector<int>* candidates) {
  if (!changed_columns.refactor(ax, &buffers, &columns_done, &scale_rows_done, candidates)) {
    return false;
  }
  common.rcond = changed_columns.rcond();
  if (!(common.rcond > 1e-14)) return false;
  numeric_behind = true;
  for (int k : columns_done) write_column(k);
  for (int k : scale_rows_done) write_row_scale(k);
  return true;
}

// Brings KLU's numeric object up to the factors the changed-column refactorizations left
// (before KLU's own solve or refactorization uses it): klu_z_refactor of the same values gives
// the same numbers.
void SparseLU::Impl::sync_numeric() {
  if (!numeric_behind) return;
  numeric_behind = false;
  // The values last factored are the ones the changed-column state holds.
  klu_z_refactor(col_ptr.data(), row_idx.data(), const_cast<double*>(changed_columns.values()),
                 symbolic, numeric, &common);
}

void SparseLU::solve(std::complex<double>* b) const {
  Impl& m = *impl_;
  if (m.extracted && !m.use_klu_solve) {
    m.solve_extracted(b);
    return;
  }
  klu_z_solve(m.symbolic, m.numeric, m.n, 1, reinterpret_cast<double*>(b), &m.common);
}

void SparseLU::solve_many(std::complex<double>* const* b, int k) const {
  solve_many(b, k, &impl_->work_many);
}

void SparseLU::solve_many(std::complex<double>* const* b, int k,
                          std::vector<double>* scratch) const {
  const Impl& m = *impl_;
  if (!m.extracted || m.use_klu_solve) {  // KLU's own solve, one side after the other
    for (int q = 0; q < k; ++q) solve(b[q]);
    return;
  }
  // Blocks of at most 4 (a vector env has 2 environments per thread; wider is untried).
  int q = 0;
  for (; q + 4 <= k; q += 4) m.solve_extracted_many<4>(b + q, scratch);
  switch (k - q) {
    case 3:
      m.solve_extracted_many<3>(b + q, scratch);
      break;
    case 2:
      m.solve_extracted_many<2>(b + q, scratch);
      break;
    case 1:
      m.solve_extracted(b[q]);
      break;
    default:
      break;
  }
}

namespace {

// Bitwise equality (== would take 0.0 for -0.0, and those can give different sums).
template <typename T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool same_rows(const ScheduledRows& a, const ScheduledRows& b) {
  return same_bytes(a.row_ptr, b.row_ptr) && same_bytes(a.col, b.col) && same_bytes(a.row, b.row) &&
         same_bytes(a.ext, b.ext) && same_bytes(a.val, b.val) && same_bytes(a.coef, b.coef);
}

}  // namespace

bool SparseLU::solves_like(const SparseLU& other) const {
  const Impl& a = *impl_;
  const Impl& b = *other.impl_;
  if (&a == &b) return true;
  const auto own_solve = [](const Impl& m) { return m.extracted && !m.use_klu_solve; };
  return own_solve(a) && own_solve(b) && a.n == b.n && same_rows(a.lower, b.lower) &&
         same_rows(a.upper, b.upper);
}

std::uint64_t SparseLU::generation() const { return impl_->generation; }

void SparseLU::set_use_klu_solve(bool use_klu) {
  impl_->new_generation();
  impl_->use_klu_solve = use_klu;
  if (use_klu) impl_->sync_numeric();
}
void SparseLU::set_reuse_structure(bool reuse) { impl_->reuse_structure = reuse; }
bool SparseLU::factored() const { return impl_->numeric != nullptr; }
int SparseLU::columns_refactored() const { return impl_->columns_refactored; }
double SparseLU::rcond() const { return impl_->common.rcond; }

}  // namespace gridrl::powerflow
