// Complex sparse LU behind a small interface; the KLU backend is the only file that includes
// klu.h. Contract: analyze() once for a sparsity pattern, then factor() whenever the values
// change (same pattern), then solve() as often as needed.
#pragma once

#include <complex>
#include <cstdint>
#include <memory>
#include <vector>

namespace gridrl::powerflow {

class SparseLU {
 public:
  SparseLU();
  ~SparseLU();
  SparseLU(const SparseLU&) = delete;
  SparseLU& operator=(const SparseLU&) = delete;

  // Compressed-column pattern of an n x n matrix. Throws Error if KLU rejects it.
  void analyze(int n, const std::vector<int>& col_ptr, const std::vector<int>& row_idx);
  // Numeric factorization of `values` (nnz complex numbers in pattern order). Returns false
  // when the matrix is singular; the previous factorization is then discarded.
  // `changed_columns`, when given: the only columns (ascending) in which `values` may differ
  // from the values of the last factor() call; every other column must be the same bytes.
  // It spares the refactorization the comparison of every column (~4% of the 8500-Node
  // regulator pass); the factors are bitwise those without it.
  bool factor(const std::vector<std::complex<double>>& values,
              const std::vector<int>* changed_columns = nullptr);
  // Solves A x = b in place (b has n entries).
  void solve(std::complex<double>* b) const;
  // Solves A x_r = b_r in place for k right-hand sides b[0..k) with these factors, each x_r
  // bitwise what solve(b[r]) gives: one pass over the factors carries up to 4 of them, whose
  // sums are independent chains the core overlaps (the single solve waits on one chain per
  // row). For environments that share a factorization (docs/benchmarks.md).
  void solve_many(std::complex<double>* const* b, int k) const;
  // The same with the caller's scratch space, resized when smaller than 2 n min(k, 4) doubles
  // (so that a caller who sized it allocates nothing, whichever factors it solves with).
  void solve_many(std::complex<double>* const* b, int k, std::vector<double>* scratch) const;
  // True when solve() on these factors and on `other`'s computes bitwise the same x for every b:
  // both solve with gridrl's triangular solves and their factors are the same bytes (what
  // makes one pass of solve_many serve another matrix's right-hand sides). O(nnz) compares.
  bool solves_like(const SparseLU& other) const;
  // A number unique to the present factors over the process's life: it changes with every
  // analyze(), factor() and set_use_klu_solve(), so solves_like() can be kept until it does.
  std::uint64_t generation() const;
  // Uses klu_z_solve instead of gridrl's own triangular solves on the extracted factors (for
  // tests that compare the two, and for timing comparisons).
  void set_use_klu_solve(bool use_klu);
  // On (default): a refactorization writes its values into the solve's existing row schedule
  // (same pivots, same patterns) instead of rebuilding it. Off: every factorization is
  // converted from scratch, as before; the two give bitwise the same factors (tested).
  void set_reuse_structure(bool reuse);
  bool factored() const;
  // Pivot columns the last factor() computed: n for a factorization or KLU's refactorization,
  // those a change reaches for the default refactorization (lu_refactor.h).
  int columns_refactored() const;
  // Reciprocal condition estimate of the last factorization (cheap, KLU rcond).
  double rcond() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Real sparse LU (KLU), for the power flow's exact linearization (linearization.h): a matrix
// given once as triplets, factored, then solved or transpose-solved for any number of
// right-hand sides.
class RealSparseLU {
 public:
  RealSparseLU();
  ~RealSparseLU();
  RealSparseLU(const RealSparseLU&) = delete;
  RealSparseLU& operator=(const RealSparseLU&) = delete;

  // Analyzes and factors the n x n matrix of the compressed-column arrays (duplicates not
  // allowed). False when KLU finds it singular.
  bool factor(int n, const std::vector<int>& col_ptr, const std::vector<int>& row_idx,
              const std::vector<double>& values);
  // Solves A x = b (transpose: A^T x = b) in place for k right-hand sides stored one after
  // the other (k x n values).
  void solve(double* b, int k) const;
  void solve_transpose(double* b, int k) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gridrl::powerflow
