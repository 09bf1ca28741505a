// OpenDSS's Export Taps (ExportResults.pas, ExportTaps): every RegControl's tapped winding as
// the circuit holds it now, one line per RegControl in the order they were defined:
//
//   Name, RegControl, Tap, Min, Max, Step, Position, Winding, Direction, CogenMode
//   reg1, reg1 ,  1.05625,  0.90000,  1.10000,  0.00625, 9, 2, Forward, False
//
// Name is the transformer's; Tap, Min, Max and Step (MaxTap - MinTap) / NumTaps are per unit of
// the winding it moves (tapwinding, else winding, numbered from 1); Position counts steps from
// the middle of the range (TControlledTransformerObj.TapPosition); Direction says whether the
// RegControl is in reverse mode, CogenMode whether in cogeneration mode. A circuit without
// RegControls gets the header line only, as OpenDSS writes it.
#pragma once

#include <string>

#include "model/circuit.h"

namespace gridrl::powerflow {

// "<circuit>_EXP_Taps.csv", the name Export Taps gives the file.
std::string taps_file_name(const std::string& circuit_name);
// The file's text. Throws Error (naming the RegControl's file and line) for a RegControl whose
// transformer or winding does not exist.
std::string export_taps_csv(const model::Circuit& c);

}  // namespace gridrl::powerflow
