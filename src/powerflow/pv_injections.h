// The PVSystem injections of a power flow, set from the PV output rules (model/pv_output.h)
// whenever OpenDSS evaluates them: at every snapshot Solve and at every time step
// (TPVsystemObj.SetNominalDEROutput from InjCurrents). Each evaluation moves the inverter's
// cut-in/cut-out state, kept in the circuit's PVSystem.
#pragma once

#include "model/circuit.h"
#include "powerflow/solver.h"

namespace gridrl::powerflow {

// Sets every enabled PVSystem's injection to its output at `hour` in `mode`
// (model::pv_solve_output, whose Error it throws) and stores its inverter state. The
// PVSystems' inputs must have passed model::check_pv_inputs for `mode`.
void apply_pvsystems(PowerFlow* pf, model::SolveMode mode, double hour);

// A snapshot Solve's PV outputs: the curves checked, then apply_pvsystems in snapshot mode.
void apply_pv_snapshot(PowerFlow* pf);

}  // namespace gridrl::powerflow
