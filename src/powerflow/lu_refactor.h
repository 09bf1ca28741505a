// KLU's numeric refactorization redone on the extracted factors for only the columns that a
// change of the matrix reaches.
//
// Why: the regulator pass through a year refactors Y after every tap or capacitor move (25,583
// times on IEEE 8500-Node), and klu_z_refactor recomputes every column and every row scale, then
// klu_z_extract copies all of L and U out again: together about a third of the pass (perf). A
// tap moves a few entries of Y. In a left-looking LU, pivot column k is computed from column
// Q[k] of the scaled matrix and the columns of L named by U's pattern in column k, so it comes
// out the same unless one of those changed; the columns a change reaches are those below it in
// the elimination order, a small part of a radial feeder's.
//
// Bitwise KLU's result: each recomputed column does klu_refactor.c's operations in its order
// (scatter A / Rs, for each U entry in its stored order subtract L's column, divide L's column
// by the pivot with SuiteSparse_divcomplex) and the row scales are klu_scale.c's (max of
// SuiteSparse_hypot over the row, 1 for an empty row), so the factors are those klu_z_refactor
// and klu_z_extract would give (HourlyControls.FactorReuse* and SparseLU tests compare them).
#pragma once

#include <cstddef>
#include <vector>

namespace gridrl::powerflow {

// klu_z_extract's output for one block: P (R \ A) Q = L U in compressed columns, split real
// and imaginary parts. L's columns start with the unit diagonal, U's end with the pivot.
struct ExtractedFactors {
  std::vector<int> lp, li, up, ui, fp, p, q, r;
  std::vector<double> lx, lz, ux, uz, rs;  // rs: row scale of each pivot row
  void size(std::size_t n, std::size_t lnz, std::size_t unz);
};

class ChangedColumnRefactor {
 public:
  // After a full factorization of `ax` (2 doubles per entry of the compressed-column pattern)
  // into `f`. False when f is not laid out as klu_z_extract lays out one block.
  bool reset(int n, const std::vector<int>& col_ptr, const std::vector<int>& row_idx,
             const double* ax, const ExtractedFactors& f);
  // Refactors f in place for the values ax (same pattern). The pivot columns recomputed go to
  // *columns, the pivot rows whose scale changed to *scale_rows. False on a zero pivot: f is then
  // partly updated and the caller factors from scratch. `candidates`, when given: the only
  // columns of ax (ascending) that may differ from the values factored last; without it every
  // column is compared.
  bool refactor(const double* ax, ExtractedFactors* f, std::vector<int>* columns,
                std::vector<int>* scale_rows, const std::vector<int>* candidates = nullptr);
  // klu_z_rcond of f: min |U_kk| / max |U_kk|, 0 for a zero or NaN pivot.
  double rcond() const;
  // The values factored last (2 doubles per entry).
  const double* values() const { return ax_.data(); }

 private:
  double row_max(const double* ax, int row) const;
  bool column(int k, const double* ax, ExtractedFactors* f, bool* l_changed);
  bool column_unchanged(int c, const double* ax) const;
  void note_if_changed(int c, const double* ax);
  void check_unchanged_outside(const std::vector<int>& candidates, const double* ax) const;

  int n_ = 0;
  const std::vector<int>* col_ptr_ = nullptr;
  const std::vector<int>* row_idx_ = nullptr;
  std::vector<int> row_ptr_, row_pos_, row_col_;  // each original row's entries: position, column
  std::vector<int> urow_ptr_, urow_col_;          // U by rows: the pivot columns naming each j
  std::vector<int> pinv_, qinv_;   // pivot row of each original row, pivot column of each column
  std::vector<double> ax_;         // the values factored last
  std::vector<double> rs_;         // row scales, original numbering
  std::vector<double> abs_pivot_;  // |U_kk|
  std::vector<double> x_;          // KLU's dense work column (2 per row), kept zero
  std::vector<char> needed_, row_dirty_;          // kept all zero between refactorizations
  std::vector<int> changed_cols_, changed_rows_;  // of the values
};

}  // namespace gridrl::powerflow
