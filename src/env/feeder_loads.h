// Which series of the load data drives each of the feeder's loads, and which power-flow
// injection that load is: what sets the feeder to a row of the data.
#pragma once

#include <vector>

#include "data/load_data.h"
#include "model/circuit.h"
#include "powerflow/solver.h"

namespace gridrl::env {

struct FeederLoads {
  std::vector<const data::LoadSeries*> series;  // per circuit load (nullptr: disabled)
  std::vector<int> injection;                   // per circuit load (-1: disabled)

  // Sets every enabled load's injection to row `row` of its series (kW, kvar drawn).
  void set_row(powerflow::PowerFlow* pf, int row) const;
};

// Binds every enabled load of `circuit` to its series in `data`. Throws Error naming a load
// the data have no series for.
FeederLoads bind_feeder_loads(const model::Circuit& circuit, const powerflow::PowerFlow& pf,
                              const data::LoadData& data);

}  // namespace gridrl::env
