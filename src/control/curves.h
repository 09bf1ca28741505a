// IEEE 1547-2018 Category B default curves (overridable). Reactive power is positive when the
// inverter injects (capacitive, raising voltage), in per unit of the inverter rating S.
#pragma once

namespace gridrl::control {

struct VoltVarCurve {
  double v1 = 0.92, v2 = 0.98, v3 = 1.02, v4 = 1.08;  // pu
  double q1 = 0.44, q2 = 0.0, q3 = 0.0, q4 = -0.44;   // pu of S
  bool IsValid() const { return v1 < v2 && v2 <= v3 && v3 < v4; }
};

struct VoltWattCurve {
  double v1 = 1.06, p1 = 1.0;  // below v1: full rated P
  double v2 = 1.10, p2 = 0.2;  // above v2: p2 of rated P (linear in between)
  bool IsValid() const { return v1 < v2 && p2 <= p1; }
};

// Piecewise-linear Volt-VAR: q (pu of S), flat beyond v1 and v4.
double volt_var_q_pu(const VoltVarCurve& c, double v_pu);
// Volt-Watt: the cap on active power, pu of rated P.
double volt_watt_p_pu(const VoltWattCurve& c, double v_pu);

}  // namespace gridrl::control
