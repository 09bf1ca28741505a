#include "env/hourly_controls.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>

#include "common/log.h"
#include "powerflow/controls.h"

namespace gridrl::env {
namespace {

template <class List>
void add_index(const List& list, const std::string& name, std::vector<size_t>* out) {
  const auto* element = list.find(name);
  if (element == nullptr) return;  // the control's own check reports it when it samples
  const size_t index = static_cast<size_t>(element - list.items().data());
  if (std::find(out->begin(), out->end(), index) == out->end()) out->push_back(index);
}

}  // namespace

void log_state_sharing(const HourlyControls& h) {
  std::map<std::pair<std::vector<double>, std::vector<int>>, int> count;
  for (const ControlState& s : h.states) ++count[{s.taps, s.capacitor_steps}];
  double share2 = 0;
  int most = 0;
  for (const auto& [state, c] : count) {
    const double f = static_cast<double>(c) / static_cast<double>(h.states.size());
    share2 += f * f;
    most = std::max(most, c);
  }
  char line[200];
  std::snprintf(line, sizeof line,
                "hourly controls: %zu rows, %zu distinct states (the most common in %d rows); two "
                "random rows share their state with probability %.3f",
                h.states.size(), count.size(), most, share2);
  log::info(line);
}

ControlledElements controlled_elements(const model::Circuit& circuit) {
  ControlledElements c;
  for (const model::RegControl& rc : circuit.regcontrols.items()) {
    add_index(circuit.transformers, rc.transformer, &c.transformers);
  }
  for (const model::CapControl& cc : circuit.capcontrols.items()) {
    add_index(circuit.capacitors, cc.capacitor, &c.capacitors);
  }
  return c;
}

ControlState capture_control_state(const model::Circuit& circuit, const ControlledElements& c) {
  ControlState s;
  for (size_t k : c.transformers) {
    for (const model::Winding& w : circuit.transformers.items()[k].windings) {
      s.taps.push_back(w.tap);
    }
  }
  for (size_t k : c.capacitors) {
    const std::vector<int>& steps = circuit.capacitors.items()[k].states;
    s.capacitor_steps.insert(s.capacitor_steps.end(), steps.begin(), steps.end());
  }
  return s;
}

void apply_control_state(const ControlState& s, const ControlledElements& c,
                         model::Circuit* circuit, powerflow::PowerFlow* pf) {
  size_t next = 0;
  for (size_t k : c.transformers) {
    bool changed = false;
    for (model::Winding& w : circuit->transformers.items()[k].windings) {
      const double tap = s.taps.at(next++);
      changed = changed || w.tap != tap;
      w.tap = tap;
    }
    if (changed) pf->refresh_primitive(model::ElementClass::kTransformer, k);
  }
  next = 0;
  for (size_t k : c.capacitors) {
    bool changed = false;
    for (int& step : circuit->capacitors.items()[k].states) {
      const int state = s.capacitor_steps.at(next++);
      changed = changed || step != state;
      step = state;
    }
    if (changed) pf->refresh_primitive(model::ElementClass::kCapacitor, k);
  }
}

HourlyControls settle_hours_in_order(powerflow::PowerFlow* pf, model::Circuit* circuit,
                                     const ControlledElements& controlled, int hours,
                                     const std::function<void(int)>& set_hour_loads,
                                     const powerflow::SolveOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const long long factorizations_before = pf->factorizations();
  const long long columns_before = pf->factored_columns();
  HourlyControls out;
  out.states.reserve(static_cast<size_t>(hours));
  out.failed.assign(static_cast<size_t>(hours), 0);
  for (int h = 0; h < hours; ++h) {
    const ControlState before = capture_control_state(*circuit, controlled);
    set_hour_loads(h);
    const powerflow::ControlSummary c = powerflow::solve_with_controls(pf, options);
    if (!c.last.converged()) {
      out.failed[static_cast<size_t>(h)] = 1;
      ++out.failures;
      apply_control_state(before, controlled, circuit, pf);
      pf->reinitialize();
    }
    out.states.push_back(capture_control_state(*circuit, controlled));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const long long factorizations = pf->factorizations() - factorizations_before;
  const double columns_per_factorization =
      factorizations > 0 ? static_cast<double>(pf->factored_columns() - columns_before) /
                               static_cast<double>(factorizations)
                         : 0.0;
  char columns[96];
  std::snprintf(columns, sizeof columns, " (%.0f of %d pivot columns computed in each)",
                columns_per_factorization, pf->network().num_nodes());
  log::info("regulator pass: " + std::to_string(hours) + " rows in " + std::to_string(seconds) +
            " s, " + std::to_string(factorizations) + " factorizations of Y" + columns + ", " +
            std::to_string(out.failures) + " failed");
  return out;
}

}  // namespace gridrl::env
