// Non-linear shunt elements (loads, PV systems) as OpenDSS models them: each branch draws a
// current that depends on its voltage (constant PQ, Z, |I|, CVR, with the vminpu/vmaxpu
// bands). The solver adds the compensation current  y_in_Y * V - I(V)  of every branch.
#pragma once

#include <array>
#include <complex>

#include "model/elements.h"

namespace gridrl::powerflow {

using cplx = std::complex<double>;

struct Injection {
  int model = 1;                // 1 const PQ, 2 const Z, 4 CVR, 5 const |I|
  bool interpolate_low = true;  // loads blend toward constant Z below vminpu; PV does not
  int branches = 0;             // number of phase branches (<= 3)
  std::array<int, 3> from{};    // node the branch current leaves the network at (or kGround)
  std::array<int, 3> to{};      // node it returns at (neutral or next phase), or kGround
  double vbase_v = 1;           // branch nominal voltage (LN for wye, LL for delta)
  double vminpu = 0.95, vmaxpu = 1.05, vlowpu = 0.5;
  double cvr_watts = 1, cvr_vars = 2;
  cplx y_in_matrix{0, 0};  // admittance this branch put into Y

  // Present consumption per branch (W, var); negative for generation. Set via set_power().
  double p_w = 0, q_var = 0;
  // Derived from p_w/q_var (kept in step by set_power).
  cplx yeq, yeq95, yeq105, yeq105i, ilow, m95, m95i;

  // Sets the total power over all branches (kW, kvar; consumption positive).
  void set_power(double p_kw_total, double q_kvar_total);
  // Branch current (amps, leaving `from`) at branch voltage v.
  cplx current(cplx v) const;
};

}  // namespace gridrl::powerflow
