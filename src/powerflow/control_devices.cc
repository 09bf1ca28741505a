#include "powerflow/control_devices.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/strings.h"

namespace gridrl::powerflow {
namespace {

using model::ElementClass;

// Pascal's Round: halves go to the even neighbour.
double round_half_even(double x) { return std::nearbyint(x); }

// The power (W + j var) into conductors [first, first + count) of an element, `nodes` its
// conductors' nodes (negative: ground) and `currents` the currents into them
// (TDSSCktElement.Power over a terminal's conductors).
cplx power_into(const PowerFlow& pf, const std::vector<int>& nodes,
                const std::vector<cplx>& currents, int first, int count) {
  cplx s(0, 0);
  for (int k = first; k < first + count; ++k) {
    const int node = nodes[static_cast<size_t>(k)];
    if (node >= 0) {
      s += pf.voltages()[static_cast<size_t>(node)] * std::conj(currents[static_cast<size_t>(k)]);
    }
  }
  return s;
}

// What a RegControl reads (the middle of TRegControlObj.Sample): the control voltage on the PT
// secondary (120 V scale) after line-drop compensation, and the voltage vlimit is compared with.
struct RegulatorReading {
  cplx v_control;
  double v_local = 0;  // |v_control| before compensation; with a remote bus, winding phase 1's
};

// The winding's voltages across each phase (TTransfObj.GetWindingVoltages): wye phase to its
// neutral, delta phase to the next phase, a single phase across its two conductors.
std::vector<cplx> winding_voltages(const PowerFlow& pf, const model::Transformer& t, size_t t_index,
                                   int w) {
  const std::vector<int> nodes = pf.network().element_nodes(ElementClass::kTransformer, t_index);
  auto node_v = [&](int conductor) {
    const int node = nodes[static_cast<size_t>(conductor)];
    return node >= 0 ? pf.voltages()[static_cast<size_t>(node)] : cplx(0, 0);
  };
  const int nph = t.phases;
  const int base = w * (nph + 1);
  std::vector<cplx> v(static_cast<size_t>(nph));
  for (int p = 0; p < nph; ++p) {
    const bool to_neutral =
        nph == 1 || t.windings[static_cast<size_t>(w)].conn == model::Connection::kWye;
    v[static_cast<size_t>(p)] =
        node_v(base + p) - node_v(to_neutral ? base + nph : base + (p + 1) % nph);
  }
  return v;
}

// The phase a RegControl reads (GetControlVoltage): PTphase, or the largest or smallest.
int controlled_phase(const model::RegControl& rc, const std::vector<cplx>& v) {
  if (rc.pt_phase > 0) return rc.pt_phase <= static_cast<int>(v.size()) ? rc.pt_phase - 1 : 0;
  int chosen = 0;
  for (size_t p = 1; p < v.size(); ++p) {
    const bool better = rc.pt_phase == -1
                            ? std::abs(v[p]) > std::abs(v[static_cast<size_t>(chosen)])
                            : std::abs(v[p]) < std::abs(v[static_cast<size_t>(chosen)]);
    if (better) chosen = static_cast<int>(p);
  }
  return chosen;
}

bool looking_reverse(const model::RegControl& rc) { return rc.in_reverse_mode || rc.in_cogen_mode; }

RegulatorReading read_regulator(const PowerFlow& pf, const model::RegControl& rc,
                                const model::Transformer& t, size_t t_index) {
  const Network& net = pf.network();
  const int w = rc.winding - 1;
  RegulatorReading r;
  if (!rc.bus.empty()) {
    const model::BusConnection bc = model::parse_bus_connection(rc.bus, rc.defined_at);
    const int b = net.find_bus(bc.bus);
    if (b < 0)
      throw Error(rc.defined_at, "RegControl." + rc.name + ": bus '" + rc.bus + "' not found");
    const int number = bc.nodes.empty() ? 1 : bc.nodes[0];
    bool found = false;
    for (int node : net.buses()[static_cast<size_t>(b)].nodes) {
      if (net.nodes()[static_cast<size_t>(node)].number == number) {
        r.v_control = pf.voltages()[static_cast<size_t>(node)] / rc.remote_ptratio;
        found = true;
        break;
      }
    }
    if (!found) {
      throw Error(rc.defined_at, "RegControl." + rc.name + ": node " + std::to_string(number) +
                                     " of bus " + bc.bus + " not found");
    }
    if (rc.vlimit > 0) r.v_local = std::abs(winding_voltages(pf, t, t_index, w)[0] / rc.ptratio);
    return r;  // no line-drop compensation with a remote bus
  }
  const std::vector<cplx> v = winding_voltages(pf, t, t_index, w);
  const int phase = controlled_phase(rc, v);
  r.v_control = v[static_cast<size_t>(phase)] / rc.ptratio;
  r.v_local = std::abs(r.v_control);
  if (rc.r != 0 || rc.x != 0 || rc.ldc_z > 0) {
    // Line-drop compensation with the current into the monitored terminal; the reverse
    // settings in reverse or cogeneration mode.
    const int nph = t.phases;
    const std::vector<cplx> i = pf.terminal_currents(ElementClass::kTransformer, t_index);
    const cplx i_ldc = i[static_cast<size_t>(w * (nph + 1) + phase)] / rc.ctprim;
    const bool rev = looking_reverse(rc);
    if (rc.ldc_z == 0) {
      r.v_control += (rev ? cplx(rc.rev_r, rc.rev_x) : cplx(rc.r, rc.x)) * i_ldc;
    } else {
      // Beckwith's LDC_Z: magnitudes only.
      r.v_control =
          cplx(std::abs(r.v_control) - std::abs(i_ldc) * (rev ? rc.rev_ldc_z : rc.ldc_z), 0);
    }
  }
  return r;
}

// The element a CapControl monitors ("line.l1", a transformer or a capacitor).
void monitored_element(const model::Circuit& c, const model::CapControl& cc, ElementClass* cls,
                       size_t* index) {
  const size_t dot = cc.element.find('.');
  const std::string class_name = cc.element.substr(0, dot);
  const std::string name = dot == std::string::npos ? "" : cc.element.substr(dot + 1);
  if (class_name == "line" && c.lines.find(name)) {
    *cls = ElementClass::kLine;
    *index = c.lines.position(name);
  } else if (class_name == "transformer" && c.transformers.find(name)) {
    *cls = ElementClass::kTransformer;
    *index = c.transformers.position(name);
  } else if (class_name == "capacitor" && c.capacitors.find(name)) {
    *cls = ElementClass::kCapacitor;
    *index = c.capacitors.position(name);
  } else {
    throw Error(cc.defined_at,
                "CapControl." + cc.name + ": element '" + cc.element + "' not found");
  }
}

// What a CapControl compares with its settings: volts or amps on the PT/CT secondary, or
// the kvar into the monitored terminal.
double capcontrol_measurement(const PowerFlow& pf, const model::CapControl& cc, ElementClass cls,
                              size_t index, const Primitive& prim) {
  const int per = prim.conductors_per_terminal;
  const int base = (cc.terminal - 1) * per;
  const std::vector<cplx> i = pf.terminal_currents(cls, index);
  auto node_v = [&](int cond) {
    const int node = prim.nodes[static_cast<size_t>(cond)];
    return node >= 0 ? pf.voltages()[static_cast<size_t>(node)] : cplx(0, 0);
  };
  using T = model::CapControl::Type;
  const int ph = std::max(1, cc.pt_phase) - 1;
  switch (cc.type) {
    case T::kVoltage:
      return std::abs(node_v(base + ph)) / cc.ptratio;
    case T::kCurrent:
      return std::abs(i[static_cast<size_t>(std::max(1, cc.ct_phase) - 1)]) / cc.ctratio;
    case T::kKvar:
      return power_into(pf, prim.nodes, i, base, per).imag() / 1000.0;
    case T::kPf:
    case T::kTime:
      break;
  }
  throw Error(cc.defined_at, "CapControl." + cc.name + ": type PF/time is not supported");
}

// The monitored element's primitive, or null when the element is not in the power flow.
const Primitive* monitored_primitive(const PowerFlow& pf, const model::CapControl& cc,
                                     ElementClass* cls, size_t* index) {
  monitored_element(const_cast<PowerFlow&>(pf).circuit(), cc, cls, index);
  const int p = pf.network().primitive_of(*cls, *index);
  return p < 0 ? nullptr : &pf.network().primitives()[static_cast<size_t>(p)];
}

const model::Capacitor& controlled_capacitor(const model::Circuit& c, const model::CapControl& cc) {
  const model::Capacitor* cap = c.capacitors.find(cc.capacitor);
  if (cap == nullptr) {
    throw Error(cc.defined_at,
                "CapControl." + cc.name + ": capacitor '" + cc.capacitor + "' not found");
  }
  return *cap;
}

}  // namespace

double tap_increment(const model::Winding& w) {
  return w.num_taps == 0 ? 0.0 : (w.max_tap - w.min_tap) / w.num_taps;
}

const model::Transformer& controlled_transformer(const model::Circuit& c,
                                                 const model::RegControl& rc, size_t* index) {
  const model::Transformer* t = c.transformers.find(rc.transformer);
  if (t == nullptr) {
    throw Error(rc.defined_at,
                "RegControl." + rc.name + ": transformer '" + rc.transformer + "' does not exist");
  }
  *index = c.transformers.position(rc.transformer);
  return *t;
}

TapNeed regulator_need(const PowerFlow& pf, size_t k) {
  const model::Circuit& c = const_cast<PowerFlow&>(pf).circuit();
  const model::RegControl& rc = c.regcontrols.items()[k];
  TapNeed need;
  if (!rc.enabled || rc.max_tap_change <= 0) return need;
  size_t t_index = 0;
  const model::Transformer& t = controlled_transformer(c, rc, &t_index);
  if (!t.enabled) return need;
  if (rc.winding < 1 || rc.winding > static_cast<int>(t.windings.size())) {
    throw Error(rc.defined_at, "RegControl." + rc.name + ": winding out of range");
  }
  need.active = true;
  const int tap_w = regulated_winding(rc);
  const model::Winding& tw = t.windings[static_cast<size_t>(tap_w)];
  const double inc = tap_increment(tw);
  const bool reverse_logic = (rc.reversible || rc.cogen) && rc.bus.empty();
  if (reverse_logic && looking_reverse(rc) && rc.rev_neutral) {
    // Reverse neutral: run the tap to 1.0 pu, at tapdelay, whatever the voltage.
    need.to_neutral = true;
    if (inc > 0 && std::fabs(tw.tap - 1.0) > 1e-12) {
      need.change_pu = round_half_even((1.0 - tw.tap) / inc) * inc;
    }
    need.out_of_band = need.change_pu != 0;
    need.can_move = true;
    return need;
  }
  const RegulatorReading reading = read_regulator(pf, rc, t, t_index);
  double vactual = std::abs(reading.v_control);
  double vreg = rc.vreg, band = rc.band;
  if (rc.in_reverse_mode) {
    vactual /= tw.tap;  // the voltage on the other side, as OpenDSS estimates it
    vreg = rc.rev_vreg;
    band = rc.rev_band;
  } else if (rc.in_cogen_mode) {
    vreg = rc.rev_vreg;
    band = rc.rev_band;
  }
  need.v_control = vactual;
  double vboost = vreg - vactual;
  need.out_of_band = std::fabs(vboost) > band / 2.0;
  if (rc.vlimit > 0 && reading.v_local > rc.vlimit) {
    need.out_of_band = true;
    vboost = rc.vlimit - reading.v_local;
  }
  if (!need.out_of_band) return need;
  if (inc <= 0) return need;
  const double boost_pu = vboost * rc.ptratio / winding_vbase_v(t, rc.winding - 1);
  need.change_pu = round_half_even(boost_pu / inc) * inc;
  // A tap on the other winding, or regulating the other side, moves the other way.
  if (tap_w != rc.winding - 1 || rc.in_reverse_mode) need.change_pu = -need.change_pu;
  need.can_move = need.change_pu > 0 ? tw.tap < tw.max_tap : tw.tap > tw.min_tap;
  return need;
}

ReverseCheck regulator_reverse_check(const PowerFlow& pf, size_t k) {
  const model::Circuit& c = const_cast<PowerFlow&>(pf).circuit();
  const model::RegControl& rc = c.regcontrols.items()[k];
  if (!rc.enabled || rc.max_tap_change <= 0 || !(rc.reversible || rc.cogen) || !rc.bus.empty()) {
    return ReverseCheck::kNothing;
  }
  size_t t_index = 0;
  const model::Transformer& t = controlled_transformer(c, rc, &t_index);
  if (!t.enabled) return ReverseCheck::kNothing;
  // The power into the monitored winding's conductors (TDSSCktElement.Power), negated: watts
  // flowing forward, out of that winding.
  const int nc = t.phases + 1;
  const double forward_w =
      -power_into(pf, pf.network().element_nodes(ElementClass::kTransformer, t_index),
                  pf.terminal_currents(ElementClass::kTransformer, t_index), (rc.winding - 1) * nc,
                  nc)
           .real();
  const double threshold_w = rc.rev_threshold_kw * 1000.0;
  // Looking forward: reverse when the power runs backwards; looking reverse (or in cogen
  // mode): back when it runs forward again. A queued change is dropped when the power returns.
  const bool wants_change =
      looking_reverse(rc) ? forward_w > threshold_w : forward_w < -threshold_w;
  const bool back = looking_reverse(rc) ? forward_w <= threshold_w : forward_w >= -threshold_w;
  if (!rc.reverse_pending) return wants_change ? ReverseCheck::kQueue : ReverseCheck::kNothing;
  return back ? ReverseCheck::kDrop : ReverseCheck::kNothing;
}

std::string regulator_reverse(model::RegControl* rc) {
  if (!rc->reverse_pending) return "";
  rc->reverse_pending = false;
  // Cogeneration mode takes precedence when both are enabled.
  bool& mode = rc->cogen ? rc->in_cogen_mode : rc->in_reverse_mode;
  mode = !mode;
  return "RegControl." + rc->name + ": " + (rc->cogen ? "cogeneration" : "reverse") + " mode " +
         (mode ? "on" : "off");
}

double regulator_tap_increment(const model::Circuit& c, size_t k) {
  const model::RegControl& rc = c.regcontrols.items()[k];
  size_t t_index = 0;
  const model::Transformer& t = controlled_transformer(c, rc, &t_index);
  return tap_increment(t.windings[static_cast<size_t>(regulated_winding(rc))]);
}

TapMove move_tap(PowerFlow* pf, size_t k, double change_pu) {
  model::Circuit& c = pf->circuit();
  const model::RegControl& rc = c.regcontrols.items()[k];
  size_t t_index = 0;
  controlled_transformer(c, rc, &t_index);
  model::Winding& w =
      c.transformers.items()[t_index].windings[static_cast<size_t>(regulated_winding(rc))];
  TapMove m;
  m.before = w.tap;
  w.tap = std::clamp(w.tap + change_pu, w.min_tap, w.max_tap);
  m.after = w.tap;
  pf->refresh_primitive(ElementClass::kTransformer, t_index);
  return m;
}

int capacitor_steps_in(const model::Capacitor& cap) {
  int closed = 0;
  for (int s : cap.states) closed += s;
  return closed;
}

CapChange capcontrol_need(const PowerFlow& pf, size_t k, bool* keeps_pending) {
  if (keeps_pending != nullptr) *keeps_pending = false;
  const model::Circuit& c = const_cast<PowerFlow&>(pf).circuit();
  const model::CapControl& cc = c.capcontrols.items()[k];
  if (!cc.enabled) return CapChange::kNone;
  const model::Capacitor& cap = controlled_capacitor(c, cc);
  ElementClass cls;
  size_t index = 0;
  const Primitive* prim = monitored_primitive(pf, cc, &cls, &index);
  if (prim == nullptr) return CapChange::kNone;
  const int closed = capacitor_steps_in(cap);
  using T = model::CapControl::Type;
  if (cc.volt_override && cc.type != T::kVoltage) {
    model::CapControl as_voltage = cc;
    as_voltage.type = T::kVoltage;
    const double v = capcontrol_measurement(pf, as_voltage, cls, index, *prim);
    if (closed == 0 && v < cc.vmin) return CapChange::kClose;
    if (closed > 0 && v > cc.vmax) return CapChange::kOpen;
  }
  const double x = capcontrol_measurement(pf, cc, cls, index, *prim);
  // Voltage control switches on below its setting; current, kvar control above.
  const bool on = cc.type == T::kVoltage ? x < cc.on_setting : x > cc.on_setting;
  const bool off = cc.type == T::kVoltage ? x > cc.off_setting : x < cc.off_setting;
  if (closed > 0 && off) return CapChange::kOpen;
  const bool steps_left = closed < static_cast<int>(cap.states.size());
  if (steps_left && on) return CapChange::kClose;
  // A closed current or kvar control with steps left leaves its pending change as it was
  // (TCapControlObj.Sample resets it only in the other branches).
  if (keeps_pending != nullptr && closed > 0 && steps_left && cc.type != T::kVoltage) {
    *keeps_pending = true;
  }
  return CapChange::kNone;
}

bool switch_capacitor(PowerFlow* pf, size_t k, CapChange change) {
  model::Circuit& c = pf->circuit();
  const model::CapControl& cc = c.capcontrols.items()[k];
  controlled_capacitor(c, cc);
  const size_t cap_index = c.capacitors.position(cc.capacitor);
  model::Capacitor& cap = c.capacitors.items()[cap_index];
  bool changed = false;
  if (change == CapChange::kClose) {
    for (int& s : cap.states)
      if (s == 0) {
        s = 1;
        changed = true;
        break;
      }
  } else if (change == CapChange::kOpen) {
    for (auto it = cap.states.rbegin(); it != cap.states.rend(); ++it)
      if (*it == 1) {
        *it = 0;
        changed = true;
        break;
      }
  }
  pf->refresh_primitive(ElementClass::kCapacitor, cap_index);
  return changed;
}

int regulated_winding(const model::RegControl& rc) {
  return (rc.tap_winding > 0 ? rc.tap_winding : rc.winding) - 1;
}

double regulator_sensed_voltage(const PowerFlow& pf, size_t k) {
  const model::Circuit& c = const_cast<PowerFlow&>(pf).circuit();
  const model::RegControl& rc = c.regcontrols.items()[k];
  size_t t_index = 0;
  const model::Transformer& t = controlled_transformer(c, rc, &t_index);
  return std::abs(read_regulator(pf, rc, t, t_index).v_control);
}

int tap_position(const model::Transformer& t, int winding) {
  const model::Winding& w = t.windings[static_cast<size_t>(winding)];
  const double inc = tap_increment(w);
  if (inc <= 0) return 0;
  // TControlledTransformerObj.TapPosition, with Pascal's Round.
  return static_cast<int>(round_half_even((w.tap - (w.max_tap + w.min_tap) / 2.0) / inc));
}

}  // namespace gridrl::powerflow
