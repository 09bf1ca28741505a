// A linear program solved with COIN-OR CLP's simplex (Debian coinor-libclp-dev), for the
// oracle's sequential linear programming (step_optimum.h):
//
//   maximize  c'x   subject to  row_lo <= A x <= row_hi,  col_lo <= x <= col_hi
//
// Built column by column, solved, then changed in place (column bounds, rows added as cuts)
// and solved again from the last basis. CLP's headers stay out of this one.
#pragma once

#include <memory>
#include <vector>

namespace gridrl::oracle {

// A sparse matrix by columns, as CLP loads it.
struct SparseColumns {
  int rows = 0;
  std::vector<int> starts{0};  // column c is entries starts[c] .. starts[c+1]-1
  std::vector<int> row_index;
  std::vector<double> value;

  int columns() const { return static_cast<int>(starts.size()) - 1; }
  void add_entry(int row, double v) {
    row_index.push_back(row);
    value.push_back(v);
  }
  void end_column() { starts.push_back(static_cast<int>(row_index.size())); }
};

struct LpBounds {
  std::vector<double> col_lo, col_hi, row_lo, row_hi;
};

class LinearProgram {
 public:
  LinearProgram();
  ~LinearProgram();
  LinearProgram(const LinearProgram&) = delete;
  LinearProgram& operator=(const LinearProgram&) = delete;

  // Replaces the whole program. Infinite bounds are +-infinity (std::numeric_limits).
  void load(const SparseColumns& a, const LpBounds& bounds, const std::vector<double>& objective);
  void set_column_bounds(int column, double lo, double hi);
  // Adds the rows lo[r] <= sum_k value[k] x[column[k]] <= hi[r], row r with the entries starts[r]
  // .. starts[r+1]-1 of column and value. One append for them all instead of one per row: CLP
  // copies its whole matrix on every append, which on 8500-Node's dense sensitivities (millions of
  // entries) made a round of cuts take seconds.
  void add_rows(const std::vector<int>& starts, const std::vector<int>& column,
                const std::vector<double>& value, const std::vector<double>& lo,
                const std::vector<double>& hi);
  // Solves (dual simplex, warm-started after a change). True when CLP proves it optimal.
  bool solve();
  // The last solve's basis: one status per column, then per row (empty before a solve).
  std::vector<unsigned char> basis() const;
  // Starts the next solve from `basis` (as basis() gave it, for a program of the same shape):
  // after load() of a program next to the last one, the old basis is usually far fewer pivots
  // from the new optimum than a slack basis. Ignored when the sizes differ.
  void set_basis(const std::vector<unsigned char>& basis);
  bool row_is_basic(int row) const;  // in the last solve's basis
  int last_iterations() const;       // simplex pivots of the last solve
  const double* solution() const;    // one value per column, after an optimal solve
  double objective_value() const;    // c'x at the solution
  int rows() const;

 private:
  struct Clp;
  std::unique_ptr<Clp> clp_;
};

}  // namespace gridrl::oracle
