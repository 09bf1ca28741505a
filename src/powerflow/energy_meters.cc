#include "powerflow/energy_meters.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "common/error.h"
#include "powerflow/primitives.h"

namespace gridrl::powerflow {
namespace {

using model::ElementClass;

// OpenDSS's EMRegister numbers, 0-based.
enum Reg : int {
  kKWh = 0,
  kKvarh,
  kMaxKW,
  kMaxKVA,
  kZoneKWh,
  kZoneKvarh,
  kZoneMaxKW,
  kZoneMaxKVA,
  kOverloadNormal,
  kOverloadEmerg,
  kLoadEEN,
  kLoadUE,
  kZoneLossesKWh,
  kZoneLossesKvarh,
  kLossesMaxKW,
  kLossesMaxKvar,
  kLoadLossesKWh,
  kLoadLossesKvarh,
  kNoLoadLossesKWh,
  kNoLoadLossesKvarh,
  kMaxLoadLosses,
  kMaxNoLoadLosses,
  kLineLosses,
  kTransformerLosses,
  kLineModeLosses,
  kZeroModeLosses,
  kThreePhaseLosses,
  kOnePhaseLosses,
  kGenKWh,
  kGenKvarh,
  kGenMaxKW,
  kGenMaxKVA,
  kVBaseStart  // then 5 groups of kMeterVoltageBases
};

const char* const kFixedNames[kVBaseStart] = {
    "kWh",
    "kvarh",
    "Max kW",
    "Max kVA",
    "Zone kWh",
    "Zone kvarh",
    "Zone Max kW",
    "Zone Max kVA",
    "Overload kWh Normal",
    "Overload kWh Emerg",
    "Load EEN",
    "Load UE",
    "Zone Losses kWh",
    "Zone Losses kvarh",
    "Zone Max kW Losses",
    "Zone Max kvar Losses",
    "Load Losses kWh",
    "Load Losses kvarh",
    "No Load Losses kWh",
    "No Load Losses kvarh",
    "Max kW Load Losses",
    "Max kW No Load Losses",
    "Line Losses",
    "Transformer Losses",
    "Line Mode Line Losses",
    "Zero Mode Line Losses",
    "3-phase Line Losses",
    "1- and 2-phase Line Losses",
    "Gen kWh",
    "Gen kvarh",
    "Gen Max kW",
    "Gen Max kVA",
};

// Registers that keep the largest value sampled (OpenDSS starts them at -1e50).
const int kDragHands[] = {kMaxKW,         kMaxKVA,          kZoneMaxKW,   kZoneMaxKVA,
                          kMaxLoadLosses, kMaxNoLoadLosses, kLossesMaxKW, kLossesMaxKvar,
                          kGenMaxKW,      kGenMaxKVA};

constexpr double kSqrt3 = 1.7320508075688772;

// Pascal's Format('%.3g'): C's, with the exponent written as Pascal writes it ("1.2E3").
std::string three_digits(double x) {
  char cell[32];
  std::snprintf(cell, sizeof cell, "%.3g", x);
  std::string s = cell;
  const size_t e = s.find('e');
  if (e == std::string::npos) return s;
  std::string exp = s.substr(e + 1);
  const bool negative = exp[0] == '-';
  exp = exp.substr(1);
  while (exp.size() > 1 && exp[0] == '0') exp.erase(0, 1);
  return s.substr(0, e) + "E" + (negative ? "-" : "") + exp;
}

// TEnergyMeterObj.AssignVoltBaseRegisterNames: "<kV LL> kV ..." per base, "AuxN" for the rest.
std::vector<std::string> names_of_registers(const MeterZone& zone) {
  std::vector<std::string> names(kFixedNames, kFixedNames + kVBaseStart);
  names.resize(kMeterRegisters);
  const char* const kinds[5] = {" kV Losses", " kV Line Loss", " kV Load Loss", " kV No Load Loss",
                                " kV Load Energy"};
  int aux = 1;
  for (int i = 0; i < kMeterVoltageBases; ++i) {
    const bool used = static_cast<size_t>(i) < zone.vbases_kv_ln.size();
    for (int g = 0; g < 5; ++g) {
      names[static_cast<size_t>(kVBaseStart + g * kMeterVoltageBases + i)] =
          used ? three_digits(zone.vbases_kv_ln[static_cast<size_t>(i)] * kSqrt3) + kinds[g]
               : "Aux" + std::to_string(aux++);
    }
  }
  return names;
}

// The voltages and currents of a zone branch's conductors (terminal-major) at the solution.
struct Flow {
  std::vector<cplx> v, i;
  int per_terminal = 0;
  cplx power(int terminal) const {  // into the terminal (1-based), W + j var
    cplx s(0, 0);
    const size_t base = static_cast<size_t>((terminal - 1) * per_terminal);
    for (size_t k = base; k < base + static_cast<size_t>(per_terminal); ++k) {
      s += v[k] * std::conj(i[k]);
    }
    return s;
  }
  cplx losses() const {  // into all conductors
    cplx s(0, 0);
    for (size_t k = 0; k < v.size(); ++k) s += v[k] * std::conj(i[k]);
    return s;
  }
  double max_phase_current_terminal_1(int phases) const {
    double m = 0;
    for (size_t k = 0; k < static_cast<size_t>(phases) && k < i.size(); ++k) {
      m = std::max(m, std::abs(i[k]));
    }
    return m;
  }
};

Flow flow_of(const PowerFlow& pf, ElementClass cls, size_t index) {
  const Network& net = pf.network();
  const Primitive& prim = net.primitives()[static_cast<size_t>(net.primitive_of(cls, index))];
  Flow f;
  f.per_terminal = prim.conductors_per_terminal;
  f.i = pf.terminal_currents(cls, index);
  f.v.reserve(prim.nodes.size());
  for (int node : prim.nodes) {
    f.v.push_back(node == kGround ? cplx(0, 0) : pf.voltages()[static_cast<size_t>(node)]);
  }
  return f;
}

// A branch's phases and ratings (amps): Line normamps/emergamps; a transformer's normhkva and
// emerghkva per phase over winding 1's voltage to neutral (TTransfObj.RecalcElementData).
struct Rating {
  int phases = 3;
  double norm_amps = 0, emerg_amps = 0;
};

Rating rating_of(const model::Circuit& c, const ZoneBranch& b) {
  Rating r;
  if (b.cls == ElementClass::kLine) {
    const model::Line& l = c.lines.items()[b.index];
    r.phases = l.nphases;
    r.norm_amps = l.normamps;
    r.emerg_amps = l.emergamps;
    return r;
  }
  const model::Transformer& t = c.transformers.items()[b.index];
  r.phases = t.phases;
  const double kva = t.windings[0].kva;
  const double norm_kva = t.norm_hkva < 0 ? 1.1 * kva : t.norm_hkva;
  const double emerg_kva = t.emerg_hkva < 0 ? 1.5 * kva : t.emerg_hkva;
  const double vbase_kv = winding_vbase_v(t, 0) * 0.001;
  double vfactor = vbase_kv;
  if (t.windings[0].conn == model::Connection::kDelta) {
    if (t.phases == 2 || t.phases == 3) {
      vfactor = vbase_kv / kSqrt3;
    } else if (t.phases > 3) {
      vfactor = vbase_kv * 0.5 / std::sin(3.14159265358979323846 / t.phases);
    }
  }
  r.norm_amps = norm_kva / t.phases / vfactor;
  r.emerg_amps = emerg_kva / t.phases / vfactor;
  return r;
}

// TPDElement.ExcesskVANorm/Emerg: the share of the power at the zone's terminal above the
// rating, by the largest phase current of terminal 1; `factor` gets the overload (0: none).
double excess_kw(const Flow& f, int terminal, int phases, double amps, double* factor) {
  *factor = 0;
  if (amps == 0) return 0;
  const double over = f.max_phase_current_terminal_1(phases) / amps - 1.0;
  if (!(over > 0)) return 0;
  *factor = over;
  return std::fabs((f.power(terminal) * 0.001 * (1.0 - 1.0 / (over + 1.0))).real());
}

// Line::GetSeqLosses: positive, negative and zero sequence power into both terminals of a
// 3-phase line (W + j var, times 3).
void sequence_losses(const Flow& f, cplx* line_modes, cplx* zero_mode) {
  const cplx a = std::polar(1.0, 2.0 * 3.14159265358979323846 / 3.0);
  const cplx a2 = a * a;
  cplx pos(0, 0), neg(0, 0), zero(0, 0);
  for (int t = 0; t < 2; ++t) {
    const size_t k = static_cast<size_t>(t * f.per_terminal);
    const cplx va = f.v[k], vb = f.v[k + 1], vc = f.v[k + 2];
    const cplx ia = f.i[k], ib = f.i[k + 1], ic = f.i[k + 2];
    const cplx v0 = (va + vb + vc) / 3.0, v1 = (va + a * vb + a2 * vc) / 3.0,
               v2 = (va + a2 * vb + a * vc) / 3.0;
    const cplx i0 = (ia + ib + ic) / 3.0, i1 = (ia + a * ib + a2 * ic) / 3.0,
               i2 = (ia + a2 * ib + a * ic) / 3.0;
    pos += v1 * std::conj(i1);
    neg += v2 * std::conj(i2);
    zero += v0 * std::conj(i0);
  }
  *line_modes = 3.0 * (pos + neg);
  *zero_mode = 3.0 * zero;
}

// A transformer's no-load losses: the power into its magnetizing branch (W + j var).
cplx noload_losses(const model::Transformer& t, const Flow& f) {
  const CMatrix y = transformer_noload_yprim(t);
  cplx s(0, 0);
  for (Eigen::Index r = 0; r < y.rows(); ++r) {
    cplx i(0, 0);
    for (Eigen::Index c = 0; c < y.cols(); ++c) i += y(r, c) * f.v[static_cast<size_t>(c)];
    s += f.v[static_cast<size_t>(r)] * std::conj(i);
  }
  return s;
}

// Per load of a zone: the overload factors the zone gave it this sample (TLoadObj.EEN_Factor,
// UE_Factor), which its voltage may then raise.
struct LoadFactors {
  double een = 0, ue = 0;
};

// TLoadObj.ExceedsNormal and Unserved: the load's lowest branch voltage (per unit of its
// base, at most 1) below the normal (emergency) minimum sets the factor in proportion.
void voltage_factors(const PowerFlow& pf, const model::SolutionSettings& s, const model::Load& load,
                     int injection, bool* exceeds_normal, bool* unserved, LoadFactors* f) {
  const Injection& inj = pf.injection(injection);
  double vmin = inj.vbase_v;
  for (int b = 0; b < inj.branches; ++b) {
    const int from = inj.from[static_cast<size_t>(b)], to = inj.to[static_cast<size_t>(b)];
    const cplx vb = (from >= 0 ? pf.voltages()[static_cast<size_t>(from)] : cplx(0, 0)) -
                    (to >= 0 ? pf.voltages()[static_cast<size_t>(to)] : cplx(0, 0));
    vmin = std::min(vmin, std::abs(vb));
  }
  const double vpu = vmin / inj.vbase_v;
  const double norm = load.vmin_normal != 0 ? load.vmin_normal : s.norm_vmin_pu;
  const double emerg = load.vmin_emerg != 0 ? load.vmin_emerg : s.emerg_vmin_pu;
  *exceeds_normal = f->een > 0;
  if (!*exceeds_normal && vpu < norm) {
    f->een = (norm - vpu) / (norm - emerg);
    *exceeds_normal = true;
  }
  *unserved = f->ue > 0;
  if (!*unserved && vpu < emerg) {
    f->ue = (emerg - vpu) / (norm - emerg);
    *unserved = true;
  }
}

}  // namespace

EnergyMeterRecorder::EnergyMeterRecorder(const PowerFlow& pf)
    : circuit_(const_cast<PowerFlow&>(pf).circuit()) {
  resets_seen_ = circuit_.meter_resets;
  for (MeterZone& zone : trace_meter_zones(circuit_, pf.network())) {
    Meter m;
    const model::EnergyMeter& em = circuit_.energymeters.items()[zone.meter];
    m.name = em.name;
    m.clears_seen = em.clears;
    m.names = names_of_registers(zone);
    m.zone = std::move(zone);
    reset(&m);
    meters_.push_back(std::move(m));
  }
  // OpenDSS's header comes from the first meter, enabled or not (a disabled one never traced
  // its zone: its voltage-base names are empty).
  if (circuit_.energymeters.size() > 0) {
    if (!meters_.empty() && meters_[0].zone.meter == 0) {
      first_meter_names_ = meters_[0].names;
    } else {
      first_meter_names_.assign(kFixedNames, kFixedNames + kVBaseStart);
      first_meter_names_.resize(kMeterRegisters);
    }
  }
}

void EnergyMeterRecorder::reset(Meter* m) const {
  m->registers.fill(0.0);
  m->derivatives.fill(0.0);
  for (int r : kDragHands) m->registers[static_cast<size_t>(r)] = -1.0e50;
  m->first_sample = true;
}

void EnergyMeterRecorder::carry_over(const EnergyMeterRecorder& old) {
  for (Meter& m : meters_) {
    for (const Meter& o : old.meters_) {
      if (o.name != m.name) continue;
      m.registers = o.registers;
      m.derivatives = o.derivatives;
      m.first_sample = o.first_sample;
      m.clears_seen = o.clears_seen;
    }
  }
  resets_seen_ = old.resets_seen_;
  samples_ = old.samples_;
}

void EnergyMeterRecorder::apply_resets(const model::Circuit& circuit) {
  const bool all = circuit.meter_resets != resets_seen_;
  resets_seen_ = circuit.meter_resets;
  for (Meter& m : meters_) {
    const int clears = circuit.energymeters.items()[m.zone.meter].clears;
    if (all || clears != m.clears_seen) reset(&m);
    m.clears_seen = clears;
  }
}

void EnergyMeterRecorder::sample(const PowerFlow& pf, double interval_h) {
  for (Meter& m : meters_) sample_one(pf, interval_h, &m);
  ++samples_;
}

void EnergyMeterRecorder::sample_one(const PowerFlow& pf, double h, Meter* m) const {
  const model::Circuit& c = circuit_;
  const model::EnergyMeter& em = c.energymeters.items()[m->zone.meter];
  MeterRegisters& reg = m->registers;
  // TEnergyMeterObj.Integrate: Euler, or the trapezoid from the last sample's value (none at
  // the first sample after a reset); the value is kept either way.
  const auto integrate = [&](int r, double value) {
    const size_t k = static_cast<size_t>(r);
    if (c.settings.trapezoidal) {
      if (!m->first_sample) reg[k] += 0.5 * h * (value + m->derivatives[k]);
    } else {
      reg[k] += h * value;
    }
    m->derivatives[k] = value;
  };
  const auto drag = [&](int r, double value) {
    const size_t k = static_cast<size_t>(r);
    if (value > reg[k]) {
      reg[k] = value;
      m->derivatives[k] = value;
    }
  };
  const std::vector<ZoneBranch>& branches = m->zone.branches;
  std::vector<Flow> flows;
  flows.reserve(branches.size());
  for (const ZoneBranch& b : branches) flows.push_back(flow_of(pf, b.cls, b.index));

  const cplx s_local = flows[0].power(em.terminal) * 0.001;
  double s_local_kva = std::abs(s_local);
  integrate(kKWh, s_local.real());
  integrate(kKvarh, s_local.imag());
  drag(kMaxKW, s_local.real());
  drag(kMaxKVA, s_local_kva);

  // Overloads: each branch's excess at the terminal the zone enters it through; loads below
  // an overloaded branch take its (or an upstream branch's larger) overload factor.
  double max_excess_normal = 0, max_excess_emerg = 0;
  std::vector<LoadFactors> factors(c.loads.size());
  if (em.local_only) {
    double f = 0;
    const Rating r = rating_of(c, branches[0]);
    max_excess_normal = excess_kw(flows[0], em.terminal, r.phases, r.norm_amps, &f);
    max_excess_emerg = excess_kw(flows[0], em.terminal, r.phases, r.emerg_amps, &f);
  } else {
    std::vector<double> over_normal(branches.size()), over_emerg(branches.size());
    for (size_t k = 0; k < branches.size(); ++k) {
      const ZoneBranch& b = branches[k];
      const Rating r = rating_of(c, b);
      const double een =
          excess_kw(flows[k], b.from_terminal, r.phases, r.norm_amps, &over_normal[k]);
      const double ue =
          excess_kw(flows[k], b.from_terminal, r.phases, r.emerg_amps, &over_emerg[k]);
      if (em.radial) {
        max_excess_emerg = std::max(max_excess_emerg, ue);
        max_excess_normal = std::max(max_excess_normal, een);
      } else {
        max_excess_emerg += ue;
        max_excess_normal += een;
      }
      if (b.parent >= 0) {
        const size_t p = static_cast<size_t>(b.parent);
        over_normal[k] = std::max(over_normal[k], over_normal[p]);
        over_emerg[k] = std::max(over_emerg[k], over_emerg[p]);
      }
      const bool mark = em.radial && !em.voltage_ue_only;
      for (size_t load : b.loads) {
        factors[load].een = mark && over_normal[k] > 0 ? over_normal[k] : 0;
        factors[load].ue = mark && over_emerg[k] > 0 ? over_emerg[k] : 0;
      }
    }
  }

  // Loads and losses over the zone.
  cplx losses(0, 0), load_losses(0, 0), noload(0, 0), line_losses(0, 0), xfmr_losses(0, 0),
      line_modes(0, 0), zero_mode(0, 0), three_phase(0, 0), one_phase(0, 0);
  std::array<double, kMeterVoltageBases> vb_total{}, vb_line{}, vb_load{}, vb_noload{}, vb_energy{};
  double zone_kw = 0, zone_kvar = 0, load_een = 0, load_ue = 0;
  for (size_t k = 0; k < branches.size(); ++k) {
    const ZoneBranch& b = branches[k];
    const size_t vb = static_cast<size_t>(b.vbase - 1);
    if (!em.local_only) {
      for (size_t load : b.loads) {
        const int inj = pf.load_injection(load);
        if (inj < 0) continue;
        const cplx s = pf.injection_power_kva(inj);
        zone_kw += s.real();
        zone_kvar += s.imag();
        bool exceeds = false, unserved = false;
        voltage_factors(pf, c.settings, c.loads.items()[load], inj, &exceeds, &unserved,
                        &factors[load]);
        if (em.excess) {
          load_een += exceeds ? s.real() * factors[load].een : 0.0;
          load_ue += unserved ? s.real() * factors[load].ue : 0.0;
        } else {
          load_een += exceeds ? s.real() : 0.0;
          load_ue += unserved ? s.real() : 0.0;
        }
        if (em.vbase_losses && b.vbase > 0) vb_energy[vb] += s.real();
      }
    }
    if (!em.losses) continue;
    const cplx total = flows[k].losses() * 0.001;
    cplx nl(0, 0);
    if (b.cls == ElementClass::kTransformer) {
      nl = noload_losses(c.transformers.items()[b.index], flows[k]) * 0.001;
    }
    const cplx ll = total - nl;
    losses += total;
    load_losses += ll;
    noload += nl;
    const bool is_line = b.cls == ElementClass::kLine;
    if (is_line && em.line_losses) {
      line_losses += total;
      const int phases = c.lines.items()[b.index].nphases;
      if (em.seq_losses && phases == 3) {
        cplx modes, zero;
        sequence_losses(flows[k], &modes, &zero);
        line_modes += modes * 0.001;
        zero_mode += zero * 0.001;
      }
      if (em.three_phase_losses) (phases == 3 ? three_phase : one_phase) += total;
    } else if (!is_line && em.xfmr_losses) {
      xfmr_losses += total;
    }
    if (em.vbase_losses && b.vbase > 0) {
      vb_total[vb] += total.real();
      if (is_line) {
        vb_line[vb] += total.real();
      } else {
        vb_load[vb] += ll.real();
        vb_noload[vb] += nl.real();
      }
    }
  }
  integrate(kLoadEEN, load_een);
  integrate(kLoadUE, load_ue);
  integrate(kZoneLossesKWh, losses.real());
  integrate(kZoneLossesKvarh, losses.imag());
  integrate(kLoadLossesKWh, load_losses.real());
  integrate(kLoadLossesKvarh, load_losses.imag());
  integrate(kNoLoadLossesKWh, noload.real());
  integrate(kNoLoadLossesKvarh, noload.imag());
  integrate(kLineLosses, line_losses.real());
  integrate(kLineModeLosses, line_modes.real());
  integrate(kZeroModeLosses, zero_mode.real());
  integrate(kThreePhaseLosses, three_phase.real());
  integrate(kOnePhaseLosses, one_phase.real());
  integrate(kTransformerLosses, xfmr_losses.real());
  for (int i = 0; i < kMeterVoltageBases; ++i) {
    const size_t k = static_cast<size_t>(i);
    integrate(kVBaseStart + i, vb_total[k]);
    integrate(kVBaseStart + kMeterVoltageBases + i, vb_line[k]);
    integrate(kVBaseStart + 2 * kMeterVoltageBases + i, vb_load[k]);
    integrate(kVBaseStart + 3 * kMeterVoltageBases + i, vb_noload[k]);
    integrate(kVBaseStart + 4 * kMeterVoltageBases + i, vb_energy[k]);
  }
  integrate(kZoneKWh, zone_kw);
  integrate(kZoneKvarh, zone_kvar);
  integrate(kGenKWh, 0.0);
  integrate(kGenKvarh, 0.0);
  drag(kLossesMaxKW, std::fabs(losses.real()));
  drag(kLossesMaxKvar, std::fabs(losses.imag()));
  drag(kMaxLoadLosses, std::fabs(load_losses.real()));
  drag(kMaxNoLoadLosses, std::fabs(noload.real()));
  drag(kZoneMaxKW, zone_kw);
  drag(kZoneMaxKVA, std::hypot(zone_kw, zone_kvar));
  drag(kGenMaxKW, 0.0);
  drag(kGenMaxKVA, 0.0);

  // Overload energy: the branches' largest excess, or the zone's load above the zone limit
  // (the emergency limit sees the normal one in place of a zero terminal kVA, as OpenDSS).
  const double zone_or_local_kw = em.local_only ? s_local.real() : zone_kw;
  if (em.kva_normal > 0) {
    if (s_local_kva == 0) s_local_kva = em.kva_normal;
    integrate(kOverloadNormal,
              std::max(0.0, zone_or_local_kw * (1.0 - em.kva_normal / s_local_kva)));
  } else {
    integrate(kOverloadNormal, max_excess_normal);
  }
  if (em.kva_emerg > 0) {
    if (s_local_kva == 0) s_local_kva = em.kva_emerg;
    integrate(kOverloadEmerg, std::max(0.0, zone_or_local_kw * (1.0 - em.kva_emerg / s_local_kva)));
  } else {
    integrate(kOverloadEmerg, max_excess_emerg);
  }
  m->first_sample = false;
}

std::string EnergyMeterRecorder::file_name(const std::string& circuit_name) {
  return circuit_name + "_EXP_METERS.csv";
}

std::string EnergyMeterRecorder::export_csv(const model::Circuit& circuit) const {
  std::string text = "Year, LDCurve, Hour, Meter";
  for (const std::string& n : first_meter_names_) text += ", \"" + n + "\"";
  text += "\n";
  char cell[512];
  for (const Meter& m : meters_) {
    std::string name = "\"" + m.name + "\"";
    for (char& ch : name) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    if (name.size() < 14) name.resize(14, ' ');  // Pad(..., 14)
    text += std::to_string(circuit.settings.year) + ", , " +
            std::to_string(circuit.settings.time.hour) + ", " + name;
    for (double r : m.registers) {
      // Pascal writes a negative value that rounds to zero as 0, C as -0.
      std::snprintf(cell, sizeof cell, ", %10.0f", std::fabs(r) < 0.5 ? 0.0 : r);
      text += cell;
    }
    text += "\n";
  }
  return text;
}

}  // namespace gridrl::powerflow
