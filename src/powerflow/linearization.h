// The power flow's exact linearization at a converged solution: how every node voltage moves
// when an injection's power changes, without a power flow per injection.
//
// The solved state satisfies the current balance R(V, x) = Y V - I_src - C(V, x) = 0, with
// C the compensation currents of the loads and PV systems (injections.h) and x their powers.
// In real form (unknowns Re V_n, Im V_n, interleaved) its Jacobian is
//   K = dR/dV = Y - sum_b A_b (y_b - J_b) A_b^T,
// y_b the admittance branch b put into Y, J_b = dI_b/dv_b the 2x2 real derivative of its
// current at its voltage (every load model of injections.h, bands included, by central
// differences of Injection::current: exact to ~1e-9 relative), A_b its incidence. For a
// scalar function f of the voltages with gradient g, the adjoint lambda = K^-T g gives
//   df/dx = -lambda^T dR/dx,  dR/dx = A_b dI_b/dx  (I_b is linear in the branch's P and Q).
// One factorization and one transpose solve per function replace a power flow per input.
//
//   Linearization lin(pf);                // pf solved and converged
//   std::vector<double> g(lin.dimension() * k);   // k gradients
//   lin.adjoints(g.data(), k);
//   lin.injection_derivatives(&g[0], inj, &df_dkw, &df_dkvar);
#pragma once

#include <vector>

#include "powerflow/solver.h"
#include "powerflow/sparse_lu.h"

namespace gridrl::powerflow {

class Linearization {
 public:
  // At pf's present voltages. Throws Error when the Jacobian is singular.
  explicit Linearization(const PowerFlow& pf);
  int dimension() const { return dimension_; }  // 2 x the system nodes
  // Turns k gradients (each dimension() values: df/dRe V_n, df/dIm V_n, per volt) into their
  // adjoints K^-T g, in place.
  void adjoints(double* gradients, int k) const;
  // df / d(kW consumed by injection k) and df / d(kvar consumed), from f's adjoint.
  void injection_derivatives(const double* adjoint, int injection, double* per_kw,
                             double* per_kvar) const;

 private:
  struct BranchInput {  // one phase branch of an injection
    int from = kGround, to = kGround;
    cplx per_kw, per_kvar;  // dI_b / d(kW, kvar of the injection's total), amps
  };
  int dimension_ = 0;
  std::vector<int> first_input_;  // per injection, into inputs_ (one past: the next's)
  std::vector<BranchInput> inputs_;
  RealSparseLU lu_;
};

}  // namespace gridrl::powerflow
