#include "powerflow/monitors.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>

#include "common/error.h"
#include "model/pv_output.h"
#include "powerflow/control_devices.h"
#include "powerflow/monitor_channels.h"

namespace gridrl::powerflow {
namespace {

using model::ElementClass;

// The monitored element: class and index, or an error at the Monitor's definition.
void find_element(const model::Circuit& c, const model::Monitor& m, ElementClass* cls,
                  size_t* index) {
  const size_t dot = m.element.find('.');
  const std::string kind = m.element.substr(0, dot);
  const std::string name = dot == std::string::npos ? "" : m.element.substr(dot + 1);
  auto fail = [&](const std::string& why) {
    throw Error(m.defined_at, "Monitor." + m.name + ": element '" + m.element + "' " + why);
  };
  if (kind == "line" && c.lines.find(name)) {
    *cls = ElementClass::kLine;
    *index = c.lines.position(name);
  } else if (kind == "transformer" && c.transformers.find(name)) {
    *cls = ElementClass::kTransformer;
    *index = c.transformers.position(name);
  } else if (kind == "capacitor" && c.capacitors.find(name)) {
    *cls = ElementClass::kCapacitor;
    *index = c.capacitors.position(name);
  } else if (kind == "reactor" && c.reactors.find(name)) {
    *cls = ElementClass::kReactor;
    *index = c.reactors.position(name);
  } else if (kind == "load" && c.loads.find(name)) {
    *cls = ElementClass::kLoad;
    *index = c.loads.position(name);
  } else if (kind == "pvsystem" && c.pvsystems.find(name)) {
    *cls = ElementClass::kPVSystem;
    *index = c.pvsystems.position(name);
  } else if (kind == "line" || kind == "transformer" || kind == "capacitor" || kind == "reactor" ||
             kind == "load" || kind == "pvsystem") {
    fail("does not exist");
  } else {
    fail(
        "is not supported (gridrl monitors lines, transformers, capacitors, reactors, loads and "
        "PVSystems)");
  }
  const int mode = m.base_mode();
  if (mode == 2 && *cls != ElementClass::kTransformer) fail("is not a transformer (mode 2)");
  if (mode == 3 && *cls != ElementClass::kPVSystem && *cls != ElementClass::kLoad) {
    fail(
        "is not a PVSystem or a Load (mode 3: the state variables of a power conversion "
        "element; gridrl models those two)");
  }
  if (mode == 6 && *cls != ElementClass::kCapacitor) fail("is not a capacitor (mode 6)");
  if (m.residual && mode == 1 && m.reduction() == model::Monitor::kMagnitudes) {
    throw Error(m.defined_at, "Monitor." + m.name +
                                  ": residual=yes with mode=" + std::to_string(m.mode) +
                                  " (powers, magnitudes only) is not supported: OpenDSS writes "
                                  "a value it never computed there");
  }
}

// The monitored element's phases (OpenDSS's NPhases: sequences need three).
int element_phases(const model::Circuit& c, ElementClass cls, size_t k) {
  switch (cls) {
    case ElementClass::kLine:
      return c.lines.items()[k].nphases;
    case ElementClass::kTransformer:
      return c.transformers.items()[k].phases;
    case ElementClass::kCapacitor:
      return c.capacitors.items()[k].phases;
    case ElementClass::kReactor:
      return c.reactors.items()[k].phases;
    case ElementClass::kLoad:
      return c.loads.items()[k].phases;
    case ElementClass::kPVSystem:
      return c.pvsystems.items()[k].phases;
    default:
      return 0;
  }
}

bool is_shunt_device(ElementClass cls) {
  return cls == ElementClass::kLoad || cls == ElementClass::kPVSystem;
}

// OpenDSS's Format('%-.6g') on a single: C's %.6g with the exponent as Pascal writes it
// ("3.72529E-9", "1.5E6").
std::string six_digits(float x) {
  char cell[32];
  std::snprintf(cell, sizeof cell, "%.6g", static_cast<double>(x));
  std::string s = cell;
  const size_t e = s.find('e');
  if (e == std::string::npos) return s;
  std::string mantissa = s.substr(0, e), exp = s.substr(e + 1);
  const bool negative = exp[0] == '-';
  exp = exp.substr(1);
  while (exp.size() > 1 && exp[0] == '0') exp.erase(0, 1);
  return mantissa + "E" + (negative ? "-" : "") + exp;
}

}  // namespace

MonitorRecorder::MonitorRecorder(const PowerFlow& pf)
    : circuit_(const_cast<PowerFlow&>(pf).circuit()) {
  const std::vector<model::Monitor>& ms = circuit_.monitors.items();
  for (size_t k = 0; k < ms.size(); ++k) {
    const model::Monitor& m = ms[k];
    if (!m.enabled) continue;
    Recorded r;
    r.monitor = k;
    r.name = m.name;
    find_element(circuit_, m, &r.cls, &r.element);
    r.channels = channels(pf, m, &r);
    monitors_.push_back(r);
  }
}

std::vector<std::string> MonitorRecorder::channels(const PowerFlow& pf, const model::Monitor& m,
                                                   Recorded* rec) const {
  Recorded& r = *rec;
  const auto fail = [&](const std::string& why) {
    throw Error(m.defined_at, "Monitor." + m.name + ": " + m.element + " " + why);
  };
  if (m.base_mode() == 2) {
    const model::Transformer& t = circuit_.transformers.items()[r.element];
    if (m.terminal < 1 || m.terminal > static_cast<int>(t.windings.size())) {
      throw Error(m.defined_at, "Monitor." + m.name + ": terminal " + std::to_string(m.terminal) +
                                    " is not a winding of " + m.element);
    }
    return {csv_name("Tap (pu)")};
  }
  if (m.base_mode() == 6) {
    std::vector<std::string> ch;
    const size_t steps = circuit_.capacitors.items()[r.element].states.size();
    for (size_t s = 1; s <= steps; ++s) ch.push_back("Step_" + std::to_string(s));
    return ch;
  }
  int terminals = 0, conductors = 0;
  if (is_shunt_device(r.cls)) {
    const std::vector<cplx> i = pf.shunt_terminal_currents(r.cls, r.element);
    if (i.empty()) fail("is disabled");
    terminals = 1;
    conductors = static_cast<int>(i.size());
  } else {
    const int p = pf.network().primitive_of(r.cls, r.element);
    if (p < 0) fail("is disabled");
    const Primitive& prim = pf.network().primitives()[static_cast<size_t>(p)];
    conductors = prim.conductors_per_terminal;
    terminals = static_cast<int>(prim.nodes.size()) / std::max(1, conductors);
  }
  if (m.terminal < 1 || m.terminal > terminals) {
    fail("has no terminal " + std::to_string(m.terminal));
  }
  if (m.base_mode() == 9) return {"watts", "vars"};
  if (m.base_mode() == 11) {  // every terminal's conductors: voltages, then currents
    std::vector<std::string> ch;
    for (const char* q : {"V", "I"}) {
      for (int t = 1; t <= terminals; ++t) {
        for (int c = 1; c <= conductors; ++c) {
          ch.push_back(q + std::to_string(c) + "T" + std::to_string(t));
          ch.push_back("Deg");
        }
      }
    }
    return ch;
  }
  if (m.base_mode() == 3 && r.cls == ElementClass::kLoad) return {};  // a Load has none
  if (m.base_mode() == 3) {
    const model::PVSystem& pv = circuit_.pvsystems.items()[r.element];
    if (!pv.dynamic_eq.empty()) {
      fail("has DynamicEq=" + pv.dynamic_eq +
           ", whose state variables replace OpenDSS's PVSystem ones (not supported in mode 3)");
    }
    std::vector<std::string> ch;
    for (const std::string& name : model::pv_variable_names()) ch.push_back(csv_name(name));
    return ch;
  }
  r.layout = ViChannelLayout::of(m, element_phases(circuit_, r.cls, r.element), conductors);
  return vi_channel_names(r.layout);
}

void MonitorRecorder::terminal_vi(const PowerFlow& pf, const model::Monitor& m, const Recorded& r,
                                  std::vector<cplx>* v, std::vector<cplx>* i,
                                  bool every_terminal) const {
  const auto disabled = [&] {
    throw Error(m.defined_at, "Monitor." + m.name + ": " + m.element + " is disabled");
  };
  std::vector<int> nodes;
  if (is_shunt_device(r.cls)) {
    *i = pf.shunt_terminal_currents(r.cls, r.element);
    if (i->empty()) disabled();
    nodes = pf.network().element_nodes(r.cls, r.element);
  } else {
    const int p = pf.network().primitive_of(r.cls, r.element);
    if (p < 0) disabled();
    const Primitive& prim = pf.network().primitives()[static_cast<size_t>(p)];
    const auto first =
        every_terminal ? 0L : static_cast<long>((m.terminal - 1) * prim.conductors_per_terminal);
    const auto last = every_terminal ? static_cast<long>(prim.nodes.size())
                                     : first + prim.conductors_per_terminal;
    const std::vector<cplx> all = pf.terminal_currents(r.cls, r.element);
    i->assign(all.begin() + first, all.begin() + last);
    nodes.assign(prim.nodes.begin() + first, prim.nodes.begin() + last);
  }
  v->clear();
  for (int node : nodes) {
    v->push_back(node == kGround ? cplx(0, 0) : pf.voltages()[static_cast<size_t>(node)]);
  }
}

void MonitorRecorder::terminal(const PowerFlow& pf, size_t k, std::vector<cplx>* v,
                               std::vector<cplx>* i) const {
  const Recorded& r = monitors_[k];
  terminal_vi(pf, circuit_.monitors.items()[r.monitor], r, v, i);
}

void MonitorRecorder::sample_one(const PowerFlow& pf, Recorded* r) const {
  const model::Monitor& m = circuit_.monitors.items()[r->monitor];
  if (m.base_mode() == 2) {
    const model::Transformer& t = circuit_.transformers.items()[r->element];
    r->values.push_back(static_cast<float>(t.windings[static_cast<size_t>(m.terminal - 1)].tap));
    return;
  }
  if (m.base_mode() == 3 && r->cls == ElementClass::kLoad) return;
  if (m.base_mode() == 3) {
    const model::PVSystem& pv = circuit_.pvsystems.items()[r->element];
    for (double x : model::pv_variables(pv, circuit_)) r->values.push_back(static_cast<float>(x));
    return;
  }
  if (m.base_mode() == 6) {
    for (int s : circuit_.capacitors.items()[r->element].states) {
      r->values.push_back(static_cast<float>(s));
    }
    return;
  }
  std::vector<cplx> v, i;
  const int mode = m.base_mode();
  terminal_vi(pf, m, *r, &v, &i, mode == 9 || mode == 11);
  if (mode == 9) {  // TDSSCktElement.Losses: the power into every conductor, W and var
    cplx s(0, 0);
    for (size_t k = 0; k < v.size(); ++k) s += v[k] * std::conj(i[k]);
    r->values.push_back(static_cast<float>(s.real()));
    r->values.push_back(static_cast<float>(s.imag()));
    return;
  }
  if (mode == 11) {
    for (const std::vector<cplx>* z : {&v, &i}) {
      for (const cplx& x : *z) {
        const cplx p = polar_degrees(x);
        r->values.push_back(static_cast<float>(p.real()));
        r->values.push_back(static_cast<float>(p.imag()));
      }
    }
    return;
  }
  vi_channel_values(r->layout, std::move(v), std::move(i), &r->values);
}

void MonitorRecorder::sample(const PowerFlow& pf, const model::SolutionTime& time) {
  for (Recorded& r : monitors_) {
    r.values.push_back(static_cast<float>(time.hour));
    r.values.push_back(static_cast<float>(time.sec));
    sample_one(pf, &r);
  }
  ++samples_;
}

void MonitorRecorder::clear() {
  for (Recorded& r : monitors_) r.values.clear();
  samples_ = 0;
}

std::string MonitorRecorder::file_name(const std::string& circuit_name, size_t k) const {
  return circuit_name + "_Mon_" + monitors_[k].name + "_1.csv";
}

std::string MonitorRecorder::csv(size_t k) const {
  const Recorded& r = monitors_[k];
  std::string text = "hour,t(sec)";
  for (const std::string& c : r.channels) text += "," + c;
  text += "\n";
  const size_t width = r.channels.size() + 2;
  char cell[64];
  for (size_t row = 0; row + width <= r.values.size(); row += width) {
    std::snprintf(cell, sizeof cell, "%.0f, %.5f", static_cast<double>(r.values[row]),
                  static_cast<double>(r.values[row + 1]));
    text += cell;
    for (size_t c = 2; c < width; ++c) text += ", " + six_digits(r.values[row + c]);
    text += "\n";
  }
  return text;
}

}  // namespace gridrl::powerflow
