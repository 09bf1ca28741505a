#include "model/pv_output.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"
#include "common/strings.h"

namespace gridrl::model {
namespace {

// Pascal's Math.Sign: -1, 0 or 1.
double sign(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }

std::string pv_label(const PVSystem& pv) { return "PVSystem." + pv.name; }

// The element `name` names in `list`; nullptr for no name. A name that names nothing is an
// Error at the PVSystem: the property already refuses one when it is set and objects are never
// removed (only Clear removes all), so this only guards the lookups.
template <class T>
const T* named(const ElementList<T>& list, const std::string& name, const char* cls,
               const PVSystem& pv) {
  if (name.empty()) return nullptr;
  const T* found = list.find(name);
  if (found == nullptr) {
    throw Error(pv.defined_at,
                pv_label(pv) + " names " + cls + " '" + name + "', which is not defined");
  }
  return found;
}

// The irradiance shape of `mode` and the hour offset it is read at (CalcDailyMult,
// CalcYearlyMult, CalcDutyMult: DutyStart shifts the yearly and duty shapes, not the daily).
const LoadShape* irradiance_shape(const PVSystem& pv, const Circuit& c, SolveMode mode,
                                  double* offset_h) {
  *offset_h = 0;
  const std::string& own = mode == SolveMode::kYearly ? pv.yearly
                           : mode == SolveMode::kDuty ? pv.duty
                                                      : pv.daily;
  if (mode != SolveMode::kDaily && !own.empty()) {
    *offset_h = pv.duty_start_h;
    return named(c.loadshapes, own, "LoadShape", pv);
  }
  return named(c.loadshapes, pv.daily, "LoadShape", pv);
}

// The temperature shape of `mode` (CalcDailyTemperature and its yearly and duty forms, which
// fall back to the daily one; no offset).
const TShape* temperature_shape(const PVSystem& pv, const Circuit& c, SolveMode mode) {
  const std::string& own = mode == SolveMode::kYearly ? pv.tyearly
                           : mode == SolveMode::kDuty ? pv.tduty
                                                      : pv.tdaily;
  return named(c.tshapes, own.empty() ? pv.tdaily : own, "TShape", pv);
}

// ComputePanelPower's TempFactor: the P-TCurve at the temperature, 1 without one.
double temp_factor(const PVSystem& pv, const Circuit& c, const PvConditions& at) {
  const XYCurve* pt = named(c.xycurves, pv.p_t_curve, "XYCurve", pv);
  return pt != nullptr ? curve_y_at(*pt, at.temperature_c) : 1.0;
}

// ComputePanelPower: irradiance x shape x Pmpp x the P-TCurve's factor, in OpenDSS's order.
double panel_kw(const PVSystem& pv, const PvConditions& at, double temp_factor) {
  return pv.irradiance * at.shape_factor * pv.pmpp * temp_factor;
}

double cutin_kw(const PVSystem& pv) { return pv.pct_cutin * pv.kva / 100.0; }
double cutout_kw(const PVSystem& pv) { return pv.pct_cutout * pv.kva / 100.0; }

// ComputeInverterPower's state: an inverter that is on stays on unless the panel falls below
// the cut-out; one that is off comes on at the cut-in.
bool next_inverter_state(const PVSystem& pv, double panel) {
  if (pv.inverter_on) return !(panel < cutout_kw(pv));
  return panel >= cutin_kw(pv);
}

// kWOut_Calc with the efficiency of the EffCurve at panel kW / kVA: the AC power, capped at
// Pmpp x %Pmpp.
double inverter_kw(const PVSystem& pv, const Circuit& c, double panel) {
  const XYCurve* eff = named(c.xycurves, pv.eff_curve, "XYCurve", pv);
  const double eff_factor = eff != nullptr ? curve_y_at(*eff, panel / pv.kva) : 1.0;
  const double pac = panel * eff_factor;
  // Under an InvControl's volt-watt function the limit is its request, not %Pmpp.
  const double limit_kw = pv.vw_mode ? pv.kw_requested : pv.pmpp * pv.pu_pmpp;
  return pac > limit_kw ? limit_kw : pac;
}

// The straight-line limits below %PminkvarMax (-1: off), as ComputeInverterPower reads them.
struct PminLimits {
  double no_vars = -1, kvar_ramp = -1;  // kW
  double cutout_ac_kw = 0;              // the cut-out's AC power (after the EffCurve)
};

// The kvar limit of the ramp at kW `kw` for a kvar of sign `s` (0 when s is 0), setting the
// limit in force of that sign.
double ramp_limit(const PVSystem& pv, const PminLimits& m, double kw, double s, PvOutput* out) {
  double q = 0.0;
  if (s > 0.0) {
    q = pv.kvar_max / m.kvar_ramp * std::fabs(kw);
    out->kvar_limit = q;
  } else if (s < 0.0) {
    q = pv.kvar_max_abs / m.kvar_ramp * std::fabs(kw);
    out->kvar_limit_neg = q;
  }
  return q;
}

// ComputeInverterPower's pf rule (varMode PF). A kvar beyond either limit becomes the limit of
// its own sign, as OpenDSS writes the test: a positive kvar that exceeds only kvarMaxAbs is
// set to kvarMax. PFpriority then sets kW from that kvar at the pf. Below %PminkvarMax the
// ramp limits it instead (no PFpriority).
void pf_kvar(const PVSystem& pv, const PminLimits& m, double* kw, double* kvar, PvOutput* out) {
  if (pv.pf == 1.0) {
    *kvar = 0.0;
    return;
  }
  *kvar = *kw * std::sqrt(1.0 / (pv.pf * pv.pf) - 1.0) * sign(pv.pf);
  if (std::fabs(*kw) < m.kvar_ramp) {
    if (std::fabs(*kw) >= std::max(m.no_vars, m.cutout_ac_kw)) {
      const double q = ramp_limit(pv, m, *kw, *kvar, out);
      if (std::fabs(*kvar) > q) *kvar = q * sign(*kw) * sign(pv.pf);
    }
    return;
  }
  if (std::fabs(*kvar) > pv.kvar_max || std::fabs(*kvar) > pv.kvar_max_abs) {
    *kvar = (*kvar > 0.0 ? pv.kvar_max : pv.kvar_max_abs) * sign(*kw) * sign(pv.pf);
    if (pv.pf_priority) *kw = *kvar * std::sqrt(1.0 / (1.0 - pv.pf * pv.pf) - 1.0) * sign(pv.pf);
  }
}

// ComputeInverterPower's kvar rule (varMode KVAR): the kvar given, limited to kvarMax or
// kvarMaxAbs; with PFpriority kW is reduced to the pf the given kvar had (temp_pf, also used
// by the kVA limit). Below %PminkvarMax the ramp limits it; under both %PminNoVars and the
// cut-out's AC power OpenDSS leaves the kvar of the last evaluation.
void given_kvar(const PVSystem& pv, const PminLimits& m, double* kw, double* kvar, double* temp_pf,
                PvOutput* out) {
  const double req = pv.kvar;
  if (std::fabs(*kw) < m.kvar_ramp) {
    if (std::fabs(*kw) >= std::max(m.no_vars, m.cutout_ac_kw)) {
      const double q = ramp_limit(pv, m, *kw, req, out);
      *kvar = std::fabs(req) > q ? q * sign(req) : req;
    } else {
      *kvar = pv.kvar_out;
    }
    return;
  }
  const bool over = (req > 0.0 && std::fabs(req) >= pv.kvar_max) ||
                    (req < 0.0 && std::fabs(req) >= pv.kvar_max_abs);
  if (!over) {
    *kvar = req;
    return;
  }
  *kvar = (req > 0.0 ? pv.kvar_max : pv.kvar_max_abs) * sign(req);
  if (pv.pf_priority && std::fabs(req) > 0.0) {
    *temp_pf = std::cos(std::atan(std::fabs(req / *kw)));
    *kw = std::fabs(*kvar) * std::sqrt(1.0 / (1.0 - *temp_pf * *temp_pf) - 1.0) * sign(*kw);
  }
}

// ComputeInverterPower's kVA limit, with its three priorities.
void limit_to_kva(const PVSystem& pv, double temp_pf, double* kw, double* kvar) {
  const double kva = pv.kva;
  if (!(std::sqrt(*kw * *kw + *kvar * *kvar) > kva)) return;
  if (!pv.kvar_given && pv.pf_priority) {
    *kw = kva * std::fabs(pv.pf);
    *kvar = kva * std::sqrt(1 - pv.pf * pv.pf) * sign(pv.pf);
  } else if (pv.kvar_given && pv.pf_priority) {
    if (std::fabs(*kvar) == pv.kvar_max) {
      *kw = kva * std::fabs(temp_pf) * sign(*kw);
    } else {
      *kw = kva * std::fabs(std::cos(std::atan(pv.kvar / *kw))) * sign(*kw);
    }
    *kvar = kva * std::fabs(std::sin(std::acos(*kw / kva))) * sign(pv.kvar);
  } else if (pv.watt_priority) {
    if (*kw > kva) {
      *kw = kva;
      *kvar = 0.0;
    } else {
      *kvar = std::sqrt(kva * kva - *kw * *kw) * sign(*kvar);
    }
  } else {
    *kw = std::sqrt(kva * kva - *kvar * *kvar) * sign(*kw);
  }
}

void check_shape(const LoadShape* shape) {
  if (shape != nullptr) check_shape_for_time(*shape);
}

}  // namespace

PvConditions pv_conditions(const PVSystem& pv, const Circuit& c, SolveMode mode, double hour) {
  PvConditions at;
  at.temperature_c = pv.temperature_c;
  if (mode == SolveMode::kSnapshot) return at;
  double offset_h = 0;
  if (const LoadShape* shape = irradiance_shape(pv, c, mode, &offset_h)) {
    at.shape_factor = shape_factor_at(*shape, hour + offset_h).p;
  }
  if (const TShape* t = temperature_shape(pv, c, mode)) at.temperature_c = temperature_at(*t, hour);
  return at;
}

PvOutput pv_output(const PVSystem& pv, const Circuit& c, const PvConditions& at) {
  PvOutput out;
  out.temp_factor = temp_factor(pv, c, at);
  out.panel_kw = panel_kw(pv, at, out.temp_factor);
  out.inverter_on = next_inverter_state(pv, out.panel_kw);
  double kw = out.inverter_on ? inverter_kw(pv, c, out.panel_kw) : 0.0;
  if (out.inverter_on) {
    if (const XYCurve* eff = named(c.xycurves, pv.eff_curve, "XYCurve", pv)) {
      out.eff_factor = curve_y_at(*eff, out.panel_kw / pv.kva);
    }
  }
  double kvar = 0.0, temp_pf = 0.0;
  out.kvar_limit = pv.kvar_max;
  out.kvar_limit_neg = pv.kvar_max_abs;
  PminLimits m;
  if (pv.pct_pmin_no_vars > 0) m.no_vars = pv.pct_pmin_no_vars * pv.pmpp / 100.0;
  if (pv.pct_pmin_kvar_max > 0) m.kvar_ramp = pv.pct_pmin_kvar_max * pv.pmpp / 100.0;
  m.cutout_ac_kw = cutout_kw(pv);
  if (const XYCurve* eff = named(c.xycurves, pv.eff_curve, "XYCurve", pv)) {
    m.cutout_ac_kw *= curve_y_at(*eff, std::fabs(m.cutout_ac_kw) / pv.kva);
  }
  if (std::fabs(kw) < m.no_vars) {
    kvar = 0.0;
    out.kvar_limit = 0.0;
    out.kvar_limit_neg = 0.0;
  } else if (pv.kvar_given) {
    given_kvar(pv, m, &kw, &kvar, &temp_pf, &out);
  } else {
    pf_kvar(pv, m, &kw, &kvar, &out);
  }
  const bool no_vars = !out.inverter_on && pv.var_follow_inverter;
  if (no_vars) kvar = 0.0;
  limit_to_kva(pv, temp_pf, &kw, &kvar);
  if (no_vars) kvar = 0.0;
  if (!std::isfinite(kw) || !std::isfinite(kvar)) {
    throw Error(pv.defined_at, pv_label(pv) + ": no finite output (kvar " + number_text(kvar) +
                                   " above kVA " + number_text(pv.kva) +
                                   " leaves no kW: OpenDSS takes the square root of a negative "
                                   "number here; keep kvarMax and kvarMaxAbs within kVA)");
  }
  out.p_kw = kw;
  out.q_kvar = kvar;
  return out;
}

PvOutput pv_solve_output(const PVSystem& pv, const Circuit& c, const PvConditions& at) {
  const PvOutput out = pv_output(pv, c, at);
  const double in = cutin_kw(pv), cut = cutout_kw(pv);
  if (in < cut && out.panel_kw >= in && out.panel_kw < cut) {
    throw Error(pv.defined_at,
                pv_label(pv) + ": the panel's " + number_text(out.panel_kw) +
                    " kW lies between %cutin (" + number_text(in) + " kW) and %cutout (" +
                    number_text(cut) +
                    " kW), which are reversed: OpenDSS then switches the inverter on and off "
                    "at every evaluation of the output, so its result depends on how often it "
                    "evaluates; give %cutin >= %cutout");
  }
  return out;
}

const std::vector<std::string>& pv_variable_names() {
  static const std::vector<std::string> names = {"Irradiance",
                                                 "PanelkW",
                                                 "P_TFactor",
                                                 "Efficiency",
                                                 "Vreg",
                                                 "Vavg (DRC)",
                                                 "volt-var",
                                                 "volt-watt",
                                                 "DRC",
                                                 "VV_DRC",
                                                 "watt-pf",
                                                 "watt-var",
                                                 "kW_out_desired",
                                                 "Grid voltage",
                                                 "di/dt",
                                                 "it",
                                                 "it History",
                                                 "Rated VDC",
                                                 "Avg duty cycle",
                                                 "Target (Amps)",
                                                 "Series L",
                                                 "Max. Amps (phase)"};
  return names;
}

std::vector<double> pv_variables(const PVSystem& pv, const Circuit& c) {
  // OpenDSS's initial value of the states only an InvControl mode gridrl does not run sets.
  constexpr double kNeverSet = 9999;
  const PvConditions at = pv_conditions(pv, c, c.settings.mode, c.settings.time.hours());
  // The last evaluation's panel and efficiency: evaluating again at the same conditions gives
  // them unchanged (the inverter state it starts from is the one that evaluation left).
  const PvOutput out = pv_output(pv, c, at);
  return {pv.irradiance * at.shape_factor,
          out.panel_kw,
          out.temp_factor,
          out.eff_factor,
          pv.reported_vreg_pu,
          kNeverSet,  // Vavg (DRC)
          pv.reported_vv_operation,
          pv.reported_vw_operation,
          kNeverSet,  // DRC
          kNeverSet,  // VV_DRC
          kNeverSet,  // watt-pf
          kNeverSet,  // watt-var
          out.panel_kw * out.eff_factor,
          0,  // the inverter dynamics model's grid voltage, di/dt, it, it History
          0,
          0,
          0,
          pv.rated_vdc_v,
          0,  // its duty cycle, target current, series L, current limit
          0,
          0,
          0};
}

void check_pv_inputs(const PVSystem& pv, const Circuit& c, SolveMode mode) {
  if (const XYCurve* pt = named(c.xycurves, pv.p_t_curve, "XYCurve", pv)) check_curve(*pt);
  if (const XYCurve* eff = named(c.xycurves, pv.eff_curve, "XYCurve", pv)) check_curve(*eff);
  if (mode == SolveMode::kSnapshot) return;
  double offset_h = 0;
  check_shape(irradiance_shape(pv, c, mode, &offset_h));
  if (const TShape* t = temperature_shape(pv, c, mode)) check_tshape_for_time(*t);
}

void end_pvsystem_edit(PVSystem& pv, const Circuit& c) {
  const SolveMode mode = c.settings.mode;
  check_pv_inputs(pv, c, mode);
  const PvOutput out = pv_output(pv, c, pv_conditions(pv, c, mode, c.settings.time.hours()));
  pv.inverter_on = out.inverter_on;
  pv.kvar_out = out.q_kvar;
}

}  // namespace gridrl::model
