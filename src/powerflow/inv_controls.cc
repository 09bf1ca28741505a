#include "powerflow/inv_controls.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/error.h"
#include "common/strings.h"
#include "model/pv_output.h"

namespace gridrl::powerflow {
namespace {

using model::InvControl;
using model::InvControlState;
using model::PVSystem;

// Pascal's Math.Sign.
double sign(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }

std::string label(const InvControl& ic) { return "InvControl." + ic.name; }

bool volt_var(const InvControl& ic) { return ic.vv_vw || ic.mode == InvControl::Mode::kVoltVar; }
bool volt_watt(const InvControl& ic) { return ic.vv_vw || ic.mode == InvControl::Mode::kVoltWatt; }

model::XYCurve& curve(model::Circuit& c, const InvControl& ic, const std::string& name,
                      const char* prop) {
  model::XYCurve* xy = name.empty() ? nullptr : c.xycurves.find(name);
  if (xy == nullptr) {
    throw Error(
        ic.defined_at,
        label(ic) + ": " +
            (ic.vv_vw ? std::string("CombiMode=VV_VW")
                      : std::string("Mode=") +
                            (ic.mode == InvControl::Mode::kVoltVar ? "VOLTVAR" : "VOLTWATT")) +
            " needs " + prop + " (an XYCurve)");
  }
  model::check_curve(*xy);
  return *xy;
}

// The conditions the PVSystem's output is evaluated at in the present solution.
model::PvConditions conditions(const PVSystem& pv, const model::Circuit& c) {
  return model::pv_conditions(pv, c, c.settings.mode, c.settings.time.hours());
}

// The PVSystem's rated line-to-neutral voltage (TPVsystemObj's VBase), volts.
double pv_vbase_v(const PVSystem& pv) {
  return (pv.phases == 2 || pv.phases == 3) ? pv.kv * 1000.0 / std::sqrt(3.0) : pv.kv * 1000.0;
}

// GetMonVoltage: the PVSystem's terminal voltages (each phase conductor to ground), volts,
// reduced by monVoltageCalc.
double monitored_voltage(const PowerFlow& pf, const InvControl& ic, const PVSystem& pv,
                         int injection) {
  const Injection& inj = pf.injection(injection);
  const std::vector<cplx>& v = pf.voltages();
  const int n = pv.phases;
  auto vmag = [&](int j) {
    const int node = inj.from[static_cast<size_t>(j)];
    return node == kGround ? 0.0 : std::abs(v[static_cast<size_t>(node)]);
  };
  if (ic.mon_phase == -1) {
    double sum = 0;
    for (int j = 0; j < n; ++j) sum += vmag(j);
    return sum / n;
  }
  if (ic.mon_phase == -2) {
    double m = 0;
    for (int j = 0; j < n; ++j) m = std::max(m, vmag(j));
    return m;
  }
  if (ic.mon_phase == -3) {
    double m = 1.0e50;
    for (int j = 0; j < n; ++j) m = std::min(m, vmag(j));
    return m;
  }
  if (ic.mon_phase > n) {
    throw Error(ic.defined_at, label(ic) + ": monVoltageCalc=" + std::to_string(ic.mon_phase) +
                                   " but PVSystem." + pv.name + " has " + std::to_string(n) +
                                   " phase(s)");
  }
  return vmag(ic.mon_phase - 1);
}

double window_average(const InvControlState& s) {
  return s.window_v.empty() ? 0.0 : s.window_sum / static_cast<double>(s.window_v.size());
}

// TRollAvgWindow.Add with the window length `len_s` (whole seconds: the buffer length too).
void window_add(InvControlState* s, double v, double h, int len_s) {
  if (len_s == 0) v = 0.0;
  if (!s->window_v.empty() && s->window_full) {
    s->window_sum -= s->window_v.front();
    s->window_v.erase(s->window_v.begin());
    s->window_v.push_back(v);
    s->window_s.erase(s->window_s.begin());
    s->window_s.push_back(h);
    s->window_sum += v;
    s->window_time_sum = s->window_time_sum - s->window_s.front() + h;
    return;
  }
  s->window_v.push_back(v);
  s->window_s.push_back(h);
  s->window_sum += v;
  s->window_time_sum += h;
  if (s->window_time_sum > len_s) s->window_full = true;
  if (static_cast<int>(s->window_v.size()) == len_s) s->window_full = true;
}

// UpdateDERParameters: the PVSystem as it is now.
void read_pvsystem(const model::Circuit& c, const PVSystem& pv, InvControlState* s) {
  const model::PvOutput out = model::pv_output(pv, c, conditions(pv, c));
  s->vbase_v = pv_vbase_v(pv);
  s->var_follow_inverter = pv.var_follow_inverter;
  s->inverter_on = pv.inverter_on;
  s->kw = out.p_kw;
  s->kvar = out.q_kvar;
  s->kva = pv.kva;
  s->kvar_limit = pv.kvar_max;
  s->kvar_limit_neg = pv.kvar_max_abs;
  s->current_kvar_limit = out.kvar_limit;
  s->current_kvar_limit_neg = out.kvar_limit_neg;
  s->pmpp = pv.pmpp;
  s->pu_pmpp = pv.pu_pmpp;
  s->eff_factor = out.eff_factor;
  s->panel_kw = out.panel_kw;
  s->watt_priority = pv.watt_priority;
}

// Calc_QHeadRoom.
void q_headroom(const InvControl& ic, InvControlState* s) {
  if (!ic.ref_var_max) {
    s->q_headroom = std::fabs(s->kw) < s->kva ? std::sqrt(s->kva * s->kva - s->kw * s->kw) : 0.0;
    s->q_headroom_neg = s->q_headroom;
  } else {
    s->q_headroom = s->kvar_limit;
    s->q_headroom_neg = s->kvar_limit_neg;
  }
  if (s->q_headroom == 0.0) s->q_headroom = s->kvar_limit;
  if (s->q_headroom_neg == 0.0) s->q_headroom_neg = s->kvar_limit_neg;
}

// Calc_PBase.
void p_base(const InvControl& ic, InvControlState* s) {
  switch (ic.watt_axis) {
    case InvControl::WattAxis::kPAvailable:
      s->p_base = s->panel_kw * s->eff_factor;
      break;
    case InvControl::WattAxis::kPmpp:
      s->p_base = s->pmpp;
      break;
    case InvControl::WattAxis::kPctPmpp:
      s->p_base = s->pmpp * s->pu_pmpp;
      break;
    case InvControl::WattAxis::kKvaRating:
      s->p_base = s->kva;
      break;
  }
}

// Check_Qlimits: the largest per-unit kvar the limits leave for the desired q, and volt-var's
// state flag: the sign of q beyond 0.005 pu, 0.2 x sign at a kvar limit, 0.6 x sign (0 for a
// tiny q or none left) when wattPriority holds it.
void q_limits(const InvControl& ic, InvControlState* s, double q) {
  constexpr double kIdlePu = 0.005;
  s->vv_operation = q < -kIdlePu ? -1.0 : (q > kIdlePu ? 1.0 : 0.0);
  s->q_desire_limited_pu = 1.0;
  double limit_pu = s->current_kvar_limit / s->q_headroom;
  double limit_neg_pu = s->current_kvar_limit_neg / s->q_headroom_neg;
  if (limit_pu > s->q_desire_limited_pu) limit_pu = s->q_desire_limited_pu;
  if (limit_neg_pu > s->q_desire_limited_pu) limit_neg_pu = s->q_desire_limited_pu;
  if (q > 0.0 && std::fabs(q) >= std::fabs(limit_pu)) {
    s->vv_operation = 0.2 * sign(q);
    s->q_desire_limited_pu = limit_pu * sign(q);
  } else if (q < 0.0 && std::fabs(q) >= std::fabs(limit_neg_pu)) {
    s->vv_operation = 0.2 * sign(q);
    s->q_desire_limited_pu = limit_neg_pu * sign(q);
  }
  if (s->watt_priority && ic.ref_var_max) {
    const double avail = std::sqrt(s->kva * s->kva - s->kw * s->kw);
    const double q_p = q >= 0.0 ? avail / s->q_headroom : avail / s->q_headroom_neg;
    if (std::fabs(q_p) < std::fabs(s->q_desire_limited_pu) && std::fabs(q_p) < std::fabs(q)) {
      constexpr double kEpsilon = 1e-12;  // OpenDSS's epsilon (DSSGlobals)
      s->vv_operation =
          std::fabs(q) < 0.01 / 100 || std::fabs(q_p) < kEpsilon ? 0.0 : 0.6 * sign(q);
      s->q_desire_limited_pu = q_p * sign(q);
    }
  }
}

// Check_Plimits: the largest per-unit kW the limits leave for the desired p, and volt-watt's
// state flag: 1 when the curve asks for less than full power, unless the kVA or %Pmpp limits.
void p_limits(InvControlState* s, double p) {
  s->p_limit_limited_pu = 1.0;
  if (p < 1.0) s->vw_operation = 1.0;
  const double pct_limit = s->pu_pmpp * s->pmpp;
  if (!s->watt_priority) {
    const double p_left = std::sqrt(s->kva * s->kva - s->kvar * s->kvar);
    if (p_left < std::fabs(p) * s->p_base) {
      s->p_limit_limited_pu = p_left / s->p_base * sign(p);
      s->vw_operation = 0.0;
    }
  }
  if (std::fabs(p) * s->p_base > pct_limit) {
    s->vw_operation = 0.0;
    s->p_limit_limited_pu = pct_limit / s->p_base * sign(p);
  }
}

// Change_deltaQ_factor and Change_deltaP_factor (which share the previous voltage change).
// Free Pascal gives real constants such as 0.1 or 0.8 the 80-bit Extended type on x86-64
// Linux, where dss_capi is built: the comparisons and steps below are made in that precision
// (a factor of 0.2 held as a double is above the constant 0.2, so it steps down to 0.1), and
// only the stored factor is rounded to double. long double is that type here.
using Ext = long double;

// One of a factor's four rules: when the voltage change is above (or below) `ratio` times the
// previous one and the factor above (below) `bound`, the factor moves by `step`.
struct FactorRule {
  bool change_above;
  Ext ratio, bound, step;
};

// The first rule that holds moves the factor; then the present change becomes the previous.
void adapt_factor(const FactorRule (&rules)[4], double* factor, InvControlState* s) {
  const Ext dv = std::fabs(s->v_present_pu - s->v_prior_pu);
  const Ext old = s->delta_v_old;
  if (s->delta_v_old >= 0.0) {
    for (const FactorRule& r : rules) {
      const bool holds = r.change_above ? dv > r.ratio * old && *factor > r.bound
                                        : dv < r.ratio * old && *factor < r.bound;
      if (holds) {
        *factor = static_cast<double>(*factor + r.step);
        break;
      }
    }
  }
  s->delta_v_old = std::fabs(s->v_present_pu - s->v_prior_pu);
}

void adapt_delta_q(InvControlState* s) {
  static constexpr FactorRule kRules[4] = {{true, 0.8L, 0.2L, -0.1L},
                                           {true, 0.6L, 0.2L, -0.05L},
                                           {false, 0.2L, 0.9L, 0.1L},
                                           {false, 0.4L, 0.9L, 0.05L}};
  adapt_factor(kRules, &s->delta_q_factor, s);
}

void adapt_delta_p(InvControlState* s) {
  static constexpr FactorRule kRules[4] = {{true, 0.9L, 0.2L, -0.1L},
                                           {true, 0.8L, 0.1L, -0.05L},
                                           {false, 0.2L, 0.9L, 0.05L},
                                           {false, 0.1L, 0.9L, 0.1L}};
  adapt_factor(kRules, &s->delta_p_factor, s);
}

// CalcVoltVar_vars (the linear model, no hysteresis).
void volt_var_kvar(const InvControl& ic, InvControlState* s) {
  double dq = s->q_desire_end_pu >= 0.0 ? s->q_desire_end_pu * s->q_headroom
                                        : s->q_desire_end_pu * s->q_headroom_neg;
  dq -= s->q_old_kvar;
  if (ic.delta_q_factor == -1.0) {
    adapt_delta_q(s);
  } else {
    s->delta_q_factor = ic.delta_q_factor;
  }
  s->q_desired_kvar = s->q_old_kvar + dq * s->delta_q_factor;
}

// CalcVoltWatt_watts.
void volt_watt_kw(const InvControl& ic, InvControlState* s, int iteration) {
  const double desired_pu = s->kw_out_desired / s->p_base;
  if ((s->p_limit_end_pu < 1.0 && s->p_limit_end_pu <= std::fabs(desired_pu)) ||
      s->flag_vw_operates) {
    if (iteration == 1) s->p_old_vw_pu = std::fabs(desired_pu);
    s->flag_vw_operates = true;
    const double dp = s->p_limit_end_pu - s->p_old_vw_pu;
    if (ic.delta_p_factor == -1.0) {
      adapt_delta_p(s);
    } else {
      s->delta_p_factor = ic.delta_p_factor;
    }
    s->p_limit_vw_kw = (s->p_old_vw_pu + dp * s->delta_p_factor) * s->p_base;
  } else {
    s->p_limit_vw_kw = s->p_limit_end_pu * s->p_base;
  }
}

// What Sample writes into the PVSystem's state variables (Set_Variable 5, 7, 8), before it
// decides anything: the voltage on the curves' x axis and the flags of the functions it runs.
void report_states(const InvControl& ic, const InvControlState& s, PVSystem* pv) {
  pv->reported_vreg_pu = s.v_present_pu;
  if (volt_var(ic)) pv->reported_vv_operation = s.vv_operation;
  if (volt_watt(ic)) pv->reported_vw_operation = s.vw_operation;
}

// The end of a volt-watt action: the flag drops when the PVSystem delivers more than 0.01%
// off its kW limit (the limit did not bind). Alone, a zero limit leaves the flag; under VV_VW
// the ratio is taken anyway (0/0 is NaN: kept; x/0 is infinite: dropped), as OpenDSS does.
void vw_flag_after_action(const InvControl& ic, const PVSystem& pv, double p_kw,
                          InvControlState* s) {
  // TPVsystemObj.PresentkW, from the per-phase power it keeps.
  const double present_kw = 1000.0 * p_kw / pv.phases * 0.001 * pv.phases;
  const double limit = s->p_limit_vw_kw;
  if (!ic.vv_vw && !(std::fabs(limit) > 0.0)) return;
  if (std::fabs(present_kw - limit) / limit > 0.0001) s->vw_operation = 0;
}

}  // namespace

bool has_invcontrols(const model::Circuit& circuit) {
  for (const InvControl& ic : circuit.invcontrols.items()) {
    if (ic.enabled && !ic.ders.empty()) return true;
  }
  return false;
}

int sample_invcontrol(PowerFlow* pf, size_t k, int iteration) {
  model::Circuit& c = pf->circuit();
  InvControl& ic = c.invcontrols.items()[k];
  if (!ic.enabled) return 0;
  int pushes = 0;
  for (InvControlState& s : ic.ders) {
    PVSystem& pv = c.pvsystems.items()[s.pv];
    const int injection = pf->pv_injection(s.pv);
    if (injection < 0) continue;  // disabled since
    read_pvsystem(c, pv, &s);
    const double v = monitored_voltage(*pf, ic, pv, injection);
    if (iteration == 1) s.v_prior_pu = s.v_present_pu;
    s.kw_out_desired = s.kw;
    const double avg = window_average(s);
    if (ic.curve_x_ref == InvControl::CurveXRef::kAvg && avg != 0.0) {
      s.v_present_pu = v / avg;
    } else if (ic.curve_x_ref == InvControl::CurveXRef::kRavg && avg != 0.0) {
      s.v_present_pu = avg / s.vbase_v;
    } else {
      s.v_present_pu = v / s.vbase_v;
    }
    const bool first = iteration == 1;
    const bool v_moved = std::fabs(s.v_present_pu - s.v_prior_pu) > ic.voltage_change_tolerance;
    report_states(ic, s, &pv);
    // A queued change clears the function's flag until its action sets it again.
    const auto queue_vw = [&] {
      s.vw_operation = 0;
      s.pending = true;
      ++pushes;
    };
    const auto queue_vv = [&] {
      s.vv_operation = 0;
      s.pending = true;
      ++pushes;
    };
    if (ic.vv_vw) {
      if (!s.inverter_on && s.var_follow_inverter) continue;
      curve(c, ic, ic.voltwatt_curve, "voltwatt_curve");
      curve(c, ic, ic.vvc_curve, "vvc_curve1");
      pv.vw_mode = true;
      if (v_moved || std::fabs(s.p_limit_end_pu - s.p_old_vw_pu) > ic.active_p_change_tolerance ||
          first) {
        queue_vw();
      }
      if (v_moved ||
          std::fabs(std::fabs(s.q_output_pu) - std::fabs(s.q_desire_end_pu)) >
              ic.var_change_tolerance ||
          first) {
        queue_vv();
      }
    } else if (ic.mode == InvControl::Mode::kVoltWatt) {
      if (!s.inverter_on) continue;
      curve(c, ic, ic.voltwatt_curve, "voltwatt_curve");
      pv.vw_mode = true;
      if (v_moved || std::fabs(s.p_limit_end_pu - s.p_old_vw_pu) > ic.active_p_change_tolerance ||
          first) {
        queue_vw();
      }
    } else if (ic.mode == InvControl::Mode::kVoltVar) {
      if (!s.inverter_on && s.var_follow_inverter) continue;
      curve(c, ic, ic.vvc_curve, "vvc_curve1");
      if (v_moved ||
          std::fabs(std::fabs(s.q_output_pu) - std::fabs(s.q_desire_end_pu)) >
              ic.var_change_tolerance ||
          first) {
        queue_vv();
      }
    }
  }
  return pushes;
}

void act_invcontrol(PowerFlow* pf, size_t k, int iteration, std::vector<std::string>* actions) {
  model::Circuit& c = pf->circuit();
  InvControl& ic = c.invcontrols.items()[k];
  for (InvControlState& s : ic.ders) {
    q_headroom(ic, &s);
    p_base(ic, &s);
    if (!s.pending) continue;
    s.pending = false;
    PVSystem& pv = c.pvsystems.items()[s.pv];
    const int injection = pf->pv_injection(s.pv);
    if (injection < 0) continue;
    const bool vv = volt_var(ic), vw = volt_watt(ic);
    if (vv) {
      s.q_desire_vv_pu =
          model::curve_y_resuming(curve(c, ic, ic.vvc_curve, "vvc_curve1"), s.v_present_pu);
      q_limits(ic, &s, s.q_desire_vv_pu);
      s.q_desire_end_pu = std::min(std::fabs(s.q_desire_vv_pu), std::fabs(s.q_desire_limited_pu)) *
                          sign(s.q_desire_vv_pu);
    }
    if (vw) {
      s.p_limit_vw_pu = model::curve_y_resuming(curve(c, ic, ic.voltwatt_curve, "voltwatt_curve"),
                                                s.v_present_pu);
      p_limits(&s, s.p_limit_vw_pu);
      s.p_limit_end_pu = std::min(std::fabs(s.p_limit_limited_pu), std::fabs(s.p_limit_vw_pu)) *
                         sign(s.p_limit_vw_pu);
      volt_watt_kw(ic, &s, iteration);
    }
    if (vv) volt_var_kvar(ic, &s);
    // The PVSystem's requests, then its output at them (SetNominalDEROutput).
    pv.vw_mode = vw;
    if (vv) {
      pv.kvar_given = true;  // varMode KVAR
      pv.kvar = s.q_desired_kvar;
    }
    if (vw) pv.kw_requested = s.p_limit_vw_kw;
    const model::PvOutput out = model::pv_solve_output(pv, c, conditions(pv, c));
    pv.inverter_on = out.inverter_on;
    pv.kvar_out = out.q_kvar;
    pf->set_injection_power(injection, -out.p_kw, -out.q_kvar);
    s.v_prior_pu = s.v_present_pu;
    std::string line = label(ic) + ": PVSystem." + pv.name;
    if (vv) {
      s.q_output_pu =
          s.q_desired_kvar >= 0.0 ? out.q_kvar / s.q_headroom : out.q_kvar / s.q_headroom_neg;
      s.q_old_kvar = out.q_kvar;
      line += " kvar " + number_text(out.q_kvar);
    }
    if (vw) {
      s.p_old_vw_pu = s.p_limit_vw_kw / s.p_base;
      vw_flag_after_action(ic, pv, out.p_kw, &s);
      line += " kW " + number_text(out.p_kw) + " (limit " + number_text(s.p_limit_vw_kw) + ")";
    }
    if (actions != nullptr) actions->push_back(line);
  }
}

void end_invcontrol_step(PowerFlow* pf, double step_s) {
  model::Circuit& c = pf->circuit();
  for (InvControl& ic : c.invcontrols.items()) {
    if (!ic.enabled) continue;
    for (InvControlState& s : ic.ders) {
      PVSystem& pv = c.pvsystems.items()[s.pv];
      pv.vw_mode = false;
      s.flag_vw_operates = false;
      s.vv_operation = 0;
      s.vw_operation = 0;
      s.delta_p_factor = 0.5;
      const int injection = pf->pv_injection(s.pv);
      if (injection < 0) continue;
      window_add(&s, monitored_voltage(*pf, ic, pv, injection), step_s, ic.avg_window_s);
    }
  }
}

}  // namespace gridrl::powerflow
