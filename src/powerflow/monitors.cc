#include "powerflow/monitors.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>

#include "common/error.h"
#include "powerflow/control_devices.h"

namespace gridrl::powerflow {
namespace {

using model::ElementClass;

constexpr double kRadToDeg = 57.29577951308232;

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
  } else if (kind == "line" || kind == "transformer" || kind == "capacitor" || kind == "reactor") {
    fail("does not exist");
  } else {
    fail("is not supported (gridrl monitors lines, transformers, capacitors and reactors)");
  }
  if (m.mode == 2 && *cls != ElementClass::kTransformer) fail("is not a transformer (mode 2)");
  if (m.mode == 6 && *cls != ElementClass::kCapacitor) fail("is not a capacitor (mode 6)");
}

// The header names of a mode 0 or 1 monitor with `conductors` per terminal.
std::vector<std::string> vi_channels(const model::Monitor& m, int conductors) {
  std::vector<std::string> ch;
  const auto add = [&](const std::string& a, const std::string& b) {
    ch.push_back(a);
    ch.push_back(b);
  };
  for (int pass = 0; pass < (m.mode == 0 ? 2 : 1); ++pass) {
    for (int i = 1; i <= conductors; ++i) {
      const std::string n = std::to_string(i);
      if (m.mode == 1) {
        if (m.p_polar)
          add("\"S" + n + " (kVA)\"", "Ang" + n);
        else
          add("\"P" + n + " (kW)\"", "\"Q" + n + " (kvar)\"");
      } else {
        const std::string q = pass == 0 ? "V" : "I";
        if (m.vi_polar)
          add(q + n, q + "Angle" + n);
        else
          add(q + n + ".re", q + n + ".im");
      }
    }
  }
  return ch;
}

void add_complex(std::complex<double> z, bool polar, std::vector<float>* out) {
  if (polar) {
    out->push_back(static_cast<float>(std::abs(z)));
    out->push_back(static_cast<float>(std::atan2(z.imag(), z.real()) * kRadToDeg));
  } else {
    out->push_back(static_cast<float>(z.real()));
    out->push_back(static_cast<float>(z.imag()));
  }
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
  const model::Circuit& circuit = circuit_;
  const std::vector<model::Monitor>& ms = circuit.monitors.items();
  for (size_t k = 0; k < ms.size(); ++k) {
    const model::Monitor& m = ms[k];
    if (!m.enabled) continue;
    Recorded r;
    r.monitor = k;
    r.name = m.name;
    find_element(circuit, m, &r.cls, &r.element);
    if (m.mode == 2) {
      const model::Transformer& t = circuit.transformers.items()[r.element];
      if (m.terminal < 1 || m.terminal > static_cast<int>(t.windings.size())) {
        throw Error(m.defined_at, "Monitor." + m.name + ": terminal " + std::to_string(m.terminal) +
                                      " is not a winding of " + m.element);
      }
      r.channels = {"\"Tap (pu)\""};
    } else if (m.mode == 6) {
      const size_t steps = circuit.capacitors.items()[r.element].states.size();
      for (size_t s = 1; s <= steps; ++s) r.channels.push_back("Step_" + std::to_string(s));
    } else {
      const int p = pf.network().primitive_of(r.cls, r.element);
      if (p < 0) throw Error(m.defined_at, "Monitor." + m.name + ": " + m.element + " is disabled");
      const Primitive& prim = pf.network().primitives()[static_cast<size_t>(p)];
      const int terminals =
          static_cast<int>(prim.nodes.size()) / std::max(1, prim.conductors_per_terminal);
      if (m.terminal < 1 || m.terminal > terminals) {
        throw Error(m.defined_at, "Monitor." + m.name + ": " + m.element + " has no terminal " +
                                      std::to_string(m.terminal));
      }
      r.channels = vi_channels(m, prim.conductors_per_terminal);
    }
    monitors_.push_back(r);
  }
}

void MonitorRecorder::sample_one(const PowerFlow& pf, Recorded* r) const {
  const model::Monitor& m = circuit_.monitors.items()[r->monitor];
  if (m.mode == 2) {
    const model::Transformer& t = circuit_.transformers.items()[r->element];
    r->values.push_back(static_cast<float>(t.windings[static_cast<size_t>(m.terminal - 1)].tap));
    return;
  }
  if (m.mode == 6) {
    for (int s : circuit_.capacitors.items()[r->element].states) {
      r->values.push_back(static_cast<float>(s));
    }
    return;
  }
  const Network& net = pf.network();
  const int p = net.primitive_of(r->cls, r->element);
  if (p < 0) throw Error(m.defined_at, "Monitor." + m.name + ": " + m.element + " is disabled");
  const Primitive& prim = net.primitives()[static_cast<size_t>(p)];
  const int per = prim.conductors_per_terminal;
  const int base = (m.terminal - 1) * per;
  const std::vector<cplx> i = pf.terminal_currents(r->cls, r->element);
  std::vector<cplx> v(static_cast<size_t>(per));
  for (int k = 0; k < per; ++k) {
    const int node = prim.nodes[static_cast<size_t>(base + k)];
    v[static_cast<size_t>(k)] =
        node == kGround ? cplx(0, 0) : pf.voltages()[static_cast<size_t>(node)];
  }
  if (m.mode == 1) {
    // CalcKPowers: V x conj(I) into the terminal, kVA.
    for (int k = 0; k < per; ++k) {
      add_complex(v[static_cast<size_t>(k)] * std::conj(i[static_cast<size_t>(base + k)]) * 0.001,
                  m.p_polar, &r->values);
    }
    return;
  }
  for (int k = 0; k < per; ++k) add_complex(v[static_cast<size_t>(k)], m.vi_polar, &r->values);
  for (int k = 0; k < per; ++k) {
    add_complex(i[static_cast<size_t>(base + k)], m.vi_polar, &r->values);
  }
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
