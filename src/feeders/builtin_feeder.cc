#include "feeders/builtin_feeder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "common/error.h"

namespace gridrl::feeders {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFtPerMile = 5280.0;
constexpr int kHoursPerDay = 24;
constexpr int kFixedBuses = 3;  // sourcebus, subbus (substation LV) and n000 (regulator output)

// ---------------------------------------------------------------------------------------------
// Random numbers
// ---------------------------------------------------------------------------------------------

// splitmix64 finaliser. Topology and every load profile get their own engine seeded through
// this, so changing e.g. profile_days never changes the network, and load i's profile does not
// depend on how many numbers earlier loads consumed.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Thin wrapper over std::mt19937_64 (whose output sequence the standard fixes). The <random>
// distributions are implementation-defined, so uniforms and normals are derived by hand here to
// keep feeders identical across standard libraries.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  // Top 53 bits -> [0, 1) with full double resolution.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Inclusive range; the modulo bias is < 1e-17 for the tiny spans used here.
  int uniform_int(int lo, int hi) {
    const std::uint64_t span = static_cast<std::uint64_t>(hi - lo) + 1;
    return lo + static_cast<int>(engine_() % span);
  }

  bool chance(double probability) { return uniform() < probability; }

  // Irwin-Hall approximation of N(0,1): only additions, hence bit-identical everywhere (no libm).
  double normal() {
    double sum = 0.0;
    for (int i = 0; i < 12; ++i) sum += uniform();
    return sum - 6.0;
  }

 private:
  std::mt19937_64 engine_;
};

// ---------------------------------------------------------------------------------------------
// Text helpers
// ---------------------------------------------------------------------------------------------

// Fixed-point with trailing zeros removed ("1.250" -> "1.25", "3.000" -> "3"). snprintf with %f
// is exactly rounded in glibc and other mainstream C libraries, so the text is portable.
std::string num(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  std::string text = buffer;
  if (text.find('.') != std::string::npos) {
    while (text.back() == '0') text.pop_back();
    if (text.back() == '.') text.pop_back();
  }
  if (text == "-0") text = "0";
  return text;
}

std::string numbered(const char* prefix, int index) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%s%03d", prefix, index);
  return buffer;
}

// ".1.2.3"-style node suffix for a list of 1-based phases.
std::string node_suffix(const std::vector<int>& phases) {
  std::string suffix;
  for (int phase : phases) suffix += "." + std::to_string(phase);
  return suffix;
}

double round_to(double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(value * scale) / scale;
}

// ---------------------------------------------------------------------------------------------
// Feeder model (built first, then written out as text)
// ---------------------------------------------------------------------------------------------

enum class LoadKind { kSplitPhase240, kLeg120, kThreePhaseWye, kThreePhaseDelta };

struct LoadSpec {
  LoadKind kind = LoadKind::kSplitPhase240;
  int leg = 1;          // secondary leg (1 or 2) for kLeg120 loads
  double raw_kw = 0.0;  // drawn size before scaling the feeder to peak_load_kw
  double p_kw = 0.0;    // peak kW written to the script
  double pf = 0.95;     // lagging power factor
  int model = 1;        // OpenDSS load model: 1 const PQ, 2 const Z, 5 const |I|
  bool commercial = false;
};

struct PrimaryNode {
  std::string name;
  double x_ft = 0.0;
  double y_ft = 0.0;
  int lateral = -1;  // index into FeederModel::laterals, -1 for the trunk
};

struct Segment {
  int from_node = 0;
  int to_node = 0;
  double length_ft = 0.0;
  int lateral = -1;  // -1 for trunk segments
};

struct Lateral {
  int attach_node = 0;
  int side = 1;  // +1: drawn above the trunk, -1: below
  int nphases = 1;
  bool long_run = false;    // long, thin lateral: where PV over-voltage will show first
  std::vector<int> nodes;   // indices into FeederModel::nodes, from the trunk outwards
  std::vector<int> phases;  // 1-based, ascending
};

struct ServiceTransformer {
  int node = 0;
  int slot = 0;  // rank among the transformers on the same primary node (plot offset only)
  bool three_phase = false;
  int phase = 1;  // primary phase of a single-phase unit
  double kva = 25.0;
  std::vector<LoadSpec> loads;
};

struct FeederModel {
  std::vector<PrimaryNode> nodes;  // nodes[0] is n000, the regulator output
  std::vector<Segment> segments;
  std::vector<Lateral> laterals;
  std::vector<ServiceTransformer> transformers;
  int trunk_nodes = 0;  // the trunk is nodes[0..trunk_nodes]
  int capacitor_node = 0;
  double capacitor_kvar = 450.0;
};

struct SizePlan {
  int trunk_nodes = 0;
  int lateral_nodes = 0;
  int transformers = 0;  // each adds exactly one secondary bus
};

// Splits the bus budget: ~58% secondary buses (one per service transformer), the rest primary
// nodes of which ~1/3 form the trunk. Bus count = kFixedBuses + trunk + lateral + transformers,
// i.e. exactly target_buses.
SizePlan plan_sizes(int target_buses) {
  const int rest = target_buses - kFixedBuses;
  SizePlan plan;
  plan.transformers = static_cast<int>(std::lround(0.58 * rest));
  const int primary = rest - plan.transformers;
  plan.trunk_nodes = std::max(8, static_cast<int>(std::lround(0.32 * primary)));
  plan.lateral_nodes = primary - plan.trunk_nodes;
  return plan;
}

// ---------------------------------------------------------------------------------------------
// Topology
// ---------------------------------------------------------------------------------------------

// Trunk segments vary +-30% around the mean and are rescaled so the total is the requested
// length (the trunk length sets the feeder's voltage drop, so it should not be random).
void build_trunk(const BuiltinFeederOptions& options, int trunk_nodes, Rng& rng,
                 FeederModel& model) {
  std::vector<double> weights(trunk_nodes);
  double weight_sum = 0.0;
  for (double& weight : weights) {
    weight = rng.uniform(0.7, 1.3);
    weight_sum += weight;
  }
  const double trunk_length_ft = options.trunk_length_mi * kFtPerMile;
  model.trunk_nodes = trunk_nodes;
  model.nodes.push_back({numbered("n", 0), 0.0, 0.0, -1});
  double x_ft = 0.0;
  for (int i = 1; i <= trunk_nodes; ++i) {
    const double length_ft = std::round(trunk_length_ft * weights[i - 1] / weight_sum);
    x_ft += length_ft;
    model.nodes.push_back({numbered("n", i), x_ft, 0.0, -1});
    model.segments.push_back({i - 1, i, length_ft, -1});
  }
}

// Picks a trunk node in [first, last] with a free side so that laterals do not overlap in the
// plot; falls back to any node if all sides are taken.
std::pair<int, int> choose_attach(int first, int last, std::vector<std::array<bool, 2>>& used,
                                  Rng& rng) {
  for (int attempt = 0; attempt < 40; ++attempt) {
    const int node = rng.uniform_int(first, last);
    const int side_index = rng.uniform_int(0, 1);
    for (int k = 0; k < 2; ++k) {
      const int s = (side_index + k) % 2;
      if (!used[node][s]) {
        used[node][s] = true;
        return {node, s == 0 ? 1 : -1};
      }
    }
  }
  return {rng.uniform_int(first, last), 1};
}

// Laterals are straight chains perpendicular to the trunk. The first one is forced to be a long
// single-phase run near the end of the trunk (the classic PV over-voltage location) and the
// second one two-phase, so every feeder has both.
void build_laterals(int lateral_nodes, Rng& rng, FeederModel& model) {
  const int trunk = model.trunk_nodes;
  std::vector<std::array<bool, 2>> side_used(trunk + 1, {false, false});
  int remaining = lateral_nodes;
  while (remaining > 0) {
    const int index = static_cast<int>(model.laterals.size());
    const bool first = index == 0;
    const int size = std::min(remaining, first ? rng.uniform_int(5, 8) : rng.uniform_int(2, 7));
    Lateral lateral;
    lateral.nphases = first ? 1 : (index == 1 ? 2 : (rng.chance(0.35) ? 2 : 1));
    const int first_attach = first ? std::max(1, (3 * trunk) / 4) : 1;
    const auto [attach, side] = choose_attach(first_attach, trunk, side_used, rng);
    lateral.attach_node = attach;
    lateral.side = side;
    lateral.long_run = first || (attach > trunk / 2 && size >= 4 && rng.chance(0.3));
    double y_ft = 0.0;
    int previous = attach;
    for (int k = 0; k < size; ++k) {
      const double length_kft = lateral.long_run ? rng.uniform(1.2, 2.2) : rng.uniform(0.35, 1.0);
      const double length_ft = std::round(length_kft * 1000.0);
      y_ft += length_ft;
      const int node = static_cast<int>(model.nodes.size());
      model.nodes.push_back({numbered("n", node), model.nodes[attach].x_ft, side * y_ft, index});
      model.segments.push_back({previous, node, length_ft, index});
      lateral.nodes.push_back(node);
      previous = node;
    }
    model.laterals.push_back(lateral);
    remaining -= size;
  }
}

// Residential loads on a centre-tapped unit: mostly 240 V (both hot legs), some 120 V on one leg.
LoadSpec draw_residential_load(Rng& rng, int& next_leg) {
  LoadSpec load;
  load.commercial = false;
  load.pf = rng.uniform(0.92, 0.98);
  if (rng.chance(0.75)) {
    load.kind = LoadKind::kSplitPhase240;
    load.raw_kw = rng.uniform(6.0, 26.0);
  } else {
    load.kind = LoadKind::kLeg120;
    load.leg = next_leg;  // alternate legs to keep the secondary balanced
    next_leg = 3 - next_leg;
    load.raw_kw = rng.uniform(2.0, 6.0);
  }
  return load;
}

LoadSpec draw_commercial_load(Rng& rng) {
  LoadSpec load;
  load.commercial = true;
  load.pf = rng.uniform(0.90, 0.95);
  load.kind = rng.chance(0.3) ? LoadKind::kThreePhaseDelta : LoadKind::kThreePhaseWye;
  load.raw_kw = rng.uniform(20.0, 55.0);
  return load;
}

ServiceTransformer draw_transformer(int node, bool three_phase, Rng& rng) {
  ServiceTransformer transformer;
  transformer.node = node;
  transformer.three_phase = three_phase;
  if (three_phase) {
    const int count = rng.chance(0.6) ? 1 : 2;
    for (int i = 0; i < count; ++i) transformer.loads.push_back(draw_commercial_load(rng));
  } else {
    const double u = rng.uniform();
    const int count = u < 0.4 ? 1 : (u < 0.8 ? 2 : 3);
    int next_leg = rng.uniform_int(1, 2);
    for (int i = 0; i < count; ++i) {
      transformer.loads.push_back(draw_residential_load(rng, next_leg));
    }
  }
  return transformer;
}

// Every lateral node gets one single-phase unit (so no lateral is dead-ended without load),
// ~12% of units are three-phase on the trunk, the rest are spread over all primary nodes.
void place_transformers(int count, Rng& rng, FeederModel& model) {
  const int total_nodes = static_cast<int>(model.nodes.size());
  const int trunk = model.trunk_nodes;
  const int three_phase_count = std::max(2, static_cast<int>(std::lround(0.12 * count)));
  std::vector<ServiceTransformer> units;
  for (int node = trunk + 1; node < total_nodes && static_cast<int>(units.size()) < count; ++node) {
    units.push_back(draw_transformer(node, false, rng));
  }
  for (int i = 0; i < three_phase_count && static_cast<int>(units.size()) < count; ++i) {
    units.push_back(draw_transformer(rng.uniform_int(1, trunk), true, rng));
  }
  while (static_cast<int>(units.size()) < count) {
    units.push_back(draw_transformer(rng.uniform_int(1, total_nodes - 1), false, rng));
  }
  // Number units along the feeder (by primary node) so t_001.. read in geographic order.
  std::stable_sort(
      units.begin(), units.end(),
      [](const ServiceTransformer& a, const ServiceTransformer& b) { return a.node < b.node; });
  std::vector<int> slots(total_nodes, 0);
  for (ServiceTransformer& unit : units) unit.slot = slots[unit.node]++;
  model.transformers = std::move(units);
}

double kw_of(const ServiceTransformer& transformer) {
  double sum = 0.0;
  for (const LoadSpec& load : transformer.loads) sum += load.p_kw;
  return sum;
}

int least_loaded_phase(const std::array<double, 3>& phase_kw, const std::vector<int>& allowed) {
  int best = allowed.front();
  for (int phase : allowed) {
    if (phase_kw[phase - 1] < phase_kw[best - 1]) best = phase;
  }
  return best;
}

// Greedy phase balancing, as a utility planner would do: three-phase load first, then laterals
// from the heaviest down onto the lightest phase(s), then single-phase units on the trunk.
void assign_phases(FeederModel& model) {
  std::array<double, 3> phase_kw = {0.0, 0.0, 0.0};
  std::vector<double> lateral_kw(model.laterals.size(), 0.0);
  for (const ServiceTransformer& unit : model.transformers) {
    const int lateral = model.nodes[unit.node].lateral;
    if (unit.three_phase) {
      for (double& kw : phase_kw) kw += kw_of(unit) / 3.0;
    } else if (lateral >= 0) {
      lateral_kw[lateral] += kw_of(unit);
    }
  }
  std::vector<int> order(model.laterals.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return lateral_kw[a] > lateral_kw[b]; });
  const std::vector<int> all_phases = {1, 2, 3};
  for (int index : order) {
    Lateral& lateral = model.laterals[index];
    if (lateral.nphases == 1) {
      lateral.phases = {least_loaded_phase(phase_kw, all_phases)};
    } else {
      const int heaviest = static_cast<int>(std::max_element(phase_kw.begin(), phase_kw.end()) -
                                            phase_kw.begin() + 1);
      for (int phase : all_phases) {
        if (phase != heaviest) lateral.phases.push_back(phase);
      }
    }
    for (ServiceTransformer& unit : model.transformers) {
      if (model.nodes[unit.node].lateral != index) continue;
      unit.phase = least_loaded_phase(phase_kw, lateral.phases);
      phase_kw[unit.phase - 1] += kw_of(unit);
    }
  }
  for (ServiceTransformer& unit : model.transformers) {
    if (unit.three_phase || model.nodes[unit.node].lateral >= 0) continue;
    unit.phase = least_loaded_phase(phase_kw, all_phases);
    phase_kw[unit.phase - 1] += kw_of(unit);
  }
}

std::vector<LoadSpec*> all_loads(FeederModel& model) {
  std::vector<LoadSpec*> loads;
  for (ServiceTransformer& unit : model.transformers) {
    for (LoadSpec& load : unit.loads) loads.push_back(&load);
  }
  return loads;
}

// Peak kW a lateral may carry: ~28 A on a single-phase #2 ACSR lateral, ~22 A per phase on a
// two-phase 1/0 one, and 60% of that on the long runs, which (like real rural laterals) are
// lightly loaded; heavier and a multi-mile lateral drops below 0.95 pu at peak.
double lateral_limit_kw(const Lateral& lateral) {
  const double limit_kw = lateral.nphases == 1 ? 200.0 : 320.0;
  return lateral.long_run ? 0.6 * limit_kw : limit_kw;
}

// A 120 V load is a single circuit on one half-winding, so it stays small.
double clamp_load_kw(const LoadSpec& load, double p_kw) {
  const double max_kw = load.kind == LoadKind::kLeg120 ? 10.0 : 60.0;
  return std::clamp(p_kw, 2.0, max_kw);
}

// Scales the drawn sizes so the feeder peak is peak_load_kw, with each load kept within 2..60 kW
// (2..10 kW at 120 V) and each lateral within lateral_limit_kw. Clamps and limits change the
// sum, so the global factor and per-lateral reductions are refined by fixed-point iteration;
// if the trunk cannot absorb the rest, the total ends up below peak_load_kw.
void scale_loads(double peak_load_kw, FeederModel& model) {
  std::vector<double> lateral_factor(model.laterals.size(), 1.0);
  const auto factor_of = [&](const ServiceTransformer& unit) {
    const int lateral = model.nodes[unit.node].lateral;
    return lateral < 0 ? 1.0 : lateral_factor[lateral];
  };
  double global_factor = 1.0;
  for (int iteration = 0; iteration < 60; ++iteration) {
    double sum_kw = 0.0;
    std::vector<double> lateral_kw(model.laterals.size(), 0.0);
    for (const ServiceTransformer& unit : model.transformers) {
      for (const LoadSpec& load : unit.loads) {
        const double p_kw = clamp_load_kw(load, load.raw_kw * global_factor * factor_of(unit));
        sum_kw += p_kw;
        const int lateral = model.nodes[unit.node].lateral;
        if (lateral >= 0) lateral_kw[lateral] += p_kw;
      }
    }
    global_factor *= peak_load_kw / sum_kw;
    for (std::size_t i = 0; i < model.laterals.size(); ++i) {
      const double limit_kw = lateral_limit_kw(model.laterals[i]);
      if (lateral_kw[i] > limit_kw) lateral_factor[i] *= limit_kw / lateral_kw[i];
    }
  }
  for (ServiceTransformer& unit : model.transformers) {
    for (LoadSpec& load : unit.loads) {
      // Rounded to the script's 3 decimals so profiles peak at exactly the scripted kW.
      load.p_kw = round_to(clamp_load_kw(load, load.raw_kw * global_factor * factor_of(unit)), 3);
      load.pf = round_to(load.pf, 3);
    }
  }
}

// Mostly constant-power loads, with a few constant-impedance (model=2) and constant-current
// (model=5) ones; at least one of each so downstream code always exercises all three.
void assign_load_models(Rng& rng, FeederModel& model) {
  std::vector<LoadSpec*> loads = all_loads(model);
  for (LoadSpec* load : loads) {
    const double u = rng.uniform();
    load->model = u < 0.08 ? 2 : (u < 0.15 ? 5 : 1);
  }
  const auto has_model = [&](int wanted) {
    return std::any_of(loads.begin(), loads.end(),
                       [&](const LoadSpec* load) { return load->model == wanted; });
  };
  if (!has_model(2)) loads[loads.size() / 3]->model = 2;
  if (!has_model(5)) loads[(2 * loads.size()) / 3]->model = 5;
}

// Guarantees at least one three-phase delta load (one of the required element kinds).
void ensure_delta_load(FeederModel& model) {
  LoadSpec* first_three_phase = nullptr;
  for (LoadSpec* load : all_loads(model)) {
    if (load->kind == LoadKind::kThreePhaseDelta) return;
    if (load->kind == LoadKind::kThreePhaseWye && first_three_phase == nullptr) {
      first_three_phase = load;
    }
  }
  if (first_three_phase != nullptr) first_three_phase->kind = LoadKind::kThreePhaseDelta;
}

// Smallest standard size loaded to at most 90% at peak: keeps the secondary drop ~2% so the
// service voltage stays above 0.95 pu at the end of long laterals.
double standard_kva(double peak_kva, bool three_phase) {
  const double needed_kva = peak_kva / 0.9;
  static constexpr std::array<double, 9> kSinglePhase = {10, 15, 25, 37.5, 50, 75, 100, 167, 250};
  static constexpr std::array<double, 8> kThreePhase = {45, 75, 112.5, 150, 225, 300, 500, 750};
  if (three_phase) {
    for (double kva : kThreePhase) {
      if (kva >= needed_kva) return kva;
    }
    return kThreePhase.back();
  }
  for (double kva : kSinglePhase) {
    if (kva >= needed_kva) return kva;
  }
  return kSinglePhase.back();
}

void size_transformers(FeederModel& model) {
  for (ServiceTransformer& unit : model.transformers) {
    // A centre-tapped unit's kVA is split between its two 120 V half-windings, so size it for
    // twice the heavier leg; 240 V loads load both legs equally.
    std::array<double, 2> leg_kva = {0.0, 0.0};
    for (const LoadSpec& load : unit.loads) {
      const double kva = load.p_kw / load.pf;
      if (load.kind == LoadKind::kLeg120) {
        leg_kva[load.leg - 1] += kva;
      } else {
        leg_kva[0] += kva / 2.0;
        leg_kva[1] += kva / 2.0;
      }
    }
    unit.kva = standard_kva(2.0 * std::max(leg_kva[0], leg_kva[1]), unit.three_phase);
  }
}

// One switched-size bank about 60% down the trunk, where it best flattens the voltage profile.
void place_capacitor(Rng& rng, FeederModel& model) {
  model.capacitor_node = std::max(1, static_cast<int>(std::lround(0.6 * model.trunk_nodes)));
  static constexpr std::array<double, 3> kSizesKvar = {300.0, 450.0, 600.0};
  model.capacitor_kvar = kSizesKvar[rng.uniform_int(0, 2)];
}

FeederModel build_model(const BuiltinFeederOptions& options) {
  Rng rng(derive_seed(options.seed, 0));
  const SizePlan plan = plan_sizes(options.target_buses);
  FeederModel model;
  build_trunk(options, plan.trunk_nodes, rng, model);
  build_laterals(plan.lateral_nodes, rng, model);
  place_transformers(plan.transformers, rng, model);
  ensure_delta_load(model);
  scale_loads(options.peak_load_kw, model);
  assign_phases(model);
  assign_load_models(rng, model);
  size_transformers(model);
  place_capacitor(rng, model);
  return model;
}

// ---------------------------------------------------------------------------------------------
// OpenDSS text
// ---------------------------------------------------------------------------------------------

// Source: ~1200 MVA three-phase short-circuit level at 69 kV (|Z1| ~ 3.9 ohm), X/R ~ 7.
// Substation: 10 MVA 69 kV delta / 12.47 kV grounded wye, 7% reactance, 0.5% total resistance.
void write_source_and_substation(std::string& out) {
  out += "Clear\n";
  out +=
      "New Circuit.builtin basekv=69 pu=1.0 phases=3 bus1=sourcebus R1=0.52 X1=3.85 R0=1.2 "
      "X0=9.5\n";
  out +=
      "New Transformer.sub phases=3 windings=2 buses=[sourcebus subbus] conns=[delta wye] "
      "kvs=[69 12.47] kvas=[10000 10000] %rs=[0.25 0.25] XHL=7\n";
}

// Three single-phase 32-step (+-10%) regulators, one per phase, each watching its own phase
// through a 7200:120 PT. wdg= syntax so that the tap limits clearly belong to winding 2, the
// winding the RegControl moves.
void write_regulators(double vreg_v, std::string& out) {
  const char* const suffixes[3] = {"a", "b", "c"};
  for (int phase = 1; phase <= 3; ++phase) {
    const std::string name = std::string("reg1") + suffixes[phase - 1];
    const std::string p = "." + std::to_string(phase);
    out += "New Transformer." + name + " phases=1 bank=reg1 windings=2 XHL=0.01 wdg=1 bus=subbus" +
           p + " conn=wye kv=7.2 kva=3333 %r=0.005 wdg=2 bus=n000" + p +
           " conn=wye kv=7.2 kva=3333 %r=0.005 NumTaps=32 MaxTap=1.1 MinTap=0.9\n";
  }
  for (int phase = 1; phase <= 3; ++phase) {
    const std::string name = std::string("reg1") + suffixes[phase - 1];
    out += "New RegControl." + name + " transformer=" + name + " winding=2 vreg=" + num(vreg_v, 2) +
           " band=2 ptratio=60\n";
  }
}

// Phase impedances of overhead lines with a multigrounded neutral already Kron-reduced, ohm/mi
// and nF/mi. Trunk: 336,400 26/7 ACSR on a 4-wire crossarm (Kersting's example; positive
// sequence 0.306 + j0.627 ohm/mi). Two-phase: 1/0 ACSR. Single-phase: #2 ACSR, higher
// resistance, which is why long single-phase laterals see the largest PV voltage rise.
void write_linecodes(std::string& out) {
  out +=
      "New LineCode.lc_3ph_336acsr nphases=3 units=mi "
      "rmatrix=[0.4576 | 0.1560 0.4666 | 0.1535 0.1580 0.4615] "
      "xmatrix=[1.0780 | 0.5017 1.0482 | 0.3849 0.4236 1.0651] "
      "cmatrix=[15.04 | -4.87 15.86 | -1.87 -3.10 14.30]\n";
  out +=
      "New LineCode.lc_2ph_10acsr nphases=2 units=mi rmatrix=[1.3294 | 0.2066 1.3238] "
      "xmatrix=[1.3471 | 0.4591 1.3569] cmatrix=[12.49 | -2.39 12.38]\n";
  out +=
      "New LineCode.lc_1ph_2acsr nphases=1 units=mi rmatrix=[1.7880] xmatrix=[1.4032] "
      "cmatrix=[11.60]\n";
}

void write_lines(const FeederModel& model, std::string& out) {
  int index = 0;
  for (const Segment& segment : model.segments) {
    ++index;
    const std::string name = numbered("l_", index);
    const std::string& from = model.nodes[segment.from_node].name;
    const std::string& to = model.nodes[segment.to_node].name;
    if (segment.lateral < 0) {
      // Trunk lengths in feet, lateral lengths in kft: both unit spellings get exercised.
      out += "New Line." + name + " phases=3 bus1=" + from + ".1.2.3 bus2=" + to +
             ".1.2.3 linecode=lc_3ph_336acsr length=" + num(segment.length_ft, 0) + " units=ft\n";
      continue;
    }
    const Lateral& lateral = model.laterals[segment.lateral];
    const std::string suffix = node_suffix(lateral.phases);
    const char* code = lateral.nphases == 1 ? "lc_1ph_2acsr" : "lc_2ph_10acsr";
    out += "New Line." + name + " phases=" + std::to_string(lateral.nphases) + " bus1=" + from +
           suffix + " bus2=" + to + suffix + " linecode=" + code +
           " length=" + num(segment.length_ft / 1000.0, 3) + " units=kft\n";
  }
}

void write_capacitor(const FeederModel& model, std::string& out) {
  out += "New Capacitor.cap_001 bus1=" + model.nodes[model.capacitor_node].name +
         ".1.2.3 phases=3 kvar=" + num(model.capacitor_kvar, 1) + " kv=12.47\n";
}

// Impedances scale mildly with size like typical distribution transformer nameplates.
void write_service_transformer(const FeederModel& model, const ServiceTransformer& unit, int index,
                               std::string& out) {
  const std::string name = numbered("t_", index);
  const std::string secondary = numbered("s", index);
  const std::string& primary = model.nodes[unit.node].name;
  const std::string kva = num(unit.kva, 1);
  if (unit.three_phase) {
    const double r_pct = unit.kva <= 150.0 ? 0.6 : 0.5;
    const double x_pct = unit.kva <= 150.0 ? 3.0 : 4.5;
    out += "New Transformer." + name + " phases=3 windings=2 buses=[" + primary + ".1.2.3 " +
           secondary + ".1.2.3] conns=[delta wye] kvs=[12.47 0.208] kvas=[" + kva + " " + kva +
           "] %rs=[" + num(r_pct, 2) + " " + num(r_pct, 2) + "] XHL=" + num(x_pct, 2) + "\n";
    return;
  }
  // Centre-tapped: HV winding phase-to-neutral, two 120 V half windings in series around the
  // grounded centre tap; half-winding resistance is twice the HV's (standard OpenDSS model).
  const double r_pct = unit.kva <= 25.0 ? 0.6 : (unit.kva <= 50.0 ? 0.5 : 0.4);
  const std::string phase = std::to_string(unit.phase);
  out += "New Transformer." + name + " phases=1 windings=3 buses=[" + primary + "." + phase + " " +
         secondary + ".1.0 " + secondary + ".0.2] conns=[wye wye wye] kvs=[7.2 0.12 0.12] " +
         "kvas=[" + kva + " " + kva + " " + kva + "] %rs=[" + num(r_pct, 2) + " " +
         num(2 * r_pct, 2) + " " + num(2 * r_pct, 2) + "] XHL=2.04 XHT=2.04 XLT=1.36\n";
}

std::string load_connection(const LoadSpec& load, const std::string& secondary) {
  switch (load.kind) {
    case LoadKind::kSplitPhase240:
      return "phases=1 bus1=" + secondary + ".1.2 conn=delta kV=0.24";
    case LoadKind::kLeg120:
      return "phases=1 bus1=" + secondary + "." + std::to_string(load.leg) + " conn=wye kV=0.12";
    case LoadKind::kThreePhaseWye:
      return "phases=3 bus1=" + secondary + ".1.2.3 conn=wye kV=0.208";
    case LoadKind::kThreePhaseDelta:
      return "phases=3 bus1=" + secondary + ".1.2.3 conn=delta kV=0.208";
  }
  return "";
}

// Reactive power from a power factor: kvar = kW * tan(acos(pf)) = kW * sqrt(1 - pf^2) / pf.
// sqrt is correctly rounded by IEEE 754, so this is portable where tan/acos might not be.
double kvar_from_pf(double p_kw, double pf) { return p_kw * std::sqrt(1.0 - pf * pf) / pf; }

std::string load_name(int index) { return numbered("load_", index); }

void write_service(const FeederModel& model, std::string& out) {
  int load_index = 0;
  int unit_index = 0;
  std::string loads_text;
  for (const ServiceTransformer& unit : model.transformers) {
    ++unit_index;
    write_service_transformer(model, unit, unit_index, out);
    const std::string secondary = numbered("s", unit_index);
    for (const LoadSpec& load : unit.loads) {
      ++load_index;
      loads_text += "New Load." + load_name(load_index) + " " + load_connection(load, secondary) +
                    " kW=" + num(load.p_kw, 3) +
                    " kvar=" + num(kvar_from_pf(load.p_kw, load.pf), 3) +
                    " model=" + std::to_string(load.model) + "\n";
    }
  }
  out += loads_text;
}

// CalcVoltageBases picks the listed LL base nearest each bus's no-load voltage: the 120 V legs
// of split-phase secondaries (120 V to neutral) land on 0.208 kV LL = 0.120 kV LN, the same
// base as 208Y/120 V secondaries, so both read as 1.0 pu at 120 V.
void write_solution(std::string& out) {
  out += "Set VoltageBases=[69, 12.47, 0.208]\n";
  out += "CalcVoltageBases\n";
  out += "Solve\n";
}

std::string write_script(const BuiltinFeederOptions& options, const FeederModel& model) {
  std::string out;
  write_source_and_substation(out);
  write_regulators(options.regulator_vreg_v, out);
  write_linecodes(out);
  write_lines(model, out);
  write_capacitor(model, out);
  write_service(model, out);
  write_solution(out);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Coordinates
// ---------------------------------------------------------------------------------------------

void append_coord(const std::string& bus, double x_ft, double y_ft, std::string& out) {
  out += bus + "," + num(x_ft, 1) + "," + num(y_ft, 1) + "\n";
}

// Secondary buses sit a short, fixed distance off their primary node, away from the line they
// hang on (sideways for laterals, above/below for the trunk), staggered by slot.
std::string write_coords(const FeederModel& model) {
  std::string out = "bus,x,y\n";
  append_coord("sourcebus", -800.0, 0.0, out);
  append_coord("subbus", -400.0, 0.0, out);
  for (const PrimaryNode& node : model.nodes) append_coord(node.name, node.x_ft, node.y_ft, out);
  int index = 0;
  for (const ServiceTransformer& unit : model.transformers) {
    ++index;
    const PrimaryNode& node = model.nodes[unit.node];
    const double sign = unit.slot % 2 == 0 ? 1.0 : -1.0;
    const double stagger_ft = 60.0 * (unit.slot / 2);
    double x_ft = node.x_ft;
    double y_ft = node.y_ft;
    if (node.lateral < 0) {
      x_ft += 100.0 + stagger_ft;
      y_ft += sign * 150.0;
    } else {
      x_ft += sign * 150.0;
      y_ft += stagger_ft;
    }
    append_coord(numbered("s", index), x_ft, y_ft, out);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Load profiles
// ---------------------------------------------------------------------------------------------

struct ShapeParams {
  bool commercial = false;
  double base = 0.3;          // overnight level (fraction of the daily components)
  double morning_hour = 7.0;  // residential morning peak centre
  double morning_amp = 0.3;
  double evening_hour = 19.0;  // residential evening peak centre
  double evening_amp = 0.6;
  double open_hour = 8.0;      // commercial plateau start
  double close_hour = 18.0;    // commercial plateau end
  double weekend_level = 0.3;  // commercial weekend plateau relative to weekdays
  double seasonal_amp = 0.2;   // fractional swing, peak in mid-July (cooling)
  double noise_sigma = 0.08;   // std-dev of the log-normal hourly noise
  double noise_memory = 0.6;   // AR(1) coefficient: noise persists for a few hours
};

ShapeParams draw_shape(bool commercial, Rng& rng) {
  ShapeParams shape;
  shape.commercial = commercial;
  if (commercial) {
    shape.base = rng.uniform(0.22, 0.35);
    shape.open_hour = rng.uniform(6.5, 8.5);
    shape.close_hour = rng.uniform(17.0, 19.5);
    shape.weekend_level = rng.uniform(0.1, 0.45);
    shape.seasonal_amp = rng.uniform(0.08, 0.2);
    shape.noise_sigma = rng.uniform(0.04, 0.08);
  } else {
    shape.base = rng.uniform(0.25, 0.4);
    shape.morning_hour = rng.uniform(6.5, 8.0);
    shape.morning_amp = rng.uniform(0.25, 0.45);
    shape.evening_hour = rng.uniform(18.0, 20.0);
    shape.evening_amp = rng.uniform(0.5, 0.8);
    shape.seasonal_amp = rng.uniform(0.15, 0.3);
    shape.noise_sigma = rng.uniform(0.06, 0.12);
  }
  return shape;
}

// Gaussian bump on the 24 h circle, so an evening peak near midnight wraps correctly.
double bump(double hour, double centre_hour, double width_h) {
  double distance_h = std::fmod(hour - centre_hour + 36.0, 24.0) - 12.0;
  const double z = distance_h / width_h;
  return std::exp(-0.5 * z * z);
}

double logistic(double x) { return 1.0 / (1.0 + std::exp(-x)); }

double residential_factor(const ShapeParams& shape, double hour, bool weekend) {
  const double late_start_h = weekend ? 1.5 : 0.0;  // weekends: later, broader mornings
  const double midday = weekend ? 0.18 * bump(hour, 13.0, 2.5) : 0.0;
  return shape.base + shape.morning_amp * bump(hour, shape.morning_hour + late_start_h, 1.3) +
         shape.evening_amp * bump(hour, shape.evening_hour, 2.0) + midday;
}

double commercial_factor(const ShapeParams& shape, double hour, bool weekend) {
  const double open =
      logistic((hour - shape.open_hour) / 0.6) * logistic((shape.close_hour - hour) / 0.8);
  const double level = weekend ? shape.weekend_level : 1.0;
  return shape.base + (1.0 - shape.base) * level * open;
}

double seasonal_factor(const ShapeParams& shape, int day_of_year) {
  constexpr double kPeakDay = 195.0;  // ~15 July
  return 1.0 + shape.seasonal_amp * std::cos(2.0 * kPi * (day_of_year - kPeakDay) / 365.0);
}

// Hour-by-hour shape times AR(1) log-normal noise, normalised so the maximum is the load's kW.
BuiltinLoadProfile make_profile(const LoadSpec& load, const std::string& name, int days,
                                std::uint64_t seed) {
  Rng rng(seed);
  const ShapeParams shape = draw_shape(load.commercial, rng);
  const int hours = days * kHoursPerDay;
  BuiltinLoadProfile profile;
  profile.load_name = name;
  profile.p_kw.resize(hours);
  const double innovation = std::sqrt(1.0 - shape.noise_memory * shape.noise_memory);
  double log_noise = shape.noise_sigma * rng.normal();
  double max_value = 0.0;
  for (int h = 0; h < hours; ++h) {
    const int day = h / kHoursPerDay;
    const bool weekend = day % 7 >= 5;             // day 0 is a Monday
    const double hour = (h % kHoursPerDay) + 0.5;  // sample mid-hour
    const double daily = shape.commercial ? commercial_factor(shape, hour, weekend)
                                          : residential_factor(shape, hour, weekend);
    log_noise = shape.noise_memory * log_noise + innovation * shape.noise_sigma * rng.normal();
    const double value = daily * seasonal_factor(shape, day % 365) * std::exp(log_noise);
    profile.p_kw[h] = value;
    max_value = std::max(max_value, value);
  }
  profile.q_kvar.resize(hours);
  for (int h = 0; h < hours; ++h) {
    profile.p_kw[h] *= load.p_kw / max_value;
    profile.q_kvar[h] = kvar_from_pf(profile.p_kw[h], load.pf);
  }
  return profile;
}

std::vector<BuiltinLoadProfile> make_profiles(const BuiltinFeederOptions& options,
                                              const FeederModel& model) {
  std::vector<BuiltinLoadProfile> profiles;
  int index = 0;
  for (const ServiceTransformer& unit : model.transformers) {
    for (const LoadSpec& load : unit.loads) {
      ++index;
      // Stream 0 is the topology; stream i is load i's profile.
      profiles.push_back(
          make_profile(load, load_name(index), options.profile_days,
                       derive_seed(options.seed, static_cast<std::uint64_t>(index))));
    }
  }
  return profiles;
}

void validate(const BuiltinFeederOptions& options) {
  if (options.target_buses < 100 || options.target_buses > 300) {
    throw Error("BuiltinFeederOptions.target_buses must be in 100..300");
  }
  if (options.profile_days < 1) {
    throw Error("BuiltinFeederOptions.profile_days must be >= 1");
  }
  if (!(options.peak_load_kw > 0.0) || !(options.trunk_length_mi > 0.0)) {
    throw Error("BuiltinFeederOptions.peak_load_kw and trunk_length_mi must be positive");
  }
}

}  // namespace

BuiltinFeeder make_builtin_feeder(const BuiltinFeederOptions& options) {
  validate(options);
  const FeederModel model = build_model(options);
  BuiltinFeeder feeder;
  feeder.dss_script = write_script(options, model);
  feeder.profiles = make_profiles(options, model);
  feeder.bus_coords_csv = write_coords(model);
  return feeder;
}

}  // namespace gridrl::feeders
