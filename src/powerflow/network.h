// The mathematical model of a circuit: buses and nodes numbered in OpenDSS's order, each
// element's conductors mapped to system nodes, the primitive admittances, and the assembled
// sparse nodal admittance matrix Y. The power flow never sees element names except through
// the back-references kept here for reports.
#pragma once

#include <array>
#include <complex>
#include <string>
#include <unordered_map>
#include <vector>

#include "model/circuit.h"
#include "powerflow/primitives.h"

namespace gridrl::powerflow {

constexpr int kGround = -1;

struct NodeInfo {
  int bus = 0;     // index into Network::buses
  int number = 0;  // OpenDSS node number (1, 2, 3, 4, ...)
};

struct BusInfo {
  std::string name;
  std::vector<int> nodes;  // system node indices, in order of first reference
  double kv_base_ln = 0;   // line-to-neutral base in kV (0 until voltage bases are set)
};

// A linear element stamped into Y.
struct Primitive {
  model::ElementClass cls;
  size_t index;  // into the circuit's list of that class
  int conductors_per_terminal = 0;
  std::vector<int> nodes;  // system node per conductor (kGround for node 0)
  CMatrix y;               // Yprim, siemens
  std::vector<int> slots;  // position in the CSC value array per (row, col), -1 if ground
};

class Network {
 public:
  // Numbers buses and nodes and computes every element's Yprim. Throws Error for elements
  // that cannot be modelled (with the element's definition site).
  // With `series_only`, shunt parts are left out (line capacitance, magnetizing branches,
  // shunt capacitors and reactors, loads): the zero-load network CalcVoltageBases solves.
  explicit Network(const model::Circuit& circuit, bool series_only = false);

  int num_nodes() const { return static_cast<int>(nodes_.size()); }
  const std::vector<NodeInfo>& nodes() const { return nodes_; }
  const std::vector<BusInfo>& buses() const { return buses_; }
  std::vector<BusInfo>& buses() { return buses_; }
  int find_bus(const std::string& name) const;  // -1 when absent
  std::string node_name(int node) const;        // "bus.node"
  const std::vector<Primitive>& primitives() const { return primitives_; }
  std::vector<Primitive>& primitives() { return primitives_; }

  // System nodes of an element's conductors (terminal-major), from its bus connections.
  std::vector<int> element_nodes(model::ElementClass cls, size_t index) const;

  // Compressed-column pattern of Y (all primitives, plus the diagonal).
  const std::vector<int>& col_ptr() const { return col_ptr_; }
  const std::vector<int>& row_idx() const { return row_idx_; }
  // Assembles Y's values from the primitives (and optional extra diagonal), pattern order.
  void assemble(std::vector<std::complex<double>>* values) const;
  // Recomputes the entries of *values (assembled before) that the given primitives stamp,
  // each from all its contributions in assemble()'s order, so that *values is bitwise what
  // assemble() would give. A tap change touches a handful of Y's ~47,000 entries on 8500-Node;
  // the full assembly was ~8% of its regulator pass. When `columns` is given it receives the
  // columns of Y that hold the recomputed entries, ascending, and true is returned; false when
  // *values was assembled whole (every column may have changed).
  bool reassemble(const std::vector<size_t>& primitives, std::vector<std::complex<double>>* values,
                  std::vector<int>* columns = nullptr) const;
  // Recomputes one primitive's Yprim (after a tap or capacitor step change).
  void update_primitive(size_t primitive, CMatrix y);
  // Index of the primitive of a given element, -1 if it has none (disabled).
  int primitive_of(model::ElementClass cls, size_t index) const;

  // Source injection currents I = Yprim * [Vs; 0] summed into a node vector (amps).
  const std::vector<std::complex<double>>& source_currents() const { return source_currents_; }

  // Admittance per branch that a load contributes to Y (its Yeq at the nominal voltage with
  // `factor` on its kW and kvar, model::load_nominal_factor when Y is built, as OpenDSS does);
  // the solver's injections subtract exactly this again.
  static cplx load_branch_admittance(const model::Load& load, double factor);
  static double load_vbase_v(const model::Load& load);

 private:
  int register_node(const std::string& bus, int number);
  std::vector<int> connect(const model::BusConnection& bus, int conductors, int default_phases);
  void add_primitive(model::ElementClass cls, size_t index, int per_terminal,
                     std::vector<int> nodes, CMatrix y);
  void build_pattern();

  // One per element class: connects the element's conductors to nodes (recorded for
  // element_nodes) and adds its primitive. Disabled elements are skipped.
  void size_element_nodes();
  void stamp(const model::DeviceRef& ref);
  void stamp_vsource(size_t index);
  void stamp_line(size_t index);
  void stamp_transformer(size_t index);
  void stamp_capacitor(size_t index);
  void stamp_reactor(size_t index);
  void stamp_load(size_t index);
  void connect_pvsystem(size_t index);  // no primitive: a PV system is an injection
  // Capacitor or reactor bank; `yprim(bank, frequency_hz)` builds its Yprim.
  template <class Bank, class Yprim>
  void stamp_bank(model::ElementClass cls, size_t index, const Bank& bank, Yprim yprim);
  std::vector<int>& nodes_of(model::ElementClass cls, size_t index);
  // bus1's conductors, then bus2's (all grounded when bus2 is not given).
  std::vector<int> connect_two_terminals(const model::BusConnection& bus1, bool bus2_given,
                                         const model::BusConnection& bus2, int phases);
  // Adds a source's injection Yprim * [Vs; 0] (amps) to source_currents_.
  void add_source_currents(const CMatrix& y, const CVector& source_voltages,
                           const std::vector<int>& nodes);

  bool series_only_ = false;
  const model::Circuit& circuit_;
  std::vector<NodeInfo> nodes_;
  std::vector<BusInfo> buses_;
  std::unordered_map<std::string, int> bus_index_;
  std::vector<std::vector<std::pair<int, int>>> bus_node_lookup_;  // per bus: (number, node)
  std::vector<Primitive> primitives_;
  // Per class, per element: the system node of each conductor.
  std::array<std::vector<std::vector<int>>, model::kElementClassCount> element_nodes_;
  std::vector<int> col_ptr_, row_idx_;
  // Per value slot, its contributions (primitive, entry i * m + j) in assemble()'s order;
  // built on reassemble()'s first call.
  mutable std::vector<int> contribution_ptr_;
  mutable std::vector<std::pair<int, int>> contributions_;
  mutable std::vector<char> slot_mark_;
  mutable std::vector<int> marked_slots_;
  void build_contributions() const;
  std::vector<std::complex<double>> source_currents_;
  // Per class, per element: its (first) primitive or -1. primitive_of was a scan of every
  // primitive, called per control and tap change (~1% of the 8500-Node regulator pass).
  std::array<std::vector<int>, model::kElementClassCount> primitive_by_element_;
};

}  // namespace gridrl::powerflow
