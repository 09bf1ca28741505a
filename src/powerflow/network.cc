#include "powerflow/network.h"

#include <algorithm>

#include "common/error.h"

namespace gridrl::powerflow {
namespace {

using model::ElementClass;

size_t class_slot(ElementClass cls) { return static_cast<size_t>(cls); }

}  // namespace

Network::Network(const model::Circuit& circuit, bool series_only)
    : series_only_(series_only), circuit_(circuit) {
  if (circuit.vsources.size() == 0) throw Error("the circuit has no source (New Circuit.<name>)");
  for (auto& v : element_nodes_) v.clear();
  element_nodes_[class_slot(ElementClass::kVsource)].resize(circuit.vsources.size());
  element_nodes_[class_slot(ElementClass::kLine)].resize(circuit.lines.size());
  element_nodes_[class_slot(ElementClass::kTransformer)].resize(circuit.transformers.size());
  element_nodes_[class_slot(ElementClass::kCapacitor)].resize(circuit.capacitors.size());
  element_nodes_[class_slot(ElementClass::kReactor)].resize(circuit.reactors.size());
  element_nodes_[class_slot(ElementClass::kLoad)].resize(circuit.loads.size());
  element_nodes_[class_slot(ElementClass::kPVSystem)].resize(circuit.pvsystems.size());

  for (const model::DeviceRef& ref : circuit.device_order) {
    std::vector<int>& out = element_nodes_[class_slot(ref.cls)][ref.index];
    switch (ref.cls) {
      case ElementClass::kVsource: {
        const model::Vsource& v = circuit.vsources.items()[ref.index];
        if (!v.enabled) break;
        out = connect(v.bus1, v.phases, v.phases);
        std::vector<int> t2 = v.bus2_given ? connect(v.bus2, v.phases, v.phases)
                                           : std::vector<int>(static_cast<size_t>(v.phases), kGround);
        out.insert(out.end(), t2.begin(), t2.end());
        CVector vs;
        CMatrix y = vsource_yprim(v, &vs);
        const int n = v.phases;
        if (source_currents_.size() < nodes_.size()) source_currents_.resize(nodes_.size());
        CVector full = CVector::Zero(2 * n);
        full.head(n) = vs;
        const CVector inj = y * full;
        for (int k = 0; k < 2 * n; ++k) {
          const int node = out[static_cast<size_t>(k)];
          if (node != kGround) source_currents_[static_cast<size_t>(node)] += inj(k);
        }
        add_primitive(ref.cls, ref.index, n, out, std::move(y));
        break;
      }
      case ElementClass::kLine: {
        const model::Line& l = circuit.lines.items()[ref.index];
        if (!l.enabled) break;
        if (!l.bus2_given) throw Error(l.defined_at, "Line." + l.name + " has no bus2");
        out = connect(l.bus1, l.nphases, l.nphases);
        std::vector<int> t2 = connect(l.bus2, l.nphases, l.nphases);
        out.insert(out.end(), t2.begin(), t2.end());
        CMatrix y = line_yprim(l, circuit);
        if (series_only_) {
          const int n = l.nphases;
          const CMatrix ys = -y.topRightCorner(n, n);
          y.topLeftCorner(n, n) = ys;
          y.bottomRightCorner(n, n) = ys;
          for (int k = 0; k < 2 * n; ++k) y(k, k) += cplx(0, 4.2e-8);  // OpenDSS CAP_EPSILON
        }
        add_primitive(ref.cls, ref.index, l.nphases, out, std::move(y));
        break;
      }
      case ElementClass::kTransformer: {
        const model::Transformer& t = circuit.transformers.items()[ref.index];
        if (!t.enabled) break;
        for (const model::Winding& w : t.windings) {
          if (w.bus.bus.empty()) {
            throw Error(t.defined_at, "Transformer." + t.name + ": a winding has no bus");
          }
          std::vector<int> wn = connect(w.bus, t.phases + 1, t.phases);
          out.insert(out.end(), wn.begin(), wn.end());
        }
        add_primitive(ref.cls, ref.index, t.phases + 1, out, transformer_yprim(t, !series_only_));
        break;
      }
      case ElementClass::kCapacitor: {
        const model::Capacitor& c = circuit.capacitors.items()[ref.index];
        if (!c.enabled) break;
        out = connect(c.bus1, c.phases, c.phases);
        if (c.conn == model::Connection::kWye) {
          std::vector<int> t2 = c.bus2_given ? connect(c.bus2, c.phases, c.phases)
                                             : std::vector<int>(static_cast<size_t>(c.phases), kGround);
          out.insert(out.end(), t2.begin(), t2.end());
        }
        const bool series_cap = c.bus2_given && c.bus2.bus != c.bus1.bus;
        if (series_only_ && !series_cap) break;
        add_primitive(ref.cls, ref.index, c.phases, out,
                      capacitor_yprim(c, circuit.base_frequency_hz));
        break;
      }
      case ElementClass::kReactor: {
        const model::Reactor& r = circuit.reactors.items()[ref.index];
        if (!r.enabled) break;
        out = connect(r.bus1, r.phases, r.phases);
        if (r.conn == model::Connection::kWye) {
          std::vector<int> t2 = r.bus2_given ? connect(r.bus2, r.phases, r.phases)
                                             : std::vector<int>(static_cast<size_t>(r.phases), kGround);
          out.insert(out.end(), t2.begin(), t2.end());
        }
        const bool series_reactor = r.bus2_given && r.bus2.bus != r.bus1.bus;
        if (series_only_ && !series_reactor) break;
        add_primitive(ref.cls, ref.index, r.phases, out,
                      reactor_yprim(r, circuit.base_frequency_hz));
        break;
      }
      case ElementClass::kLoad: {
        const model::Load& l = circuit.loads.items()[ref.index];
        if (!l.enabled) break;
        const bool delta3 = l.conn == model::Connection::kDelta && l.phases == 3;
        out = connect(l.bus1, delta3 ? 3 : l.phases + 1, l.phases);
        if (l.phases > 3) throw Error(l.defined_at, "Load." + l.name + ": more than 3 phases");
        if (!series_only_) {
          const cplx yb = load_branch_admittance(l, circuit.settings.load_mult);
          const int nc = static_cast<int>(out.size());
          CMatrix y = CMatrix::Zero(nc, nc);
          for (int i = 0; i < l.phases; ++i) {
            const int a = i;
            const int b = l.conn == model::Connection::kWye ? l.phases : (i + 1) % nc;
            y(a, a) += yb;
            y(b, b) += yb;
            y(a, b) -= yb;
            y(b, a) -= yb;
          }
          add_primitive(ref.cls, ref.index, nc, out, std::move(y));
        }
        break;
      }
      case ElementClass::kPVSystem: {
        const model::PVSystem& p = circuit.pvsystems.items()[ref.index];
        if (!p.enabled) break;
        const bool delta3 = p.conn == model::Connection::kDelta && p.phases == 3;
        out = connect(p.bus1, delta3 ? 3 : p.phases + 1, p.phases);
        break;
      }
      default:
        break;
    }
  }
  source_currents_.resize(nodes_.size());
  if (nodes_.empty()) throw Error("the circuit has no nodes");
  build_pattern();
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
  for (int k = 0; k < conductors && k < default_phases; ++k) numbers[static_cast<size_t>(k)] = k + 1;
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

cplx Network::load_branch_admittance(const model::Load& load, double load_mult) {
  double kw = 0, kvar = 0;
  model::load_kw_kvar(load, &kw, &kvar);
  const double vb = load_vbase_v(load);
  const double w = 1000.0 * kw * load_mult / load.phases;
  const double var = 1000.0 * kvar * load_mult / load.phases;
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
  primitive_owner_.push_back({cls, index});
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
        if (s >= 0) (*values)[static_cast<size_t>(s)] += p.y(static_cast<long>(i), static_cast<long>(j));
      }
  }
}

void Network::update_primitive(size_t primitive, CMatrix y) {
  if (y.rows() != primitives_[primitive].y.rows()) throw Error("internal: Yprim size changed");
  primitives_[primitive].y = std::move(y);
}

int Network::primitive_of(model::ElementClass cls, size_t index) const {
  for (size_t k = 0; k < primitive_owner_.size(); ++k) {
    if (primitive_owner_[k].first == cls && primitive_owner_[k].second == index) {
      return static_cast<int>(k);
    }
  }
  return -1;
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
