// A PVSystem's output at one evaluation, as dss_capi's TPVsystemObj computes it (PVsystem.pas:
// SetNominalDEROutput, then ComputekWkvar = ComputePanelPower + ComputeInverterPower):
//
//   panel kW  = irradiance x shape(hour) x Pmpp x P-TCurve(temperature)          (DC)
//   inverter  : on -> off when panel kW < %cutout x kVA / 100,
//               off -> on when panel kW >= %cutin x kVA / 100 (the state carries over)
//   kW        = min(panel kW x EffCurve(panel kW / kVA), Pmpp x %Pmpp / 100) while on, else 0
//   kvar      = kW tan(acos pf) with pf's sign, or the kvar given; beyond kvarMax (kvarMaxAbs
//               when absorbing) it is set to that limit (PFpriority: kW follows, keeping pf)
//   kVA limit : when |S| > kVA, kvar is kept and kW reduced (default), kW kept and kvar
//               reduced (wattPriority), or pf kept (PFpriority)
//   varFollowInverter: no kvar while the inverter is off.
//   %PminNoVars: no kvar while kW is below it (x Pmpp / 100); %PminkvarMax: while kW is below
//               it (and at least %PminNoVars and the cut-out's AC power) the kvar limits are
//               kvarMax (kvarMaxAbs) x kW / (%PminkvarMax x Pmpp / 100).
//
// The shape's value and the temperature depend on the solution mode (pv_conditions): a
// snapshot takes irradiance and Temperature as given.
#pragma once

#include <string>
#include <vector>

#include "model/circuit.h"

namespace gridrl::model {

// What the panel sees at one evaluation: OpenDSS's ShapeFactor.re and TShapeValue.
struct PvConditions {
  double shape_factor = 1;    // multiplies the irradiance property
  double temperature_c = 25;  // the P-TCurve's x
};

// The conditions at `hour` in `mode`, as TPVsystemObj.SetNominalDEROutput picks them:
//   snapshot: factor 1, Temperature
//   daily:    daily shape at hour (1 without one), Tdaily at hour (else Temperature)
//   yearly:   yearly shape at hour + DutyStart, else as daily; Tyearly, else as daily
//   duty:     duty shape at hour + DutyStart, else as daily; Tduty, else as daily
// The shapes must have passed check_pv_inputs for `mode`.
PvConditions pv_conditions(const PVSystem& pv, const Circuit& circuit, SolveMode mode, double hour);

struct PvOutput {
  double temp_factor = 1;  // the P-TCurve's factor at the temperature (OpenDSS's TempFactor)
  double panel_kw = 0;     // DC power of the panel
  double eff_factor = 1;   // the EffCurve's efficiency while on (OpenDSS's EffFactor)
  // The kvar limits in force (OpenDSS's CurrentkvarLimit and CurrentkvarLimitNeg): kvarMax
  // and kvarMaxAbs, 0 below %PminNoVars, ramped below %PminkvarMax.
  double kvar_limit = 0, kvar_limit_neg = 0;
  double p_kw = 0, q_kvar = 0;  // delivered by the inverter (generation positive)
  bool inverter_on = true;      // the inverter's state after this evaluation
};

// The output under `at`, from the inverter state pv.inverter_on (not changed here). Throws
// Error when the rules give no finite power (kvar above kVA with the kW reduced: OpenDSS takes
// the square root of a negative number).
PvOutput pv_output(const PVSystem& pv, const Circuit& circuit, const PvConditions& at);

// pv_output for a solve or a time step. OpenDSS evaluates the output once or twice in a solve
// (once more when it rebuilds the element's Yprim), and with %cutin below %cutout a panel
// power between the two switches the inverter at every evaluation: the result would depend on
// that count, so such a PVSystem is an Error naming it.
PvOutput pv_solve_output(const PVSystem& pv, const Circuit& circuit, const PvConditions& at);

// The PVSystem's state variables, named and ordered as OpenDSS's (TPVsystemObj.VariableName
// and Get_Variable: 13 of its own, then 9 of the inverter dynamics model), valued as OpenDSS
// values them outside dynamics mode: irradiance x shape, panel kW, P-TCurve factor, efficiency
// and panel kW x efficiency from the output at the circuit's mode and hour; Vreg, volt-var and
// volt-watt as the InvControl last reported them; the DRC, VV_DRC, watt-pf and watt-var states
// (InvControl modes gridrl does not run) at their initial 9999; the dynamics' variables 0 but
// Rated VDC (kVDC). Not for a PVSystem with a DynamicEq, whose variables OpenDSS replaces.
const std::vector<std::string>& pv_variable_names();
std::vector<double> pv_variables(const PVSystem& pv, const Circuit& circuit);

// Throws Error (at the definition of what is wrong) unless every LoadShape, TShape and XYCurve
// the PVSystem uses in `mode` exists and can be used.
void check_pv_inputs(const PVSystem& pv, const Circuit& circuit, SolveMode mode);

// Ends an edit of a PVSystem as TPVsystemObj.RecalcElementData does: the output is evaluated
// at the circuit's mode and hour, which moves the inverter state.
void end_pvsystem_edit(PVSystem& pv, const Circuit& circuit);

}  // namespace gridrl::model
