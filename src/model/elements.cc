#include "model/elements.h"

#include <cmath>
#include <set>

#include "common/error.h"
#include "common/strings.h"
#include "model/circuit.h"

namespace gridrl::model {

BusConnection parse_bus_connection(const std::string& text, const SourceLocation& where,
                                   const std::string& what) {
  BusConnection out;
  const std::string t = to_lower(trim(text));
  const size_t dot = t.find('.');
  out.bus = t.substr(0, dot);
  if (out.bus.empty()) throw Error(where, "empty bus name in " + what + " ('" + text + "')");
  if (dot == std::string::npos) return out;
  for (const std::string& part : split(t.substr(dot + 1), ".")) {
    double v = 0;
    // Range first: casting a huge double to int is undefined behaviour (found by fuzzing).
    if (!parse_double_strict(part, &v) || v < 0 || v > 1000 || v != std::floor(v)) {
      throw Error(where,
                  "bad node '" + part + "' in " + what + " '" + text + "' (nodes are 0..1000)");
    }
    out.nodes.push_back(static_cast<int>(v));
  }
  return out;
}

namespace {

// Every length unit OpenDSS accepts: the names it is written with (the first is the one error
// messages list) and its length in metres. kNone counts as 1: "the same unit as the impedance
// data".
struct LengthUnitInfo {
  LengthUnit unit;
  double meters;
  const char* names;
};
constexpr LengthUnitInfo kLengthUnits[] = {
    {LengthUnit::kNone, 1.0, "none"},
    {LengthUnit::kMile, 1609.344, "mi mile miles"},
    {LengthUnit::kKft, 304.8, "kft"},
    {LengthUnit::kKm, 1000.0, "km"},
    {LengthUnit::kMeter, 1.0, "m meter meters"},
    {LengthUnit::kFoot, 0.3048, "ft feet foot"},
    {LengthUnit::kInch, 0.0254, "in inch inches"},
    {LengthUnit::kCm, 0.01, "cm"},
    {LengthUnit::kMm, 0.001, "mm"},
};

}  // namespace

LengthUnit parse_length_unit(const std::string& text, const SourceLocation& where) {
  const std::string u = to_lower(trim(text));
  if (u.empty()) return LengthUnit::kNone;
  std::string known;
  for (const LengthUnitInfo& info : kLengthUnits) {
    const std::vector<std::string> names = split(info.names, " ");
    for (const std::string& name : names) {
      if (u == name) return info.unit;
    }
    known += (known.empty() ? "" : ", ") + names.front();
  }
  throw Error(where, "unknown length unit '" + text + "' (use " + known + ")");
}

void load_kw_kvar(const Load& load, double* kw, double* kvar) {
  auto kvar_from_pf = [](double p_kw, double pf) {
    const double q = p_kw * std::sqrt(1.0 / (pf * pf) - 1.0);
    return pf < 0 ? -q : q;
  };
  switch (load.spec) {
    case Load::Spec::kKwPf:
      *kw = load.kw;
      *kvar = kvar_from_pf(load.kw, load.pf);
      break;
    case Load::Spec::kKwKvar:
      *kw = load.kw;
      *kvar = load.kvar;
      break;
    case Load::Spec::kKvaPf:
      *kw = load.kva * std::fabs(load.pf);
      *kvar = kvar_from_pf(*kw, load.pf);
      break;
  }
}

void end_load_edit(Load& load) {
  double kw = 0, kvar = 0;
  load_kw_kvar(load, &kw, &kvar);
  load.kw = kw;
  load.kvar = kvar;
  if (load.spec == Load::Spec::kKvaPf) return;  // kVA and pf already define it
  const double kva = std::hypot(kw, kvar);
  load.kva = kva;
  if (load.spec != Load::Spec::kKwKvar) return;
  // OpenDSS leaves pf as it was for a zero load; with kW = 0 it would set pf = 0, which no
  // later kW edit could use (an infinite kvar), so pf is kept then too.
  if (kva <= 0 || kw == 0) return;
  // OpenDSS: pf = kW/kVA times sign(kW kvar), i.e. |pf| with the sign of kvar (of kW when
  // kvar is 0). A later kW-only edit gives kvar = kW tan(acos pf), negated for pf < 0.
  load.pf = kw / kva;
  if (kvar != 0) load.pf *= (kw < 0) == (kvar < 0) ? 1.0 : -1.0;
}

double meters_per_unit(LengthUnit unit) {
  for (const LengthUnitInfo& info : kLengthUnits) {
    if (info.unit == unit) return info.meters;
  }
  return 1.0;
}

namespace {

// Bus-level union-find: enough to tell islands apart (node-level detail does not matter here).
class BusGroups {
 public:
  int id(const std::string& bus) {
    auto it = ids_.find(bus);
    if (it != ids_.end()) return it->second;
    parent_.push_back(static_cast<int>(parent_.size()));
    return ids_[bus] = parent_.back();
  }
  int root(int k) {
    while (parent_[static_cast<size_t>(k)] != k) {
      k = parent_[static_cast<size_t>(k)] =
          parent_[static_cast<size_t>(parent_[static_cast<size_t>(k)])];
    }
    return k;
  }
  void join(const std::string& a, const std::string& b) {
    const int ra = root(id(a)), rb = root(id(b));
    if (ra != rb) parent_[static_cast<size_t>(ra)] = rb;
  }

 private:
  std::map<std::string, int> ids_;
  std::vector<int> parent_;
};

template <class T>
void join_two_terminal(const ElementList<T>& list, BusGroups* groups) {
  for (const T& e : list.items()) {
    if (e.enabled && e.bus2_given && !e.bus1.bus.empty() && !e.bus2.bus.empty()) {
      groups->join(e.bus1.bus, e.bus2.bus);
    }
  }
}

template <class T>
std::optional<IsolatedBus> first_unreached(const ElementList<T>& list, const char* cls,
                                           const std::set<int>& energized, BusGroups* groups) {
  for (const T& e : list.items()) {
    if (!e.enabled || e.bus1.bus.empty()) continue;
    if (energized.count(groups->root(groups->id(e.bus1.bus))) == 0) {
      return IsolatedBus{e.bus1.bus, std::string(cls) + "." + e.name, e.defined_at};
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<IsolatedBus> find_isolated_bus(const Circuit& circuit) {
  BusGroups groups;
  join_two_terminal(circuit.lines, &groups);
  join_two_terminal(circuit.capacitors, &groups);
  join_two_terminal(circuit.reactors, &groups);
  join_two_terminal(circuit.vsources, &groups);
  for (const Transformer& t : circuit.transformers.items()) {
    if (!t.enabled) continue;
    for (const Winding& w : t.windings) {
      if (!w.bus.bus.empty() && !t.windings[0].bus.bus.empty()) {
        groups.join(t.windings[0].bus.bus, w.bus.bus);
      }
    }
  }
  std::set<int> energized;
  for (const Vsource& v : circuit.vsources.items()) {
    if (v.enabled && !v.bus1.bus.empty()) energized.insert(groups.root(groups.id(v.bus1.bus)));
  }
  if (energized.empty()) return std::nullopt;  // "no source" is reported elsewhere
  if (auto b = first_unreached(circuit.loads, "load", energized, &groups)) return b;
  return first_unreached(circuit.pvsystems, "pvsystem", energized, &groups);
}

}  // namespace gridrl::model

namespace gridrl::model {

double load_growth_factor(const Circuit& circuit, const Load& load) {
  const int year = circuit.settings.year;
  if (year == 0) return 1.0;
  if (load.growth.empty()) return std::pow(circuit.settings.default_growth_rate, year - 1);
  const GrowthShape* shape = circuit.growthshapes.find(load.growth);
  if (shape == nullptr) {
    throw Error(load.defined_at,
                "Load." + load.name + ": GrowthShape '" + load.growth + "' does not exist");
  }
  return growth_multiplier(*shape, year);
}

double load_nominal_factor(const Circuit& circuit, const Load& load) {
  const double growth = load_growth_factor(circuit, load);
  if (load.status == Load::Status::kFixed) return growth;
  if (load.status == Load::Status::kExempt && circuit.settings.mode != SolveMode::kYearly) {
    return growth;
  }
  return circuit.settings.load_mult * growth;
}

}  // namespace gridrl::model
