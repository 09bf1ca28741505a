// InvControl on PVSystems (volt-var, volt-watt, CombiMode=VV_VW) as dss_capi's
// TInvControlObj runs it, shared by the static control loop (controls.h) and the time-driven
// control queue (time_controls.h). Its state (model::InvControlState) lives in the circuit's
// InvControl, from one control iteration, Solve and time step to the next, as in OpenDSS.
//
// After a converged solution each InvControl samples every PVSystem it controls (Sample): the
// PVSystem's voltage v (the mean |V| of its phases over its rated line-to-neutral voltage, or
// monVoltageCalc's phase, max or min; voltage_curvex_ref=avg divides by the rolling average
// of the time steps' voltages, ravg takes that average) and its present output. It wants to act
// at the first control iteration of a Solve or step, or when v moved by more than
// VoltageChangeTolerance since its last action, or (volt-var) the kvar it got differs from the
// curve's by more than VarChangeTolerance (in per unit of its reference), or (volt-watt) its
// kW limit moved by more than ActivePChangeTolerance. Its action (DoPendingAction), with zero
// delay, moves each PVSystem part of the way to its curves:
//   volt-var:  Q* = vvc_curve1(v) x (the available kvar sqrt(kVA^2 - kW^2) under VARAVAL, or
//              kvarMax / kvarMaxAbs under VARMAX), limited to kvarMax / kvarMaxAbs;
//              kvar = Qold + deltaQ_factor x (Q* - Qold), Qold = the kvar it gave last (-1 at
//              first); the PVSystem takes it as its kvar (kvar mode).
//   volt-watt: P* = voltwatt_curve(v) x the base VoltwattYAxis names, limited to %Pmpp and to
//              the kW the kVA leaves beside the present kvar (unless wattPriority); once limited
//              the kW limit moves P = Pold + deltaP_factor x (P* - Pold) and the PVSystem's AC
//              power becomes min(panel x efficiency, P).
// deltaQ_factor or deltaP_factor -1 (the default) adapts the factor from 0.5 after the size of
// each voltage change against the one before (Change_deltaQ_factor / Change_deltaP_factor).
#pragma once

#include <string>
#include <vector>

#include "powerflow/solver.h"

namespace gridrl::powerflow {

// Samples InvControl `k` (enabled) at control iteration `iteration` (1: the first solve of a
// Solve or of a time step). Returns how many actions it queues (OpenDSS pushes one per
// PVSystem that wants a change, two under VV_VW when both functions do). Throws Error at the
// InvControl's definition when its mode's curve is missing or unusable.
int sample_invcontrol(PowerFlow* pf, size_t k, int iteration);

// InvControl `k`'s pending action: the new kvar and kW requests of the PVSystems that wanted
// one, and their injections in `pf`. One line per PVSystem in `actions`.
void act_invcontrol(PowerFlow* pf, size_t k, int iteration, std::vector<std::string>* actions);

// The end of a time step of `step_s` seconds (TInvControl.UpdateAll): every enabled InvControl
// adds its PVSystems' voltages to their rolling averages, and the volt-watt mode and factor
// start over for the next step.
void end_invcontrol_step(PowerFlow* pf, double step_s);

// Whether the circuit has an enabled InvControl controlling anything.
bool has_invcontrols(const model::Circuit& circuit);

}  // namespace gridrl::powerflow
