#include "powerflow/controls.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/error.h"
#include "common/strings.h"

namespace gridrl::powerflow {
namespace {

using model::ElementClass;

struct PendingAction {
  double delay_s = 0;
  enum class Kind { kTap, kCapacitor } kind = Kind::kTap;
  size_t control = 0;
  double amount = 0;  // tap change in per unit (taps), or +1/-1 capacitor step
};

double tap_increment(const model::Winding& w) {
  return w.num_taps == 0 ? 0.0 : (w.max_tap - w.min_tap) / w.num_taps;
}

// Pascal's Round: halves go to the even neighbour.
double round_half_even(double x) { return std::nearbyint(x); }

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

// Voltage the regulator sees on the PT secondary (complex, volts on the 120 V scale).
cplx regulator_voltage(const PowerFlow& pf, const model::RegControl& rc,
                       const model::Transformer& t, size_t t_index) {
  const Network& net = pf.network();
  const int w = rc.winding - 1;
  const int nph = t.phases;
  const int nc = nph + 1;
  const std::vector<int> nodes = net.element_nodes(ElementClass::kTransformer, t_index);
  auto node_v = [&](int node) {
    return node >= 0 ? pf.voltages()[static_cast<size_t>(node)] : cplx(0, 0);
  };
  int phase = std::max(1, rc.pt_phase) - 1;
  if (phase >= nph) phase = 0;
  if (!rc.bus.empty()) {
    const model::BusConnection bc = model::parse_bus_connection(rc.bus, rc.defined_at);
    const int b = net.find_bus(bc.bus);
    if (b < 0)
      throw Error(rc.defined_at, "RegControl." + rc.name + ": bus '" + rc.bus + "' not found");
    const int number = bc.nodes.empty() ? 1 : bc.nodes[0];
    for (int node : net.buses()[static_cast<size_t>(b)].nodes) {
      if (net.nodes()[static_cast<size_t>(node)].number == number) return node_v(node) / rc.ptratio;
    }
    throw Error(rc.defined_at, "RegControl." + rc.name + ": node " + std::to_string(number) +
                                   " of bus " + bc.bus + " not found");
  }
  const int base = w * nc;
  cplx vw;
  if (nph == 1) {
    vw = node_v(nodes[static_cast<size_t>(base)]) - node_v(nodes[static_cast<size_t>(base + 1)]);
  } else if (t.windings[static_cast<size_t>(w)].conn == model::Connection::kWye) {
    vw = node_v(nodes[static_cast<size_t>(base + phase)]) -
         node_v(nodes[static_cast<size_t>(base + nph)]);
  } else {
    const int next = (phase + 1) % nph;
    vw = node_v(nodes[static_cast<size_t>(base + phase)]) -
         node_v(nodes[static_cast<size_t>(base + next)]);
  }
  cplx vcontrol = vw / rc.ptratio;
  if (rc.r != 0 || rc.x != 0) {
    // Line-drop compensation with the current into the monitored terminal.
    const std::vector<cplx> i = pf.terminal_currents(ElementClass::kTransformer, t_index);
    const cplx i_ldc = i[static_cast<size_t>(base + (nph == 1 ? 0 : phase))] / rc.ctprim;
    vcontrol += cplx(rc.r, rc.x) * i_ldc;
  }
  return vcontrol;
}

bool sample_regcontrol(const PowerFlow& pf, size_t k, PendingAction* action) {
  const model::Circuit& c = const_cast<PowerFlow&>(pf).circuit();
  const model::RegControl& rc = c.regcontrols.items()[k];
  if (!rc.enabled || rc.max_tap_change <= 0) return false;
  size_t t_index = 0;
  const model::Transformer& t = controlled_transformer(c, rc, &t_index);
  if (!t.enabled) return false;
  if (rc.winding < 1 || rc.winding > static_cast<int>(t.windings.size())) {
    throw Error(rc.defined_at, "RegControl." + rc.name + ": winding out of range");
  }
  const int tap_w = (rc.tap_winding > 0 ? rc.tap_winding : rc.winding) - 1;
  const model::Winding& tw = t.windings[static_cast<size_t>(tap_w)];
  const double vactual = std::abs(regulator_voltage(pf, rc, t, t_index));
  double vboost = rc.vreg - vactual;
  bool need = std::fabs(vboost) > rc.band / 2.0;
  if (rc.vlimit > 0 && vactual > rc.vlimit) {
    need = true;
    vboost = rc.vlimit - vactual;
  }
  if (!need) return false;
  const double inc = tap_increment(tw);
  if (inc <= 0) return false;
  const double boost_pu = vboost * rc.ptratio / winding_vbase_v(t, rc.winding - 1);
  double pending = round_half_even(boost_pu / inc) * inc;
  if (tap_w != rc.winding - 1) pending = -pending;
  if (pending == 0) return false;
  if (pending > 0 && tw.tap >= tw.max_tap) return false;
  if (pending < 0 && tw.tap <= tw.min_tap) return false;
  action->kind = PendingAction::Kind::kTap;
  action->control = k;
  action->delay_s = rc.delay_s;
  action->amount = pending;
  return true;
}

std::string apply_tap(PowerFlow* pf, const PendingAction& a) {
  model::Circuit& c = pf->circuit();
  const model::RegControl& rc = c.regcontrols.items()[a.control];
  size_t t_index = 0;
  controlled_transformer(c, rc, &t_index);
  model::Transformer& t = c.transformers.items()[t_index];
  const int tap_w = (rc.tap_winding > 0 ? rc.tap_winding : rc.winding) - 1;
  model::Winding& w = t.windings[static_cast<size_t>(tap_w)];
  const double inc = tap_increment(w);
  // Static mode moves 70% of the computed change, at least one step, at most maxtapchange.
  int steps = static_cast<int>(std::trunc(0.7 * std::fabs(a.amount) / inc));
  steps = std::min(std::max(steps, 1), rc.max_tap_change);
  const double before = w.tap;
  w.tap = std::clamp(w.tap + std::copysign(steps * inc, a.amount), w.min_tap, w.max_tap);
  pf->refresh_primitive(ElementClass::kTransformer, t_index);
  return "RegControl." + rc.name + ": tap " + (a.amount > 0 ? "+" : "-") + std::to_string(steps) +
         " (" + std::to_string(before) + " -> " + std::to_string(w.tap) + ")";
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
    case T::kKvar: {
      cplx s(0, 0);
      for (int k = 0; k < per; ++k)
        s += node_v(base + k) * std::conj(i[static_cast<size_t>(base + k)]);
      return s.imag() / 1000.0;
    }
    case T::kPf:
    case T::kTime:
      break;
  }
  throw Error(cc.defined_at, "CapControl." + cc.name + ": type PF/time is not supported");
}

// CapControl measurement and one-step switching.
bool sample_capcontrol(const PowerFlow& pf, size_t k, PendingAction* action) {
  const model::Circuit& c = const_cast<PowerFlow&>(pf).circuit();
  const model::CapControl& cc = c.capcontrols.items()[k];
  if (!cc.enabled) return false;
  const model::Capacitor* cap = c.capacitors.find(cc.capacitor);
  if (cap == nullptr) {
    throw Error(cc.defined_at,
                "CapControl." + cc.name + ": capacitor '" + cc.capacitor + "' not found");
  }
  ElementClass cls;
  size_t index = 0;
  monitored_element(c, cc, &cls, &index);
  const int p = pf.network().primitive_of(cls, index);
  if (p < 0) return false;
  const Primitive& prim = pf.network().primitives()[static_cast<size_t>(p)];
  const double x = capcontrol_measurement(pf, cc, cls, index, prim);
  const int nsteps = static_cast<int>(cap->states.size());
  int closed = 0;
  for (int s : cap->states) closed += s;
  // Voltage control switches on below its setting; current, kvar control above.
  using T = model::CapControl::Type;
  const bool on_test = cc.type == T::kVoltage ? x < cc.on_setting : x > cc.on_setting;
  const bool off_test = cc.type == T::kVoltage ? x > cc.off_setting : x < cc.off_setting;
  action->kind = PendingAction::Kind::kCapacitor;
  action->control = k;
  if (closed > 0 && off_test) {
    action->amount = -1;
    action->delay_s = cc.delay_off_s;
    return true;
  }
  if (closed < nsteps && on_test) {
    action->amount = +1;
    action->delay_s = cc.delay_s;
    return true;
  }
  return false;
}

std::string apply_capacitor(PowerFlow* pf, const PendingAction& a) {
  model::Circuit& c = pf->circuit();
  const model::CapControl& cc = c.capcontrols.items()[a.control];
  const size_t cap_index = c.capacitors.position(cc.capacitor);
  model::Capacitor& cap = c.capacitors.items()[cap_index];
  if (a.amount > 0) {
    for (int& s : cap.states)
      if (s == 0) {
        s = 1;
        break;
      }
  } else {
    for (auto it = cap.states.rbegin(); it != cap.states.rend(); ++it)
      if (*it == 1) {
        *it = 0;
        break;
      }
  }
  pf->refresh_primitive(ElementClass::kCapacitor, cap_index);
  return "CapControl." + cc.name + (a.amount > 0 ? ": step in" : ": step out");
}

}  // namespace

double regulator_sensed_voltage(const PowerFlow& pf, size_t k) {
  const model::Circuit& c = const_cast<PowerFlow&>(pf).circuit();
  const model::RegControl& rc = c.regcontrols.items()[k];
  size_t t_index = 0;
  const model::Transformer& t = controlled_transformer(c, rc, &t_index);
  return std::abs(regulator_voltage(pf, rc, t, t_index));
}

int tap_position(const model::Transformer& t, int winding) {
  const model::Winding& w = t.windings[static_cast<size_t>(winding)];
  const double inc = tap_increment(w);
  if (inc <= 0) return 0;
  return static_cast<int>(std::lround((w.tap - (w.max_tap + w.min_tap) / 2.0) / inc));
}

ControlSummary solve_with_controls(PowerFlow* pf, const SolveOptions& options) {
  ControlSummary summary;
  const model::Circuit& c = pf->circuit();
  const bool controls_on = c.settings.control_mode == model::ControlMode::kStatic;
  const int max_rounds = c.settings.max_control_iterations;
  for (int round = 1;; ++round) {
    summary.last = pf->solve(options);
    summary.control_iterations = round;
    summary.total_iterations += summary.last.iterations;
    if (!summary.last.converged() || !controls_on) return summary;
    std::vector<PendingAction> pending;
    for (size_t k = 0; k < c.regcontrols.size(); ++k) {
      PendingAction a;
      if (sample_regcontrol(*pf, k, &a)) pending.push_back(a);
    }
    for (size_t k = 0; k < c.capcontrols.size(); ++k) {
      PendingAction a;
      if (sample_capcontrol(*pf, k, &a)) pending.push_back(a);
    }
    if (pending.empty()) return summary;
    if (round >= max_rounds) {
      summary.controls_settled = false;
      return summary;
    }
    double soonest = std::numeric_limits<double>::infinity();
    for (const PendingAction& a : pending) soonest = std::min(soonest, a.delay_s);
    for (const PendingAction& a : pending) {
      if (a.delay_s != soonest) continue;
      summary.actions.push_back(a.kind == PendingAction::Kind::kTap ? apply_tap(pf, a)
                                                                    : apply_capacitor(pf, a));
    }
  }
}

}  // namespace gridrl::powerflow
