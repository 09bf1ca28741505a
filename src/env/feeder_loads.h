// Which series of the load data drives each of the feeder's loads, and which power-flow
// injection that load is: what sets the feeder to a row of the data.
#pragma once

#include <vector>

#include "data/load_data.h"
#include "model/circuit.h"
#include "powerflow/solver.h"

namespace gridrl::env {

// Where a moment falls among the data's rows. A row's value is taken as the load at the end
// of its interval -- row r of interval D at (r + 1) D, as an OpenDSS LoadShape point -- and
// between two such points the load is linear: value = (1 - w) row0 + w row1. The data wrap
// around (a moment past the last row's end continues from row 0, as OpenDSS's shapes).
struct RowBlend {
  int row0 = 0, row1 = 0;  // row1 = row0 + 1, wrapped
  double w = 0;            // 0 exactly at a row's point (within 1e-9 of a row)
  double value(const std::vector<double>& series) const;
};
// `hours` since the data's start (row 0 begins at 0), `rows` rows of `minutes_per_row`.
RowBlend row_blend(double hours, int rows, double minutes_per_row);
// The row a moment lies in: floor(hours / interval), wrapped (the row whose interval holds it).
int row_at(double hours, int rows, double minutes_per_row);

struct FeederLoads {
  std::vector<const data::LoadSeries*> series;  // per circuit load (nullptr: disabled)
  std::vector<int> injection;                   // per circuit load (-1: disabled)

  // Sets every enabled load's injection to row `row` of its series (kW, kvar drawn).
  void set_row(powerflow::PowerFlow* pf, int row) const;
  // Sets every enabled load's injection to its series at `blend`, times `scale`.
  void set_blend(powerflow::PowerFlow* pf, const RowBlend& blend, double scale = 1.0) const;
};

// Binds every enabled load of `circuit` to its series in `data`. Throws Error naming a load
// the data have no series for.
FeederLoads bind_feeder_loads(const model::Circuit& circuit, const powerflow::PowerFlow& pf,
                              const data::LoadData& data);

}  // namespace gridrl::env
