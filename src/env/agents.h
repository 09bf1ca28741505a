// Which buses get a PV inverter, how big it is, and how its bus voltage is measured.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "data/load_data.h"
#include "env/agent_choice.h"
#include "powerflow/solver.h"

namespace gridrl::env {

// How the controller's V_i is formed from the bus's node voltages.
enum class VoltageMeasure {
  kPositiveSequence,  // three-phase load: |V1| of the three phase-to-neutral voltages, pu
  kMeanPhase,         // fewer phases (incl. a 240 V load across a split-phase 120/240 V
                      // secondary's two legs): mean |V_ph|, pu
  kLineToLine,        // single-phase load across two phases of a 3-phase system (delta, or
                      // wye with its other end on a phase): |V_ab| on the line-to-line base
                      // (sqrt(3) x line-to-neutral base)
};

struct Agent {
  std::string load_name;
  size_t load_index = 0;    // into the circuit's loads
  int load_injection = -1;  // the load's injection in the power flow
  int pv_injection = -1;    // the inverter's injection (same nodes as the load)
  double peak_load_kw = 0;  // annual peak of the load's data
  double p_rated_kw = 0;    // the PV's rated power k Pmax: the largest p_env
  double s_kva = 0;         // inverter rating S = R p_rated (R: --inverter-ratio)
  double mu = 0.1;
  VoltageMeasure measure = VoltageMeasure::kMeanPhase;
  int phases = 1;
  std::array<int, 3> nodes{-1, -1, -1};  // phase nodes (kGround = -1)
  int reference = -1;                    // neutral node, -1 = ground
  double vbase_v = 1;                    // per-unit base of the measure, volts
};

// The loads `choice` picks among the feeder's loads that have data with a non-zero peak (in
// the circuit's order): all of them; N of them evenly spread over that list (positions
// floor(i M / N), i < N); the named ones; those of a load-index `feeder` group. Returns circuit
// load indices. Throws Error for unknown names or an impossible count.
std::vector<size_t> select_agent_loads(const AgentChoice& choice, const model::Circuit& circuit,
                                       const data::LoadData& data);

// Fills the voltage measure, nodes and base of an agent from a solved power flow (the phase
// angle between a two-node delta load's nodes tells a split-phase secondary from two phases of
// a three-phase system).
void setup_measure(const powerflow::PowerFlow& pf, Agent* agent);

// V_i in pu as defined by the agent's measure.
double measure_voltage_pu(const powerflow::PowerFlow& pf, const Agent& agent);
// Adds the gradient of measure_voltage_pu with respect to the node voltages (2 per system
// node: d/dRe V, d/dIm V, pu per volt) to g (2 x the system nodes).
void add_measure_gradient(const powerflow::PowerFlow& pf, const Agent& agent, double* g);

}  // namespace gridrl::env
