#include "powerflow/lu_refactor.h"

#include <SuiteSparse_config.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "common/error.h"

namespace gridrl::powerflow {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

void ExtractedFactors::size(size_t n, size_t lnz, size_t unz) {
  lp.resize(n + 1);
  li.resize(lnz);
  up.resize(n + 1);
  ui.resize(unz);
  lx.resize(lnz);
  lz.resize(lnz);
  ux.resize(unz);
  uz.resize(unz);
  rs.resize(n);
  fp.resize(n + 1);
  p.resize(n);
  q.resize(n);
  r.resize(n + 1);
}

bool ChangedColumnRefactor::reset(int n, const std::vector<int>& col_ptr,
                                  const std::vector<int>& row_idx, const double* ax,
                                  const ExtractedFactors& f) {
  const size_t nn = static_cast<size_t>(n);
  if (f.lp.size() != nn + 1 || f.up.size() != nn + 1 || f.p.size() != nn || f.q.size() != nn) {
    return false;
  }
  for (int k = 0; k < n; ++k) {
    const int l0 = f.lp[static_cast<size_t>(k)], u1 = f.up[static_cast<size_t>(k) + 1] - 1;
    if (l0 >= f.lp[static_cast<size_t>(k) + 1] || f.li[static_cast<size_t>(l0)] != k ||
        f.lx[static_cast<size_t>(l0)] != 1 || f.lz[static_cast<size_t>(l0)] != 0 ||
        u1 < f.up[static_cast<size_t>(k)] || f.ui[static_cast<size_t>(u1)] != k) {
      return false;
    }
  }
  n_ = n;
  col_ptr_ = &col_ptr;
  row_idx_ = &row_idx;
  const size_t nnz = row_idx.size();
  pinv_.assign(nn, 0);
  rs_.assign(nn, 0);
  for (size_t k = 0; k < nn; ++k) {
    pinv_[static_cast<size_t>(f.p[k])] = static_cast<int>(k);
    rs_[static_cast<size_t>(f.p[k])] = f.rs[k];
  }
  // Each row's entries in column order, the order klu_scale visits them.
  row_ptr_.assign(nn + 1, 0);
  for (int i : row_idx) ++row_ptr_[static_cast<size_t>(i) + 1];
  for (size_t i = 0; i < nn; ++i) row_ptr_[i + 1] += row_ptr_[i];
  row_pos_.assign(nnz, 0);
  row_col_.assign(nnz, 0);
  std::vector<int> next(row_ptr_.begin(), row_ptr_.end() - 1);
  for (int c = 0; c < n; ++c) {
    for (int p = col_ptr[static_cast<size_t>(c)]; p < col_ptr[static_cast<size_t>(c) + 1]; ++p) {
      const size_t e =
          static_cast<size_t>(next[static_cast<size_t>(row_idx[static_cast<size_t>(p)])]++);
      row_pos_[e] = p;
      row_col_[e] = c;
    }
  }
  ax_.assign(ax, ax + 2 * nnz);
  abs_pivot_.assign(nn, 0);
  for (size_t k = 0; k < nn; ++k) {
    const size_t u1 = static_cast<size_t>(f.up[k + 1] - 1);
    abs_pivot_[k] = SuiteSparse_hypot(f.ux[u1], f.uz[u1]);
  }
  // Each pivot column j's row of U: the columns whose U pattern names j.
  urow_ptr_.assign(nn + 1, 0);
  for (size_t k = 0; k < nn; ++k) {
    for (int q = f.up[k]; q < f.up[k + 1] - 1; ++q) {
      ++urow_ptr_[static_cast<size_t>(f.ui[static_cast<size_t>(q)]) + 1];
    }
  }
  for (size_t j = 0; j < nn; ++j) urow_ptr_[j + 1] += urow_ptr_[j];
  urow_col_.assign(static_cast<size_t>(urow_ptr_[nn]), 0);
  std::vector<int> at(urow_ptr_.begin(), urow_ptr_.end() - 1);
  for (size_t k = 0; k < nn; ++k) {
    for (int q = f.up[k]; q < f.up[k + 1] - 1; ++q) {
      urow_col_[static_cast<size_t>(at[static_cast<size_t>(f.ui[static_cast<size_t>(q)])]++)] =
          static_cast<int>(k);
    }
  }
  qinv_.assign(nn, 0);
  for (size_t k = 0; k < nn; ++k) qinv_[static_cast<size_t>(f.q[k])] = static_cast<int>(k);
  x_.assign(2 * nn, 0.0);
  needed_.assign(nn, 0);
  row_dirty_.assign(nn, 0);
  return true;
}

// klu_scale with scale 2: the largest |a_ij| of the row, 1 for a row of zeros.
double ChangedColumnRefactor::row_max(const double* ax, int row) const {
  double m = 0;
  for (int s = row_ptr_[static_cast<size_t>(row)]; s < row_ptr_[static_cast<size_t>(row) + 1];
       ++s) {
    const size_t p = static_cast<size_t>(row_pos_[static_cast<size_t>(s)]);
    const double a = SuiteSparse_hypot(ax[2 * p], ax[2 * p + 1]);
    m = m > a ? m : a;  // KLU's MAX (m, a)
  }
  return m == 0.0 ? 1.0 : m;
}

// Pivot column k as klu_refactor.c's COMPUTE_KTH_COLUMN_OF_L_AND_U computes it, on the
// extracted arrays (L's strict part follows its unit diagonal, U's pivot ends its column).
bool ChangedColumnRefactor::column(int k, const double* ax, ExtractedFactors* f, bool* l_changed) {
  double* x = x_.data();
  const std::vector<int>& cp = *col_ptr_;
  const std::vector<int>& ri = *row_idx_;
  const int col = f->q[static_cast<size_t>(k)];
  for (int p = cp[static_cast<size_t>(col)]; p < cp[static_cast<size_t>(col) + 1]; ++p) {
    const size_t row = static_cast<size_t>(ri[static_cast<size_t>(p)]);
    const size_t at = 2 * static_cast<size_t>(pinv_[row]);
    x[at] = ax[2 * static_cast<size_t>(p)] / rs_[row];
    x[at + 1] = ax[2 * static_cast<size_t>(p) + 1] / rs_[row];
  }
  const int pivot_at = f->up[static_cast<size_t>(k) + 1] - 1;
  for (int q = f->up[static_cast<size_t>(k)]; q < pivot_at; ++q) {
    const size_t j = static_cast<size_t>(f->ui[static_cast<size_t>(q)]);
    const double ur = x[2 * j], ui = x[2 * j + 1];
    x[2 * j] = 0;
    x[2 * j + 1] = 0;
    f->ux[static_cast<size_t>(q)] = ur;
    f->uz[static_cast<size_t>(q)] = ui;
    for (int p = f->lp[j] + 1; p < f->lp[j + 1]; ++p) {  // MULT_SUB (X [i], Lx [p], ujk)
      const size_t i = static_cast<size_t>(f->li[static_cast<size_t>(p)]);
      const double lr = f->lx[static_cast<size_t>(p)], lc = f->lz[static_cast<size_t>(p)];
      x[2 * i] -= lr * ur - lc * ui;
      x[2 * i + 1] -= lc * ur + lr * ui;
    }
  }
  const size_t kk = static_cast<size_t>(k);
  const double kr = x[2 * kk], ki = x[2 * kk + 1];
  x[2 * kk] = 0;
  x[2 * kk + 1] = 0;
  if (kr == 0 && ki == 0) return false;  // KLU stops at a zero pivot (halt_if_singular)
  f->ux[static_cast<size_t>(pivot_at)] = kr;
  f->uz[static_cast<size_t>(pivot_at)] = ki;
  bool changed = false;
  for (int p = f->lp[kk] + 1; p < f->lp[kk + 1]; ++p) {
    const size_t i = static_cast<size_t>(f->li[static_cast<size_t>(p)]);
    double lr = 0, lc = 0;
    SuiteSparse_divcomplex(x[2 * i], x[2 * i + 1], kr, ki, &lr, &lc);
    x[2 * i] = 0;
    x[2 * i + 1] = 0;
    changed = changed || !same_bits(lr, f->lx[static_cast<size_t>(p)]) ||
              !same_bits(lc, f->lz[static_cast<size_t>(p)]);
    f->lx[static_cast<size_t>(p)] = lr;
    f->lz[static_cast<size_t>(p)] = lc;
  }
  *l_changed = changed;
  abs_pivot_[kk] = SuiteSparse_hypot(kr, ki);
  return true;
}

// Column c of ax is the same bytes as in the values factored last (compared whole at once).
bool ChangedColumnRefactor::column_unchanged(int c, const double* ax) const {
  const std::vector<int>& cp = *col_ptr_;
  const size_t b = 2 * static_cast<size_t>(cp[static_cast<size_t>(c)]);
  const size_t len = 2 * static_cast<size_t>(cp[static_cast<size_t>(c) + 1]) - b;
  return std::memcmp(ax + b, ax_.data() + b, len * sizeof(double)) == 0;
}

// A changed column c goes to changed_cols_ and the rows of its changed entries (compared entry
// by entry only there) to changed_rows_.
void ChangedColumnRefactor::note_if_changed(int c, const double* ax) {
  if (column_unchanged(c, ax)) return;
  const std::vector<int>& cp = *col_ptr_;
  changed_cols_.push_back(c);
  for (int p = cp[static_cast<size_t>(c)]; p < cp[static_cast<size_t>(c) + 1]; ++p) {
    const size_t e = 2 * static_cast<size_t>(p);
    if (same_bits(ax[e], ax_[e]) && same_bits(ax[e + 1], ax_[e + 1])) continue;
    const size_t row = static_cast<size_t>((*row_idx_)[static_cast<size_t>(p)]);
    if (!row_dirty_[row]) changed_rows_.push_back(static_cast<int>(row));
    row_dirty_[row] = 1;
  }
}

// The caller's promise that no other column changed, checked in builds with assertions (the
// sanitizer build runs the whole suite so): a broken promise would give wrong factors silently.
void ChangedColumnRefactor::check_unchanged_outside(const std::vector<int>& candidates,
                                                    const double* ax) const {
  size_t next = 0;
  for (int c = 0; c < n_; ++c) {
    if (next < candidates.size() && candidates[next] == c) {
      ++next;
      continue;
    }
    if (!column_unchanged(c, ax)) {
      throw Error("internal: column " + std::to_string(c) +
                  " of the matrix changed outside the columns the refactorization was given");
    }
  }
  if (next != candidates.size()) throw Error("internal: refactorization columns not ascending");
}

bool ChangedColumnRefactor::refactor(const double* ax, ExtractedFactors* f,
                                     std::vector<int>* columns, std::vector<int>* scale_rows,
                                     const std::vector<int>* candidates) {
  columns->clear();
  scale_rows->clear();
  const std::vector<int>& cp = *col_ptr_;
  int first = n_;  // the first pivot column to compute
  const auto mark = [&](int c) {
    const int k = qinv_[static_cast<size_t>(c)];
    needed_[static_cast<size_t>(k)] = 1;
    first = std::min(first, k);
  };
  changed_cols_.clear();
  changed_rows_.clear();
  if (candidates != nullptr) {
#ifndef NDEBUG
    check_unchanged_outside(*candidates, ax);
#endif
    for (int c : *candidates) note_if_changed(c, ax);
  } else {
    for (int c = 0; c < n_; ++c) note_if_changed(c, ax);
  }
  for (int c : changed_cols_) mark(c);
  // A changed row scale changes every entry of its row as the factorization sees it.
  for (int row : changed_rows_) {
    row_dirty_[static_cast<size_t>(row)] = 0;
    const double s = row_max(ax, row);
    if (same_bits(s, rs_[static_cast<size_t>(row)])) continue;
    rs_[static_cast<size_t>(row)] = s;
    const int k = pinv_[static_cast<size_t>(row)];
    f->rs[static_cast<size_t>(k)] = s;
    scale_rows->push_back(k);
    for (int e = row_ptr_[static_cast<size_t>(row)]; e < row_ptr_[static_cast<size_t>(row) + 1];
         ++e) {
      mark(row_col_[static_cast<size_t>(e)]);
    }
  }
  // In pivot order: a column is computed when marked; a changed column of L marks the columns
  // whose U pattern names it (all later ones).
  for (int k = first; k < n_; ++k) {
    const size_t kk = static_cast<size_t>(k);
    if (!needed_[kk]) continue;
    needed_[kk] = 0;
    bool l_changed = false;
    if (!column(k, ax, f, &l_changed)) {
      std::fill(x_.begin(), x_.end(), 0.0);
      std::fill(needed_.begin(), needed_.end(), 0);
      return false;
    }
    columns->push_back(k);
    if (!l_changed) continue;
    for (int e = urow_ptr_[kk]; e < urow_ptr_[kk + 1]; ++e) {
      needed_[static_cast<size_t>(urow_col_[static_cast<size_t>(e)])] = 1;
    }
  }
  for (int c : changed_cols_) {
    const size_t b = 2 * static_cast<size_t>(cp[static_cast<size_t>(c)]);
    const size_t e = 2 * static_cast<size_t>(cp[static_cast<size_t>(c) + 1]);
    std::copy(ax + b, ax + e, ax_.begin() + static_cast<std::ptrdiff_t>(b));
  }
  return true;
}

double ChangedColumnRefactor::rcond() const {
  if (abs_pivot_.empty()) return 0;
  double lo = abs_pivot_[0], hi = abs_pivot_[0];
  for (double a : abs_pivot_) {
    if (std::isnan(a) || a == 0) return 0;
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  return lo / hi;
}

}  // namespace gridrl::powerflow
