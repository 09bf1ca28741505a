#include "powerflow/network.h"

#include <algorithm>

#include "common/error.h"

namespace gridrl::powerflow {
namespace {

using model::ElementClass;

size_t class_slot(ElementClass cls) { return static_cast<size_t>(cls); }

// The series-only network keeps a line's series branch and drops its shunt capacitance.
void drop_line_capacitance(int phases, CMatrix* y) {
  const int n = phases;
  const CMatrix ys = -y->topRightCorner(n, n);
  y->topLeftCorner(n, n) = ys;
  y->bottomRightCorner(n, n) = ys;
  // OpenDSS keeps a tiny capacitance (CAP_EPSILON) so that open line ends stay solvable.
  for (int k = 0; k < 2 * n; ++k) (*y)(k, k) += cplx(0, 4.2e-8);
}

// Loads and PV systems: a 3-phase delta has 3 conductors, anything else one per phase plus
// the neutral.
int shunt_conductors(const model::ShuntDevice& e) {
  const bool delta3 = e.conn == model::Connection::kDelta && e.phases == 3;
  return delta3 ? 3 : e.phases + 1;
}

}  // namespace

Network::Network(const model::Circuit& circuit, bool series_only)
    : series_only_(series_only), circuit_(circuit) {
  if (circuit.vsources.size() == 0) throw Error("the circuit has no source (New Circuit.<name>)");
  size_element_nodes();
  // Device order, not class order: it decides how OpenDSS numbers buses and nodes.
  for (const model::DeviceRef& ref : circuit.device_order) stamp(ref);
  source_currents_.resize(nodes_.size());
  if (nodes_.empty()) throw Error("the circuit has no nodes");
  build_pattern();
}

void Network::size_element_nodes() {
  element_nodes_[class_slot(ElementClass::kVsource)].resize(circuit_.vsources.size());
  element_nodes_[class_slot(ElementClass::kLine)].resize(circuit_.lines.size());
  element_nodes_[class_slot(ElementClass::kTransformer)].resize(circuit_.transformers.size());
  element_nodes_[class_slot(ElementClass::kCapacitor)].resize(circuit_.capacitors.size());
  element_nodes_[class_slot(ElementClass::kReactor)].resize(circuit_.reactors.size());
  element_nodes_[class_slot(ElementClass::kLoad)].resize(circuit_.loads.size());
  element_nodes_[class_slot(ElementClass::kPVSystem)].resize(circuit_.pvsystems.size());
}

void Network::stamp(const model::DeviceRef& ref) {
  switch (ref.cls) {
    case ElementClass::kVsource:
      return stamp_vsource(ref.index);
    case ElementClass::kLine:
      return stamp_line(ref.index);
    case ElementClass::kTransformer:
      return stamp_transformer(ref.index);
    case ElementClass::kCapacitor:
      return stamp_capacitor(ref.index);
    case ElementClass::kReactor:
      return stamp_reactor(ref.index);
    case ElementClass::kLoad:
      return stamp_load(ref.index);
    case ElementClass::kPVSystem:
      return connect_pvsystem(ref.index);
    default:
      return;  // controls and codes have no conductors of their own
  }
}

std::vector<int>& Network::nodes_of(ElementClass cls, size_t index) {
  return element_nodes_[class_slot(cls)][index];
}

std::vector<int> Network::connect_two_terminals(const model::BusConnection& bus1, bool bus2_given,
                                                const model::BusConnection& bus2, int phases) {
  std::vector<int> nodes = connect(bus1, phases, phases);
  const std::vector<int> t2 = bus2_given ? connect(bus2, phases, phases)
                                         : std::vector<int>(static_cast<size_t>(phases), kGround);
  nodes.insert(nodes.end(), t2.begin(), t2.end());
  return nodes;
}

void Network::stamp_vsource(size_t index) {
  const model::Vsource& v = circuit_.vsources.items()[index];
  if (!v.enabled) return;
  std::vector<int>& nodes = nodes_of(ElementClass::kVsource, index);
  nodes = connect_two_terminals(v.bus1, v.bus2_given, v.bus2, v.phases);
  CVector vs;
  CMatrix y = vsource_yprim(v, &vs);
  add_source_currents(y, vs, nodes);
  add_primitive(ElementClass::kVsource, index, v.phases, nodes, std::move(y));
}

void Network::add_source_currents(const CMatrix& y, const CVector& source_voltages,
                                  const std::vector<int>& nodes) {
  const long n = source_voltages.size();
  if (source_currents_.size() < nodes_.size()) source_currents_.resize(nodes_.size());
  // The source voltages drive terminal 1; terminal 2 is the (grounded or given) return.
  CVector full = CVector::Zero(2 * n);
  full.head(n) = source_voltages;
  const CVector inj = y * full;
  for (long k = 0; k < 2 * n; ++k) {
    const int node = nodes[static_cast<size_t>(k)];
    if (node != kGround) source_currents_[static_cast<size_t>(node)] += inj(k);
  }
}

void Network::stamp_line(size_t index) {
  const model::Line& l = circuit_.lines.items()[index];
  if (!l.enabled) return;
  if (!l.bus2_given) throw Error(l.defined_at, "Line." + l.name + " has no bus2");
  std::vector<int>& nodes = nodes_of(ElementClass::kLine, index);
  nodes = connect_two_terminals(l.bus1, true, l.bus2, l.nphases);
  CMatrix y = line_yprim(l, circuit_);
  if (series_only_) drop_line_capacitance(l.nphases, &y);
  add_primitive(ElementClass::kLine, index, l.nphases, nodes, std::move(y));
}

void Network::stamp_transformer(size_t index) {
  const model::Transformer& t = circuit_.transformers.items()[index];
  if (!t.enabled) return;
  std::vector<int>& nodes = nodes_of(ElementClass::kTransformer, index);
  for (const model::Winding& w : t.windings) {
    if (w.bus.bus.empty()) {
      throw Error(t.defined_at, "Transformer." + t.name + ": a winding has no bus");
    }
    const std::vector<int> wn = connect(w.bus, t.phases + 1, t.phases);
    nodes.insert(nodes.end(), wn.begin(), wn.end());
  }
  add_primitive(ElementClass::kTransformer, index, t.phases + 1, nodes,
                transformer_yprim(t, !series_only_));
}

template <class Bank, class Yprim>
void Network::stamp_bank(ElementClass cls, size_t index, const Bank& bank, Yprim yprim) {
  if (!bank.enabled) return;
  std::vector<int>& nodes = nodes_of(cls, index);
  // A wye bank has a second terminal (bus2, or ground); a delta bank only bus1.
  nodes = bank.conn == model::Connection::kWye
              ? connect_two_terminals(bank.bus1, bank.bus2_given, bank.bus2, bank.phases)
              : connect(bank.bus1, bank.phases, bank.phases);
  const bool in_series = bank.bus2_given && bank.bus2.bus != bank.bus1.bus;
  if (series_only_ && !in_series) return;
  add_primitive(cls, index, bank.phases, nodes, yprim(bank, circuit_.base_frequency_hz));
}

void Network::stamp_capacitor(size_t index) {
  stamp_bank(ElementClass::kCapacitor, index, circuit_.capacitors.items()[index], capacitor_yprim);
}

void Network::stamp_reactor(size_t index) {
  stamp_bank(ElementClass::kReactor, index, circuit_.reactors.items()[index], reactor_yprim);
}

void Network::stamp_load(size_t index) {
  const model::Load& l = circuit_.loads.items()[index];
  if (!l.enabled) return;
  std::vector<int>& nodes = nodes_of(ElementClass::kLoad, index);
  nodes = connect(l.bus1, shunt_conductors(l), l.phases);
  if (l.phases > 3) throw Error(l.defined_at, "Load." + l.name + ": more than 3 phases");
  if (series_only_) return;
  const cplx yb = load_branch_admittance(l, model::load_nominal_factor(circuit_, l));
  const int nc = static_cast<int>(nodes.size());
  add_primitive(ElementClass::kLoad, index, nc, nodes, load_yprim(l, yb, nc));
}

void Network::connect_pvsystem(size_t index) {
  const model::PVSystem& p = circuit_.pvsystems.items()[index];
  if (!p.enabled) return;
  // Only connected: a PV system is a current injection, never part of Y.
  nodes_of(ElementClass::kPVSystem, index) = connect(p.bus1, shunt_conductors(p), p.phases);
}

int Network::register_node(const std::string& bus, int number) {
  auto it = bus_index_.find(bus);
  int b;
  if (it == bus_index_.end()) {
    b = static_cast<int>(buses_.size());
    bus_index_[bus] = b;
    buses_.push_back(BusInfo{bus, {}, 0});
    bus_node_lookup_.emplace_back();
    auto kv = circuit_.bus_kv_base_ln.find(bus);
    if (kv != circuit_.bus_kv_base_ln.end()) buses_.back().kv_base_ln = kv->second;
  } else {
    b = it->second;
  }
  for (const auto& [num, node] : bus_node_lookup_[static_cast<size_t>(b)]) {
    if (num == number) return node;
  }
  const int node = static_cast<int>(nodes_.size());
  nodes_.push_back(NodeInfo{b, number});
  buses_[static_cast<size_t>(b)].nodes.push_back(node);
  bus_node_lookup_[static_cast<size_t>(b)].push_back({number, node});
  return node;
}

std::vector<int> Network::connect(const model::BusConnection& bus, int conductors,
                                  int default_phases) {
  std::vector<int> numbers(static_cast<size_t>(conductors), 0);
  for (int k = 0; k < conductors && k < default_phases; ++k)
    numbers[static_cast<size_t>(k)] = k + 1;
  for (size_t k = 0; k < bus.nodes.size() && k < numbers.size(); ++k) numbers[k] = bus.nodes[k];
  std::vector<int> out(numbers.size(), kGround);
  for (size_t k = 0; k < numbers.size(); ++k) {
    if (numbers[k] != 0) out[k] = register_node(bus.bus, numbers[k]);
  }
  return out;
}

double Network::load_vbase_v(const model::Load& load) {
  if (load.conn == model::Connection::kDelta) return load.kv * 1000.0;
  if (load.phases == 2 || load.phases == 3) return load.kv * 1000.0 / 1.7320508075688772;
  return load.kv * 1000.0;
}

cplx Network::load_branch_admittance(const model::Load& load, double factor) {
  double kw = 0, kvar = 0;
  model::load_kw_kvar(load, &kw, &kvar);
  const double vb = load_vbase_v(load);
  const double w = 1000.0 * kw * factor / load.phases;
  const double var = 1000.0 * kvar * factor / load.phases;
  return cplx(w, -var) / (vb * vb);
}

void Network::add_primitive(model::ElementClass cls, size_t index, int per_terminal,
                            std::vector<int> nodes, CMatrix y) {
  Primitive p;
  p.cls = cls;
  p.index = index;
  p.conductors_per_terminal = per_terminal;
  p.nodes = std::move(nodes);
  p.y = std::move(y);
  if (p.y.rows() != static_cast<long>(p.nodes.size())) {
    throw Error("internal: Yprim size does not match the conductor count");
  }
  primitives_.push_back(std::move(p));
  std::vector<int>& by_element = primitive_by_element_[class_slot(cls)];
  if (by_element.size() <= index) by_element.resize(index + 1, -1);
  if (by_element[index] < 0) by_element[index] = static_cast<int>(primitives_.size()) - 1;
}

void Network::build_pattern() {
  const int n = num_nodes();
  std::vector<std::vector<int>> rows_of_col(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) rows_of_col[static_cast<size_t>(i)].push_back(i);
  for (const Primitive& p : primitives_) {
    for (int a : p.nodes) {
      if (a == kGround) continue;
      for (int b : p.nodes) {
        if (b != kGround) rows_of_col[static_cast<size_t>(b)].push_back(a);
      }
    }
  }
  col_ptr_.assign(static_cast<size_t>(n + 1), 0);
  row_idx_.clear();
  for (int c = 0; c < n; ++c) {
    std::vector<int>& rows = rows_of_col[static_cast<size_t>(c)];
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    row_idx_.insert(row_idx_.end(), rows.begin(), rows.end());
    col_ptr_[static_cast<size_t>(c + 1)] = static_cast<int>(row_idx_.size());
  }
  auto slot = [&](int row, int col) {
    const auto begin = row_idx_.begin() + col_ptr_[static_cast<size_t>(col)];
    const auto end = row_idx_.begin() + col_ptr_[static_cast<size_t>(col + 1)];
    return static_cast<int>(std::lower_bound(begin, end, row) - row_idx_.begin());
  };
  for (Primitive& p : primitives_) {
    const size_t m = p.nodes.size();
    p.slots.assign(m * m, -1);
    for (size_t i = 0; i < m; ++i) {
      if (p.nodes[i] == kGround) continue;
      for (size_t j = 0; j < m; ++j) {
        if (p.nodes[j] != kGround) p.slots[i * m + j] = slot(p.nodes[i], p.nodes[j]);
      }
    }
  }
}

void Network::assemble(std::vector<std::complex<double>>* values) const {
  values->assign(row_idx_.size(), {0.0, 0.0});
  for (const Primitive& p : primitives_) {
    const size_t m = p.nodes.size();
    for (size_t i = 0; i < m; ++i)
      for (size_t j = 0; j < m; ++j) {
        const int s = p.slots[i * m + j];
        if (s >= 0)
          (*values)[static_cast<size_t>(s)] += p.y(static_cast<long>(i), static_cast<long>(j));
      }
  }
}

void Network::build_contributions() const {
  contribution_ptr_.assign(row_idx_.size() + 1, 0);
  for (const Primitive& p : primitives_) {
    for (int s : p.slots)
      if (s >= 0) ++contribution_ptr_[static_cast<size_t>(s) + 1];
  }
  for (size_t s = 1; s < contribution_ptr_.size(); ++s)
    contribution_ptr_[s] += contribution_ptr_[s - 1];
  contributions_.resize(static_cast<size_t>(contribution_ptr_.back()));
  std::vector<int> next(contribution_ptr_.begin(), contribution_ptr_.end() - 1);
  for (size_t k = 0; k < primitives_.size(); ++k) {  // the order assemble() adds them in
    const std::vector<int>& slots = primitives_[k].slots;
    for (size_t e = 0; e < slots.size(); ++e) {
      if (slots[e] < 0) continue;
      contributions_[static_cast<size_t>(next[static_cast<size_t>(slots[e])]++)] = {
          static_cast<int>(k), static_cast<int>(e)};
    }
  }
  slot_mark_.assign(row_idx_.size(), 0);
}

bool Network::reassemble(const std::vector<size_t>& primitives,
                         std::vector<std::complex<double>>* values,
                         std::vector<int>* columns) const {
  if (values->size() != row_idx_.size()) {
    assemble(values);
    return false;
  }
  if (contribution_ptr_.empty()) build_contributions();
  marked_slots_.clear();
  for (size_t k : primitives) {
    for (int s : primitives_[k].slots) {
      if (s < 0 || slot_mark_[static_cast<size_t>(s)]) continue;
      slot_mark_[static_cast<size_t>(s)] = 1;
      marked_slots_.push_back(s);
    }
  }
  for (int s : marked_slots_) {
    std::complex<double> sum(0.0, 0.0);  // as assemble(): from zero, in primitive order
    for (int c = contribution_ptr_[static_cast<size_t>(s)];
         c < contribution_ptr_[static_cast<size_t>(s) + 1]; ++c) {
      const auto [k, e] = contributions_[static_cast<size_t>(c)];
      const Primitive& p = primitives_[static_cast<size_t>(k)];
      const long m = static_cast<long>(p.nodes.size());
      sum += p.y(e / m, e % m);
    }
    (*values)[static_cast<size_t>(s)] = sum;
    slot_mark_[static_cast<size_t>(s)] = 0;
  }
  if (columns != nullptr) {
    columns->clear();
    for (int s : marked_slots_) {  // slot s is in the column whose range holds it
      const auto next_column = std::upper_bound(col_ptr_.begin(), col_ptr_.end(), s);
      columns->push_back(static_cast<int>(next_column - col_ptr_.begin()) - 1);
    }
    std::sort(columns->begin(), columns->end());
    columns->erase(std::unique(columns->begin(), columns->end()), columns->end());
  }
  return true;
}

void Network::update_primitive(size_t primitive, CMatrix y) {
  if (y.rows() != primitives_[primitive].y.rows()) throw Error("internal: Yprim size changed");
  primitives_[primitive].y = std::move(y);
}

int Network::primitive_of(model::ElementClass cls, size_t index) const {
  const std::vector<int>& by_element = primitive_by_element_[class_slot(cls)];
  return index < by_element.size() ? by_element[index] : -1;
}

int Network::find_bus(const std::string& name) const {
  auto it = bus_index_.find(name);
  return it == bus_index_.end() ? -1 : it->second;
}

std::string Network::node_name(int node) const {
  const NodeInfo& info = nodes_[static_cast<size_t>(node)];
  return buses_[static_cast<size_t>(info.bus)].name + "." + std::to_string(info.number);
}

std::vector<int> Network::element_nodes(model::ElementClass cls, size_t index) const {
  return element_nodes_[class_slot(cls)][index];
}

}  // namespace gridrl::powerflow
