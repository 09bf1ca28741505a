// Load data from a feeder script's own LoadShapes (`--loads shapes`): each enabled Load with a
// yearly= shape (else daily=, as OpenDSS defaults yearly to daily) gets one row per point of
// that shape, as an OpenDSS yearly run would load it (dss_capi's TLoadObj.SetNominalLoad):
//
//   useactual=no:  P = kW x mult x loadmult, Q = kvar x (qmult, or mult without qmult) x loadmult,
//                  kW and kvar the load's own after its kW/pf/kvar/kVA rules (load_kw_kvar);
//   useactual=yes: P = mult (kW), Q = qmult where given and non-zero, else P tan(acos pf) when
//                  the load's pf was given (and not overridden by a later kvar), else 0.
//
// Every shape used must have the same number of points (npts, when given, must equal the
// number of mult values) and the same fixed interval, which becomes the data's
// minutes_per_row; variable-interval shapes (interval=0 with hour=) are refused. Loads without
// a shape draw their kW and kvar in every row (OpenDSS's default "no variation"), and a
// warning on stderr counts them. Bad data throws gridrl::Error naming the shape, its data
// file (or script line) and the point; a bad number in a mult file was already refused, with
// its file and line, when the script was read.
#ifndef GRIDRL_DATA_LOAD_SHAPES_H_
#define GRIDRL_DATA_LOAD_SHAPES_H_

#include <string>

#include "data/load_data.h"
#include "model/circuit.h"

namespace gridrl::data {

// `source` names the script in messages and LoadData::source ("shapes of SCRIPT").
LoadData from_load_shapes(const model::Circuit& circuit, const std::string& source);

}  // namespace gridrl::data

#endif  // GRIDRL_DATA_LOAD_SHAPES_H_
