#include "powerflow/meter_zones.h"

#include <cmath>
#include <string>

#include "common/error.h"

namespace gridrl::powerflow {
namespace {

using model::ElementClass;

// A power-delivery branch as the tracing sees it: OpenDSS's PD element with its terminals'
// buses (network bus indices, -1 for a terminal on no bus).
struct Branch {
  ElementClass cls = ElementClass::kLine;
  size_t index = 0;
  std::vector<int> buses;
  bool series_bank = false;  // a Capacitor or Reactor between two buses
  std::string label;         // "Line.l1", for messages
};

int bus_of(const Network& net, const model::BusConnection& b) {
  return b.bus.empty() ? -1 : net.find_bus(b.bus);
}

template <class Bank>
bool is_series(const Bank& bank) {
  return bank.bus2_given && bank.bus2.bus != bank.bus1.bus;
}

// Every enabled branch, in creation order (OpenDSS's PDElements list); shunt banks are not
// branches (OpenDSS puts them with the loads), and loads are collected per bus.
struct Adjacency {
  std::vector<Branch> branches;
  std::vector<std::vector<size_t>> branches_at_bus;  // a branch once per terminal on the bus
  std::vector<std::vector<size_t>> loads_at_bus;
};

Adjacency build_adjacency(const model::Circuit& c, const Network& net) {
  Adjacency a;
  a.branches_at_bus.resize(net.buses().size());
  a.loads_at_bus.resize(net.buses().size());
  for (const model::DeviceRef& ref : c.device_order) {
    Branch b;
    b.cls = ref.cls;
    b.index = ref.index;
    switch (ref.cls) {
      case ElementClass::kLine: {
        const model::Line& l = c.lines.items()[ref.index];
        if (!l.enabled) continue;
        b.buses = {bus_of(net, l.bus1), bus_of(net, l.bus2)};
        b.label = "Line." + l.name;
        break;
      }
      case ElementClass::kTransformer: {
        const model::Transformer& t = c.transformers.items()[ref.index];
        if (!t.enabled) continue;
        for (const model::Winding& w : t.windings) b.buses.push_back(bus_of(net, w.bus));
        b.label = "Transformer." + t.name;
        break;
      }
      case ElementClass::kCapacitor: {
        const model::Capacitor& k = c.capacitors.items()[ref.index];
        if (!k.enabled || !is_series(k)) continue;
        b.buses = {bus_of(net, k.bus1), bus_of(net, k.bus2)};
        b.series_bank = true;
        b.label = "Capacitor." + k.name;
        break;
      }
      case ElementClass::kReactor: {
        const model::Reactor& r = c.reactors.items()[ref.index];
        if (!r.enabled || !is_series(r)) continue;
        b.buses = {bus_of(net, r.bus1), bus_of(net, r.bus2)};
        b.series_bank = true;
        b.label = "Reactor." + r.name;
        break;
      }
      case ElementClass::kLoad: {
        const model::Load& l = c.loads.items()[ref.index];
        const int bus = bus_of(net, l.bus1);
        if (l.enabled && bus >= 0) a.loads_at_bus[static_cast<size_t>(bus)].push_back(ref.index);
        continue;
      }
      default:
        continue;
    }
    const size_t id = a.branches.size();
    for (int bus : b.buses) {
      if (bus >= 0) a.branches_at_bus[static_cast<size_t>(bus)].push_back(id);
    }
    a.branches.push_back(b);
  }
  return a;
}

// TEnergyMeterObj.AddToVoltBaseList: the base within 1% of one listed, else a new entry while
// there is room; 0 for a bus without a base.
int voltage_base_index(double kv_ln, std::vector<double>* bases) {
  for (size_t i = 0; i < bases->size(); ++i) {
    if (std::fabs(1.0 - kv_ln / (*bases)[i]) < 0.01) return static_cast<int>(i) + 1;
  }
  if (kv_ln > 0 && bases->size() < static_cast<size_t>(kMeterVoltageBases)) {
    bases->push_back(kv_ln);
    return static_cast<int>(bases->size());
  }
  return 0;
}

// The tracing state shared by all meters (OpenDSS's Checked flags).
struct Marks {
  std::vector<char> branch_checked, load_checked, metered;
  std::vector<std::vector<char>> terminal_checked;
};

struct Node {
  size_t branch = 0;
  int from_bus = -1, from_terminal = 1, parent = -1;  // parent: a Node index
  std::vector<size_t> loads;
  std::vector<int> children;  // Node indices, in the order found
};

MeterZone trace_one(const model::Circuit& c, const Network& net, const Adjacency& a, size_t meter,
                    size_t head, Marks* marks) {
  const model::EnergyMeter& m = c.energymeters.items()[meter];
  std::vector<Node> nodes;
  Node first;
  first.branch = head;
  first.from_terminal = m.terminal;
  first.from_bus = a.branches[head].buses[static_cast<size_t>(m.terminal - 1)];
  nodes.push_back(first);
  marks->terminal_checked[head][static_cast<size_t>(m.terminal - 1)] = 1;
  marks->branch_checked[head] = 1;

  MeterZone zone;
  zone.meter = meter;
  std::vector<int> position(1, -1);  // Node index -> position in zone.branches
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    ZoneBranch out;
    const Branch& br = a.branches[nodes[static_cast<size_t>(n)].branch];
    out.cls = br.cls;
    out.index = br.index;
    out.from_terminal = nodes[static_cast<size_t>(n)].from_terminal;
    const int parent = nodes[static_cast<size_t>(n)].parent;
    out.parent = parent < 0 ? -1 : position[static_cast<size_t>(parent)];
    const int from_bus = nodes[static_cast<size_t>(n)].from_bus;
    out.vbase = from_bus < 0
                    ? 0
                    : voltage_base_index(net.buses()[static_cast<size_t>(from_bus)].kv_base_ln,
                                         &zone.vbases_kv_ln);
    const size_t id = nodes[static_cast<size_t>(n)].branch;
    for (size_t t = 0; t < br.buses.size(); ++t) {
      if (marks->terminal_checked[id][t]) continue;
      const int bus = br.buses[t];
      if (bus < 0) continue;
      for (size_t load : a.loads_at_bus[static_cast<size_t>(bus)]) {
        if (marks->load_checked[load]) continue;
        marks->load_checked[load] = 1;
        out.loads.push_back(load);
      }
      for (size_t other : a.branches_at_bus[static_cast<size_t>(bus)]) {
        if (other == id || marks->metered[other]) continue;
        const Branch& ob = a.branches[other];
        for (size_t j = 0; j < ob.buses.size(); ++j) {
          if (ob.buses[j] != bus) continue;
          if (marks->branch_checked[other]) continue;  // a loop: already in some zone
          if (ob.series_bank) {
            throw Error(m.defined_at, "EnergyMeter." + m.name + ": " + ob.label +
                                          " (a series capacitor or reactor) is in the meter's "
                                          "zone, which gridrl does not support");
          }
          Node child;
          child.branch = other;
          child.from_bus = bus;
          child.from_terminal = static_cast<int>(j) + 1;
          child.parent = n;
          marks->terminal_checked[other][j] = 1;
          marks->branch_checked[other] = 1;
          nodes[static_cast<size_t>(n)].children.push_back(static_cast<int>(nodes.size()));
          nodes.push_back(child);
          position.push_back(-1);
          break;
        }
      }
    }
    position[static_cast<size_t>(n)] = static_cast<int>(zone.branches.size());
    zone.branches.push_back(out);
    // Children are pushed in the order found and so taken last-found first (TCktTree).
    for (int child : nodes[static_cast<size_t>(n)].children) stack.push_back(child);
  }
  return zone;
}

// The branch a meter names, or an error at the meter's definition.
size_t metered_branch(const model::Circuit& c, const Adjacency& a, const model::EnergyMeter& m) {
  const std::string label = "EnergyMeter." + m.name;
  if (m.element.empty()) throw Error(m.defined_at, label + ": no element= given");
  const size_t dot = m.element.find('.');
  const std::string kind = m.element.substr(0, dot);
  const std::string name = dot == std::string::npos ? "" : m.element.substr(dot + 1);
  ElementClass cls = ElementClass::kLine;
  size_t index = 0;
  if (kind == "line" && c.lines.find(name) != nullptr) {
    index = c.lines.position(name);
  } else if (kind == "transformer" && c.transformers.find(name) != nullptr) {
    cls = ElementClass::kTransformer;
    index = c.transformers.position(name);
  } else {
    throw Error(m.defined_at, label + ": element '" + m.element + "' does not exist");
  }
  for (size_t id = 0; id < a.branches.size(); ++id) {
    const Branch& b = a.branches[id];
    if (b.cls != cls || b.index != index) continue;
    if (m.terminal < 1 || m.terminal > static_cast<int>(b.buses.size())) {
      throw Error(m.defined_at, label + ": " + m.element + " has no terminal " +
                                    std::to_string(m.terminal) + " (it has " +
                                    std::to_string(b.buses.size()) + ")");
    }
    if (b.buses[static_cast<size_t>(m.terminal - 1)] < 0) {
      throw Error(m.defined_at, label + ": terminal " + std::to_string(m.terminal) + " of " +
                                    m.element + " is on no bus");
    }
    return id;
  }
  throw Error(m.defined_at, label + ": " + m.element + " is disabled");
}

}  // namespace

std::vector<MeterZone> trace_meter_zones(const model::Circuit& circuit, const Network& network) {
  const Adjacency a = build_adjacency(circuit, network);
  Marks marks;
  marks.branch_checked.assign(a.branches.size(), 0);
  marks.metered.assign(a.branches.size(), 0);
  marks.load_checked.assign(circuit.loads.size(), 0);
  for (const Branch& b : a.branches) marks.terminal_checked.emplace_back(b.buses.size(), 0);
  const std::vector<model::EnergyMeter>& meters = circuit.energymeters.items();
  std::vector<size_t> heads(meters.size(), 0);
  for (size_t k = 0; k < meters.size(); ++k) {
    if (!meters[k].enabled) continue;
    heads[k] = metered_branch(circuit, a, meters[k]);
    marks.metered[heads[k]] = 1;  // zones stop at other meters' elements
  }
  std::vector<MeterZone> zones;
  for (size_t k = 0; k < meters.size(); ++k) {
    if (meters[k].enabled) zones.push_back(trace_one(circuit, network, a, k, heads[k], &marks));
  }
  return zones;
}

}  // namespace gridrl::powerflow
