// The zones of the circuit's EnergyMeters, traced as OpenDSS's TEnergyMeterObj.MakeMeterZoneLists
// traces them: from the metered terminal's far side, every power-delivery branch reached
// through buses, stopping at branches another meter meters and at branches already in a zone
// (the meters trace in definition order; an earlier zone keeps what it reached). The loads on
// the buses a branch reaches are that branch's; the metered terminal's own bus is not in the
// zone.
//
// The order is OpenDSS's (TCktTree): depth first from the metered element, the children of a
// branch taken last-found first. It decides which voltage base is a meter's first (register
// names and order) and which branch is a branch's parent (overloads pass downstream).
#pragma once

#include <vector>

#include "model/circuit.h"
#include "powerflow/network.h"

namespace gridrl::powerflow {

struct ZoneBranch {
  model::ElementClass cls = model::ElementClass::kLine;  // kLine or kTransformer
  size_t index = 0;                                      // into the circuit's list of the class
  int from_terminal = 1;  // 1-based: the terminal the zone enters it through
  int parent = -1;        // index into MeterZone::branches; -1 for the metered element
  // 1-based index into MeterZone::vbases_kv_ln of the from-bus's base; 0: none (no base, or
  // more than OpenDSS's seven).
  int vbase = 0;
  std::vector<size_t> loads;  // circuit.loads indices found on the buses this branch reaches
};

struct MeterZone {
  size_t meter = 0;                  // into circuit.energymeters
  std::vector<ZoneBranch> branches;  // OpenDSS's traversal order; [0] is the metered element
  std::vector<double> vbases_kv_ln;  // the zone's voltage bases (kV, line to neutral), <= 7
};

// OpenDSS keeps loss registers for at most this many voltage bases per meter.
constexpr int kMeterVoltageBases = 7;

// One zone per enabled EnergyMeter, in circuit order. Throws Error at the meter's definition
// for a meter without element=, a disabled metered element, a terminal the element does not
// have, and a series Capacitor or Reactor in a zone (not supported).
std::vector<MeterZone> trace_meter_zones(const model::Circuit& circuit, const Network& network);

}  // namespace gridrl::powerflow
