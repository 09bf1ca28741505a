// CalcVoltageBases: a zero-load solve of the series network, then every bus gets the listed
// line-to-line base nearest (relatively) to sqrt(3) |V| of its first node, as in OpenDSS.
#pragma once

#include "model/circuit.h"

namespace gridrl::powerflow {

// OpenDSS's list when the script sets none.
extern const double kDefaultVoltageBasesKv[7];

// Fills circuit->bus_kv_base_ln for every bus. Throws Error if the network is singular.
void calc_voltage_bases(model::Circuit* circuit);

}  // namespace gridrl::powerflow
