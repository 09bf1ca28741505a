#include "powerflow/injections.h"

#include <algorithm>
#include <cmath>

namespace gridrl::powerflow {

void Injection::set_power(double p_kw_total, double q_kvar_total) {
  p_w = 1000.0 * p_kw_total / branches;
  q_var = 1000.0 * q_kvar_total / branches;
  yeq = cplx(p_w, -q_var) / (vbase_v * vbase_v);
  yeq95 = vminpu > 0 ? yeq / (vminpu * vminpu) : cplx(0, 0);
  yeq105 = vmaxpu > 0 ? yeq / (vmaxpu * vmaxpu) : yeq;
  yeq105i = vmaxpu > 0 ? yeq / vmaxpu : yeq;
  const double vlow = vlowpu * vbase_v;
  const double v95 = vminpu * vbase_v;
  ilow = yeq * vlow;
  const cplx i95 = yeq95 * v95;
  const double span = v95 - vlow;
  m95 = span != 0 ? (i95 - ilow) / span : cplx(0, 0);
  m95i = span != 0 ? (yeq * vbase_v - ilow) / span : cplx(0, 0);
}

cplx Injection::current(cplx v) const {
  if (model == 2) return yeq * v;
  const double vlow = vlowpu * vbase_v;
  const double v95 = vminpu * vbase_v;
  const double v105 = vmaxpu * vbase_v;
  // Far above every limit the current is constant-Z above vmaxpu and needs no |V|: decided on
  // |V|^2 with a margin (1e-9) far wider than the rounding of |V|^2 and of hypot, so it picks
  // the branch the |V| tests below pick, bitwise the same current without the hypot call
  // (10% of an environment step on 8500-Node, where PV pushes most loads above vmaxpu).
  const double top = std::max(v105, interpolate_low ? std::max(vlow, v95) : v95);
  const double x2 = v.real() * v.real() + v.imag() * v.imag();
  if (x2 > top * top * (1 + 1e-9)) return interpolate_low && model == 5 ? yeq105i * v : yeq105 * v;
  const double x = std::abs(v);
  if (!interpolate_low) {  // PVSystem: constant Z outside [vminpu, vmaxpu]
    if (x <= v95) return yeq95 * v;
    if (x > v105) return yeq105 * v;
    return std::conj(cplx(p_w, q_var) / v);
  }
  if (x <= vlow) return yeq * v;
  if (model == 5) {
    if (x <= v95) return (ilow + m95i * (x - vlow)) / x * v;
    if (x > v105) return yeq105i * v;
    return std::conj(cplx(p_w, q_var) / ((v / x) * vbase_v));
  }
  if (x <= v95) return (ilow + m95 * (x - vlow)) / x * v;
  if (x > v105) return yeq105 * v;
  if (model == 4) {
    const double r = x / vbase_v;
    const double watt_factor = cvr_watts == 1 ? r : std::pow(r, cvr_watts);
    cplx i = watt_factor > 0 ? std::conj(cplx(p_w * watt_factor, 0) / v) : cplx(0, 0);
    if (cvr_vars == 2) {
      i += cplx(0, 1) * yeq.imag() * v;
    } else if (x > 0) {
      const double var_factor = cvr_vars == 3 ? r * r * r : std::pow(r, cvr_vars);
      i += std::conj(cplx(0, q_var * var_factor) / v);
    }
    return i;
  }
  return std::conj(cplx(p_w, q_var) / v);
}

}  // namespace gridrl::powerflow
