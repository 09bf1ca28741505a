// The circuit's EnergyMeters (model::EnergyMeter): OpenDSS's 67 registers of each meter,
// sampled after every step of a daily or yearly Solve (TEnergyMeterObj.TakeSample), and the
// file OpenDSS's `Export Meters` writes.
//
// A sample, with P + jQ the power into the metered terminal (kW, kvar), the zone from
// powerflow/meter_zones.h and h the step in hours:
//   kWh, kvarh                   += h x P, h x Q        (Euler; Set Trapezoidal=yes: the mean
//                                                        of this sample and the last)
//   Max kW, Max kVA               the largest P, |P + jQ| sampled ("drag hands")
//   Zone kWh/kvarh, Zone Max kW/kVA   the same for the sum of the zone's loads
//   Zone Losses kWh/kvarh         every zone branch's losses (the power into all its conductors)
//   Load / No Load Losses         a transformer's no-load losses are what flows into its
//                                 magnetizing branch; all the rest (and all of a line's) is load
//                                 loss. Max kW Load / No Load Losses, Zone Max kW/kvar Losses.
//   Line / Transformer Losses, Line Mode (positive + negative sequence) and Zero Mode Line
//   Losses (3-phase lines), 3-phase and 1- and 2-phase Line Losses
//   Overload kWh Normal/Emerg     the largest branch excess over normamps/emergamps (kW), or
//                                 the zone's load above kVAnormal/kVAemerg when given
//   Load EEN/UE                   load below NormVminpu/EmergVminpu (or downstream of an
//                                 overloaded branch), in proportion (option Excess) or all
//   Gen kWh ... Gen Max kVA       0 (gridrl has no Generator)
//   "<kV> kV Losses", "... Line Loss", "... Load Loss", "... No Load Loss", "... Load Energy"
//                                 per voltage base of the zone (7 slots; "AuxN" when unused).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "powerflow/meter_zones.h"
#include "powerflow/solver.h"

namespace gridrl::powerflow {

constexpr int kMeterRegisters = 32 + 5 * kMeterVoltageBases;  // OpenDSS's NumEMRegisters
using MeterRegisters = std::array<double, kMeterRegisters>;

class EnergyMeterRecorder {
 public:
  // Traces every enabled EnergyMeter's zone (throws Error at a meter's definition: see
  // trace_meter_zones). Registers start reset.
  explicit EnergyMeterRecorder(const PowerFlow& pf);

  // Takes over the registers of the same-named meters of `old`, a recorder of the same circuit
  // before it was rebuilt (an edit): OpenDSS's registers survive edits.
  void carry_over(const EnergyMeterRecorder& old);
  // Resets what a command reset since the last call (model::Circuit::meter_resets, a meter's
  // action=clear). Call before sampling and before reading.
  void apply_resets(const model::Circuit& circuit);
  // One sample of every meter at pf's present solution, `interval_h` hours after the last.
  void sample(const PowerFlow& pf, double interval_h);

  size_t size() const { return meters_.size(); }
  int samples() const { return samples_; }
  const std::string& name(size_t k) const { return meters_[k].name; }
  const std::vector<std::string>& register_names(size_t k) const { return meters_[k].names; }
  const MeterRegisters& registers(size_t k) const { return meters_[k].registers; }
  // OpenDSS's Export Meters file: <circuit>_EXP_METERS.csv, the header from the circuit's
  // first meter, one row per enabled meter: year, load-duration curve (none), hour, the name
  // upper case, then every register to whole units.
  static std::string file_name(const std::string& circuit_name);
  std::string export_csv(const model::Circuit& circuit) const;

 private:
  struct Meter {
    std::string name;
    MeterZone zone;
    std::vector<std::string> names;  // register names
    MeterRegisters registers{}, derivatives{};
    bool first_sample = true;  // since the last reset (trapezoidal integration starts here)
    int clears_seen = 0;
  };
  void reset(Meter* m) const;
  void sample_one(const PowerFlow& pf, double interval_h, Meter* m) const;

  const model::Circuit& circuit_;
  std::vector<Meter> meters_;
  std::vector<std::string> first_meter_names_;  // the export's header (the circuit's first meter)
  int resets_seen_ = 0;
  int samples_ = 0;
};

}  // namespace gridrl::powerflow
