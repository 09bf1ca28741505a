#include "env/agents.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "common/strings.h"

namespace gridrl::env {
namespace {

using cplx = std::complex<double>;
const cplx kA = std::polar(1.0, 2.0 * 3.14159265358979323846 / 3.0);  // 120 degree operator

cplx node_v(const powerflow::PowerFlow& pf, int node) {
  return node >= 0 ? pf.voltages()[static_cast<size_t>(node)] : cplx(0, 0);
}

std::vector<size_t> loads_of_group(const AgentChoice& choice, const std::vector<size_t>& eligible,
                                   const model::Circuit& circuit, const data::LoadData& data) {
  std::vector<size_t> picked;
  for (size_t k : eligible) {
    if (data.find(circuit.loads.items()[k].name)->group == choice.group) picked.push_back(k);
  }
  if (picked.empty()) {
    throw Error("--agents " + text_of(choice) + ": no load with data in feeder '" + choice.group +
                "' (the load index's `feeder` column)");
  }
  return picked;
}

std::vector<size_t> evenly_spread(const AgentChoice& choice, const std::vector<size_t>& eligible) {
  const size_t m = eligible.size();
  if (choice.count < 1 || static_cast<size_t>(choice.count) > m) {
    throw Error("--agents " + text_of(choice) + ": need a whole number from 1 to " +
                std::to_string(m) + " (loads with data)");
  }
  const size_t n = static_cast<size_t>(choice.count);
  std::vector<size_t> picked;
  for (size_t i = 0; i < n; ++i) picked.push_back(eligible[i * m / n]);
  return picked;
}

std::vector<size_t> named_loads(const AgentChoice& choice, const std::vector<size_t>& eligible,
                                const model::Circuit& circuit) {
  std::vector<size_t> picked;
  for (const std::string& name : choice.names) {
    const model::Load* l = circuit.loads.find(name);
    if (l == nullptr) throw Error("--agents: no Load named '" + name + "' in the feeder");
    const size_t k = circuit.loads.position(name);
    if (std::find(eligible.begin(), eligible.end(), k) == eligible.end()) {
      throw Error("--agents: Load '" + name +
                  "' has no load data or zero load all year, so it "
                  "gets no inverter");
    }
    if (std::find(picked.begin(), picked.end(), k) != picked.end()) {
      throw Error("--agents: Load '" + name + "' listed twice");
    }
    picked.push_back(k);
  }
  return picked;
}

}  // namespace

std::vector<size_t> select_agent_loads(const AgentChoice& choice, const model::Circuit& circuit,
                                       const data::LoadData& data) {
  std::vector<size_t> eligible;
  for (size_t k = 0; k < circuit.loads.size(); ++k) {
    const model::Load& l = circuit.loads.items()[k];
    const data::LoadSeries* s = data.find(l.name);
    if (l.enabled && s != nullptr && s->peak_p_kw() > 0) eligible.push_back(k);
  }
  if (eligible.empty()) throw Error("no load has data with a non-zero peak: no agent possible");
  switch (choice.kind) {
    case AgentChoice::Kind::kAll:
      return eligible;
    case AgentChoice::Kind::kGroup:
      return loads_of_group(choice, eligible, circuit, data);
    case AgentChoice::Kind::kCount:
      return evenly_spread(choice, eligible);
    case AgentChoice::Kind::kNames:
      return named_loads(choice, eligible, circuit);
  }
  return eligible;
}

void setup_measure(const powerflow::PowerFlow& pf, Agent* agent) {
  const model::Load& load =
      const_cast<powerflow::PowerFlow&>(pf).circuit().loads.items()[agent->load_index];
  const std::vector<int> nodes =
      pf.network().element_nodes(model::ElementClass::kLoad, agent->load_index);
  agent->phases = std::min(load.phases, 3);
  for (int i = 0; i < agent->phases; ++i)
    agent->nodes[static_cast<size_t>(i)] = nodes[static_cast<size_t>(i)];
  const bool delta = load.conn == model::Connection::kDelta;
  agent->reference = (!delta && static_cast<int>(nodes.size()) > load.phases)
                         ? nodes[static_cast<size_t>(load.phases)]
                         : -1;
  const int first = agent->nodes[0];
  const double vbase_ln = first >= 0 ? pf.node_vbase_v(first) : 0.0;
  if (!(vbase_ln > 0)) {
    throw Error("Load." + load.name +
                ": its bus has no voltage base (the script needs Set "
                "VoltageBases and CalcVoltageBases)");
  }
  agent->vbase_v = vbase_ln;
  // A single-phase load across two live conductors: delta, or wye whose "neutral" end sits on
  // another phase or leg (bus1=x.1.2 phases=1 conn=wye, OpenDSS's usual 240 V load), which is
  // the same element. A true neutral carries a small fraction of the phase voltage.
  const bool across_two =
      agent->phases == 1 && nodes.size() >= 2 && nodes[1] >= 0 &&
      (delta || std::abs(node_v(pf, nodes[1])) > 0.5 * std::abs(node_v(pf, first)));
  if (agent->phases == 3) {
    agent->measure = VoltageMeasure::kPositiveSequence;
  } else if (across_two) {
    agent->nodes[1] = nodes[1];
    agent->reference = -1;
    agent->phases = 2;  // both nodes are measured
    const double angle = std::fabs(std::arg(node_v(pf, nodes[0]) / node_v(pf, nodes[1])));
    // Legs of a split-phase secondary are 180 degrees apart; two phases of a 3-phase system 120.
    if (angle > 150.0 * 3.14159265358979323846 / 180.0) {
      agent->measure = VoltageMeasure::kMeanPhase;
    } else {
      agent->measure = VoltageMeasure::kLineToLine;
      agent->vbase_v = vbase_ln * std::sqrt(3.0);
    }
  } else {
    agent->measure = VoltageMeasure::kMeanPhase;
  }
}

double measure_voltage_pu(const powerflow::PowerFlow& pf, const Agent& a) {
  const cplx ref = node_v(pf, a.reference);
  switch (a.measure) {
    case VoltageMeasure::kPositiveSequence: {
      const cplx va = node_v(pf, a.nodes[0]) - ref;
      const cplx vb = node_v(pf, a.nodes[1]) - ref;
      const cplx vc = node_v(pf, a.nodes[2]) - ref;
      return std::abs(va + kA * vb + kA * kA * vc) / 3.0 / a.vbase_v;
    }
    case VoltageMeasure::kLineToLine:
      return std::abs(node_v(pf, a.nodes[0]) - node_v(pf, a.nodes[1])) / a.vbase_v;
    case VoltageMeasure::kMeanPhase: {
      double sum = 0;
      for (int i = 0; i < a.phases; ++i)
        sum += std::abs(node_v(pf, a.nodes[static_cast<size_t>(i)]) - ref);
      return sum / a.phases / a.vbase_v;
    }
  }
  return 0.0;
}

namespace {

// Adds the gradient of |sum_k c_k V_k| / vbase (nodes k, kGround skipped) to g: with
// u = conj(z) / |z|, d|z| = Re(u c dV), so d/dRe V = Re(u c) and d/dIm V = -Im(u c).
void add_magnitude_gradient(const powerflow::PowerFlow& pf, const int* nodes, const cplx* c,
                            int count, double vbase_v, double weight, double* g) {
  cplx z(0, 0);
  for (int k = 0; k < count; ++k) z += c[k] * node_v(pf, nodes[k]);
  const double mag = std::abs(z);
  if (mag == 0) return;
  const cplx u = std::conj(z) / mag;
  for (int k = 0; k < count; ++k) {
    if (nodes[k] < 0) continue;
    const cplx uc = u * c[k] * (weight / vbase_v);
    g[2 * nodes[k]] += uc.real();
    g[2 * nodes[k] + 1] -= uc.imag();
  }
}

}  // namespace

void add_measure_gradient(const powerflow::PowerFlow& pf, const Agent& a, double* g) {
  switch (a.measure) {
    case VoltageMeasure::kPositiveSequence: {
      const int nodes[4] = {a.nodes[0], a.nodes[1], a.nodes[2], a.reference};
      const cplx c[4] = {1.0 / 3.0, kA / 3.0, kA * kA / 3.0, -(1.0 + kA + kA * kA) / 3.0};
      add_magnitude_gradient(pf, nodes, c, 4, a.vbase_v, 1.0, g);
      return;
    }
    case VoltageMeasure::kLineToLine: {
      const int nodes[2] = {a.nodes[0], a.nodes[1]};
      const cplx c[2] = {1.0, -1.0};
      add_magnitude_gradient(pf, nodes, c, 2, a.vbase_v, 1.0, g);
      return;
    }
    case VoltageMeasure::kMeanPhase:
      for (int i = 0; i < a.phases; ++i) {
        const int nodes[2] = {a.nodes[static_cast<size_t>(i)], a.reference};
        const cplx c[2] = {1.0, -1.0};
        add_magnitude_gradient(pf, nodes, c, 2, a.vbase_v, 1.0 / a.phases, g);
      }
      return;
  }
}

}  // namespace gridrl::env
