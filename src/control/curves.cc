#include "control/curves.h"

namespace gridrl::control {
namespace {

double lerp(double x, double x0, double y0, double x1, double y1) {
  return y0 + (y1 - y0) * (x - x0) / (x1 - x0);
}

}  // namespace

double volt_var_q_pu(const VoltVarCurve& c, double v) {
  if (v <= c.v1) return c.q1;
  if (v <= c.v2) return lerp(v, c.v1, c.q1, c.v2, c.q2);
  if (v <= c.v3) return c.v3 > c.v2 ? lerp(v, c.v2, c.q2, c.v3, c.q3) : c.q2;
  if (v <= c.v4) return lerp(v, c.v3, c.q3, c.v4, c.q4);
  return c.q4;
}

double volt_watt_p_pu(const VoltWattCurve& c, double v) {
  if (v <= c.v1) return c.p1;
  if (v >= c.v2) return c.p2;
  return lerp(v, c.v1, c.p1, c.v2, c.p2);
}

}  // namespace gridrl::control
