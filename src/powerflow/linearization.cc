#include "powerflow/linearization.h"

#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace gridrl::powerflow {
namespace {

using Triplets = std::vector<Eigen::Triplet<double, int>>;

// Adds the 2x2 real block [[a, b], [c, d]] at node block (r, c); ground rows/columns vanish.
void add_block(Triplets* t, int row, int col, double a, double b, double c, double d) {
  if (row < 0 || col < 0) return;
  t->emplace_back(2 * row, 2 * col, a);
  t->emplace_back(2 * row, 2 * col + 1, b);
  t->emplace_back(2 * row + 1, 2 * col, c);
  t->emplace_back(2 * row + 1, 2 * col + 1, d);
}

// A complex admittance y acting on (Re v, Im v): [[Re y, -Im y], [Im y, Re y]].
void add_complex(Triplets* t, int row, int col, cplx y, double sign) {
  add_block(t, row, col, sign * y.real(), -sign * y.imag(), sign * y.imag(), sign * y.real());
}

// dI/dv of a branch as a real 2x2 [[dIr/dvr, dIr/dvi], [dIi/dvr, dIi/dvi]], central
// differences with a step of 1e-6 of |v| (truncation ~1e-12, rounding ~1e-10 relative).
std::array<double, 4> current_derivative(const Injection& inj, cplx v) {
  const double h = 1e-6 * std::max(std::abs(v), 1e-3);
  const cplx dr = (inj.current(v + cplx(h, 0)) - inj.current(v - cplx(h, 0))) / (2 * h);
  const cplx di = (inj.current(v + cplx(0, h)) - inj.current(v - cplx(0, h))) / (2 * h);
  return {dr.real(), di.real(), dr.imag(), di.imag()};
}

cplx node_voltage(const std::vector<cplx>& v, int node) {
  return node >= 0 ? v[static_cast<size_t>(node)] : cplx(0, 0);
}

}  // namespace

Linearization::Linearization(const PowerFlow& pf) {
  const Network& net = pf.network();
  const int n = net.num_nodes();
  dimension_ = 2 * n;
  Triplets t;
  const std::vector<int>& col_ptr = net.col_ptr();
  const std::vector<int>& row_idx = net.row_idx();
  const std::vector<cplx>& y = pf.admittance_values();
  for (int c = 0; c < n; ++c) {
    for (int k = col_ptr[static_cast<size_t>(c)]; k < col_ptr[static_cast<size_t>(c) + 1]; ++k) {
      add_complex(&t, row_idx[static_cast<size_t>(k)], c, y[static_cast<size_t>(k)], 1.0);
    }
  }
  const std::vector<cplx>& v = pf.voltages();
  for (int k = 0; k < pf.num_injections(); ++k) {
    const Injection& inj = pf.injection(k);
    first_input_.push_back(static_cast<int>(inputs_.size()));
    Injection unit_p = inj, unit_q = inj;  // the current is linear in the branch powers
    unit_p.set_power(1.0, 0.0);
    unit_q.set_power(0.0, 1.0);
    for (size_t b = 0; b < static_cast<size_t>(inj.branches); ++b) {
      const int f = inj.from[b], to = inj.to[b];
      const cplx vb = node_voltage(v, f) - node_voltage(v, to);
      const std::array<double, 4> j = current_derivative(inj, vb);
      const cplx yb = inj.y_in_matrix;
      // D = J - y_b, stamped with the branch's incidence (+ at from, - at to).
      const double d[4] = {j[0] - yb.real(), j[1] + yb.imag(), j[2] - yb.imag(), j[3] - yb.real()};
      add_block(&t, f, f, d[0], d[1], d[2], d[3]);
      add_block(&t, to, to, d[0], d[1], d[2], d[3]);
      add_block(&t, f, to, -d[0], -d[1], -d[2], -d[3]);
      add_block(&t, to, f, -d[0], -d[1], -d[2], -d[3]);
      inputs_.push_back({f, to, unit_p.current(vb), unit_q.current(vb)});
    }
  }
  first_input_.push_back(static_cast<int>(inputs_.size()));
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> k(dimension_, dimension_);
  k.setFromTriplets(t.begin(), t.end());
  k.makeCompressed();
  const std::vector<int> cp(k.outerIndexPtr(), k.outerIndexPtr() + dimension_ + 1);
  const std::vector<int> ri(k.innerIndexPtr(), k.innerIndexPtr() + k.nonZeros());
  const std::vector<double> vals(k.valuePtr(), k.valuePtr() + k.nonZeros());
  if (!lu_.factor(dimension_, cp, ri, vals)) {
    throw Error("the power flow's Jacobian is singular at this state (no linearization)");
  }
}

void Linearization::adjoints(double* gradients, int k) const { lu_.solve_transpose(gradients, k); }

void Linearization::injection_derivatives(const double* adjoint, int injection, double* per_kw,
                                          double* per_kvar) const {
  double dp = 0, dq = 0;
  const size_t end = static_cast<size_t>(first_input_[static_cast<size_t>(injection) + 1]);
  for (size_t b = static_cast<size_t>(first_input_[static_cast<size_t>(injection)]); b < end; ++b) {
    const BranchInput& in = inputs_[b];
    // lambda^T A_b dI: the from node takes +dI, the to node -dI.
    auto dot = [&](cplx di) {
      double s = 0;
      if (in.from >= 0)
        s += adjoint[2 * in.from] * di.real() + adjoint[2 * in.from + 1] * di.imag();
      if (in.to >= 0) s -= adjoint[2 * in.to] * di.real() + adjoint[2 * in.to + 1] * di.imag();
      return s;
    };
    dp -= dot(in.per_kw);
    dq -= dot(in.per_kvar);
  }
  *per_kw = dp;
  *per_kvar = dq;
}

}  // namespace gridrl::powerflow
