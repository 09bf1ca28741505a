#include "oracle/linear_program.h"

#include <coin/ClpSimplex.hpp>
#include <limits>

namespace gridrl::oracle {

struct LinearProgram::Clp {
  ClpSimplex model;
  std::vector<double> objective;  // ours, so the value's sign never depends on CLP's sense
};

namespace {
// CLP's infinity is COIN_DBL_MAX; ours is the IEEE one.
double to_clp(double bound) {
  if (bound == std::numeric_limits<double>::infinity()) return COIN_DBL_MAX;
  if (bound == -std::numeric_limits<double>::infinity()) return -COIN_DBL_MAX;
  return bound;
}
std::vector<double> to_clp(const std::vector<double>& bounds) {
  std::vector<double> out(bounds.size());
  for (size_t k = 0; k < bounds.size(); ++k) out[k] = to_clp(bounds[k]);
  return out;
}
}  // namespace

LinearProgram::LinearProgram() : clp_(std::make_unique<Clp>()) {
  clp_->model.setLogLevel(0);
  clp_->model.setOptimizationDirection(-1);  // maximize
}

LinearProgram::~LinearProgram() = default;

void LinearProgram::load(const SparseColumns& a, const LpBounds& bounds,
                         const std::vector<double>& objective) {
  const std::vector<CoinBigIndex> starts(a.starts.begin(), a.starts.end());
  clp_->model.loadProblem(a.columns(), a.rows, starts.data(), a.row_index.data(), a.value.data(),
                          to_clp(bounds.col_lo).data(), to_clp(bounds.col_hi).data(),
                          objective.data(), to_clp(bounds.row_lo).data(),
                          to_clp(bounds.row_hi).data());
  clp_->model.setOptimizationDirection(-1);
  clp_->objective = objective;
}

void LinearProgram::set_column_bounds(int column, double lo, double hi) {
  clp_->model.setColumnBounds(column, to_clp(lo), to_clp(hi));
}

void LinearProgram::add_rows(const std::vector<int>& starts, const std::vector<int>& column,
                             const std::vector<double>& value, const std::vector<double>& lo,
                             const std::vector<double>& hi) {
  if (lo.empty()) return;
  const std::vector<CoinBigIndex> clp_starts(starts.begin(), starts.end());
  clp_->model.addRows(static_cast<int>(lo.size()), to_clp(lo).data(), to_clp(hi).data(),
                      clp_starts.data(), column.data(), value.data());
}

bool LinearProgram::solve() {
  clp_->model.dual();
  return clp_->model.isProvenOptimal();
}

std::vector<unsigned char> LinearProgram::basis() const {
  const unsigned char* status = clp_->model.statusArray();
  if (status == nullptr) return {};
  return {status, status + clp_->model.numberColumns() + clp_->model.numberRows()};
}

void LinearProgram::set_basis(const std::vector<unsigned char>& basis) {
  const size_t size = static_cast<size_t>(clp_->model.numberColumns() + clp_->model.numberRows());
  if (basis.size() == size) clp_->model.copyinStatus(basis.data());
}

bool LinearProgram::row_is_basic(int row) const {
  return clp_->model.getRowStatus(row) == ClpSimplex::basic;
}

int LinearProgram::last_iterations() const { return clp_->model.numberIterations(); }

const double* LinearProgram::solution() const { return clp_->model.primalColumnSolution(); }

double LinearProgram::objective_value() const {
  const double* x = solution();
  double sum = 0;
  for (size_t k = 0; k < clp_->objective.size(); ++k) sum += clp_->objective[k] * x[k];
  return sum;
}

int LinearProgram::rows() const { return clp_->model.numberRows(); }

}  // namespace gridrl::oracle
