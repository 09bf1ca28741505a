// Where the feeder's regulators and switched capacitors stand in every hour of the load data.
//
// A real on-load tap changer holds its position until the voltage leaves its band, so the tap
// in a given hour depends on the hours before it, not only on that hour's load. Settling each
// episode's hour from one fixed starting tap instead puts the feeder head at whichever band
// edge that start approaches from (on the Iowa feeder the lower one, ~1.6% below where the
// year's own history puts it). So the states come from one quasi-static pass through the
// hours in order, without PV (regulators settle on the hour's load, then freeze), as
// an OpenDSS yearly run would: hour h starts from hour h-1's taps and runs the static control
// loop. The pass starts from the script's own solved state. It is deterministic, and an
// episode depends only on its hour, never on the episodes before it.
//
// The "hours" are the data's rows: with 1-minute data (the European LV case) the pass settles
// 1440 rows in order, each from the row before, which costs one controls solve per row.
//
// Only the elements a RegControl or CapControl can move are recorded.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "model/circuit.h"
#include "powerflow/solver.h"

namespace gridrl::env {

// The transformers named by a RegControl and the capacitors named by a CapControl.
struct ControlledElements {
  std::vector<size_t> transformers;
  std::vector<size_t> capacitors;
};
ControlledElements controlled_elements(const model::Circuit& circuit);

// Every winding tap of the controlled transformers, every step state of the controlled
// capacitors, in ControlledElements order.
struct ControlState {
  std::vector<double> taps;
  std::vector<int> capacitor_steps;
  bool operator==(const ControlState& o) const {
    return taps == o.taps && capacitor_steps == o.capacitor_steps;
  }
};
ControlState capture_control_state(const model::Circuit& circuit, const ControlledElements& c);
// Writes a state into the circuit, refreshing the primitives that change (Y is refactored
// before the next solve only if something did).
void apply_control_state(const ControlState& s, const ControlledElements& c,
                         model::Circuit* circuit, powerflow::PowerFlow* pf);

struct HourlyControls {
  std::vector<ControlState> states;  // per hour of the data
  std::vector<char> failed;          // 1 where the hour's power flow did not converge
  int failures = 0;
  bool from_cache = false;  // read from the disk cache (hourly_cache.h), not computed
};

// The pass through `hours` hours: set_hour_loads(h) must set every load to hour h (the
// agents' inverters are not part of the pass); then the static control loop runs from the previous
// hour's state. A failed hour keeps the previous state and restarts the next solve from the
// sources-only voltages.
HourlyControls settle_hours_in_order(powerflow::PowerFlow* pf, model::Circuit* circuit,
                                     const ControlledElements& controlled, int hours,
                                     const std::function<void(int)>& set_hour_loads,
                                     const powerflow::SolveOptions& options);

// Logs (info) how many distinct states the rows have and how likely two random rows are to
// share one (the sum of squared state shares): environments share a factorization of Y only
// when they are in the same state, which is what a solve batched across environments needs.
void log_state_sharing(const HourlyControls& h);

}  // namespace gridrl::env
