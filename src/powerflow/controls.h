// RegControl and CapControl in OpenDSS's static control mode: after a converged solution,
// every control samples; the actions due soonest (smallest delay) are carried out; the circuit
// is re-solved from the present voltages; repeat up to MaxControlIter.
#pragma once

#include <string>
#include <vector>

#include "powerflow/control_devices.h"
#include "powerflow/solver.h"

namespace gridrl::powerflow {

struct ControlSummary {
  int control_iterations = 0;        // solves done, the first one included
  int total_iterations = 0;          // power-flow iterations over all of them
  bool controls_settled = true;      // false when MaxControlIter ran out with actions pending
  SolveSummary last;                 // the final power-flow solve
  std::vector<std::string> actions;  // "RegControl.reg1: tap +3 -> 1.01875", in order
};

// Solves and runs the static control loop (controls off when the circuit says
// ControlMode=OFF). Taps and capacitor states are written back into the circuit.
[[nodiscard]] ControlSummary solve_with_controls(PowerFlow* pf, const SolveOptions& options);

}  // namespace gridrl::powerflow
