// A circuit as the OpenDSS script built it: elements by class in creation order, and the
// solution settings the script chose.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "model/elements.h"

namespace gridrl::model {

// Elements of one class, addressable by (lower-case) name, in creation order.
template <class T>
class ElementList {
 public:
  T* find(const std::string& name) {
    auto it = index_.find(name);
    return it == index_.end() ? nullptr : &items_[it->second];
  }
  const T* find(const std::string& name) const {
    auto it = index_.find(name);
    return it == index_.end() ? nullptr : &items_[it->second];
  }
  // Adds a fresh element with defaults; an existing one of that name is reset in place.
  // Returns the element and its position.
  std::pair<T*, size_t> add(const std::string& name) {
    auto it = index_.find(name);
    if (it != index_.end()) {
      items_[it->second] = T{};
      items_[it->second].name = name;
      return {&items_[it->second], it->second};
    }
    index_[name] = items_.size();
    items_.emplace_back();
    items_.back().name = name;
    return {&items_.back(), items_.size() - 1};
  }
  size_t position(const std::string& name) const { return index_.at(name); }
  std::vector<T>& items() { return items_; }
  const std::vector<T>& items() const { return items_; }
  size_t size() const { return items_.size(); }

 private:
  std::vector<T> items_;
  std::map<std::string, size_t> index_;
};

enum class ElementClass {
  kVsource,
  kLine,
  kTransformer,
  kCapacitor,
  kReactor,
  kLoad,
  kPVSystem,
  kRegControl,
  kCapControl,
  kInvControl,
  kLineCode,
  kXfmrCode,
  kLoadShape,
  kWireData,
  kLineGeometry,
  kMonitor,
  kXYCurve,
  kTShape,
  kGrowthShape,
  kEnergyMeter,
  kPassive
};
// How many classes there are (kPassive is the last), for tables indexed by class.
constexpr size_t kElementClassCount = static_cast<size_t>(ElementClass::kPassive) + 1;

// One entry of the device order (what OpenDSS walks to number buses).
struct DeviceRef {
  ElementClass cls;
  size_t index;
};

enum class ControlMode { kStatic, kOff, kEvent, kTime };
// Time and Event run the controls on the circuit's control queue (powerflow/time_controls.h),
// Static and Off in one loop per solve (powerflow/controls.h).
inline bool uses_control_queue(ControlMode mode) {
  return mode == ControlMode::kTime || mode == ControlMode::kEvent;
}

// OpenDSS's solution modes that gridrl runs (Set Mode=...).
enum class SolveMode { kSnapshot, kDaily, kYearly, kDuty };
const char* solve_mode_name(SolveMode mode);  // "snapshot", "daily", ...

// The solution's clock, as OpenDSS's DynaVars: whole hours plus seconds into the hour.
struct SolutionTime {
  int hour = 0;                                         // intHour
  double sec = 0;                                       // t, seconds past `hour`
  double hours() const { return hour + sec / 3600.0; }  // dblHour
};

struct SolutionSettings {
  double tolerance = 1e-4;  // max |dV| per unit between iterations
  int max_iterations = 15;
  int max_control_iterations = 10;
  ControlMode control_mode = ControlMode::kStatic;
  // The last ControlMode the script set: Set Mode= returns to it (Mode=Duty then turns time
  // control on), as OpenDSS's DefaultControlMode.
  ControlMode default_control_mode = ControlMode::kStatic;
  double load_mult = 1.0;
  // Time modes (OpenDSS's defaults: Mode=Daily sets 3600 s x 24, Yearly 3600 s x 8760, Duty
  // 1 s with the number of steps unchanged; a new circuit starts at 0.001 s x 100).
  SolveMode mode = SolveMode::kSnapshot;
  double step_s = 0.001;             // DynaVars.h, seconds per step (Set StepSize / h)
  int number = 100;                  // steps per Solve (Set Number)
  SolutionTime time;                 // advanced by h before each step
  std::string algorithm = "normal";  // "normal" (fixed point) or "newton"
  // EnergyMeters: sampled after every step when sample_meters (Set Mode=Daily/Yearly turn it
  // on, any other mode off; Set SampleEnergyMeters); trapezoidal integration instead of
  // Euler's (Set Trapezoidal; Set Mode= turns it off); the load voltage limits of unserved
  // energy (Set NormVminpu / EmergVminpu).
  bool sample_meters = false;
  int year = 0;  // Set Year: loads grow (load_nominal_factor); the clock restarts, meters reset
  double default_growth_rate = 1.025;  // Set %Growth (2.5): loads without a GrowthShape
  bool trapezoidal = false;
  double norm_vmin_pu = 0.95, emerg_vmin_pu = 0.90;
};

struct BusCoordinate {
  double x = 0, y = 0;
};

struct Circuit {
  std::string name;
  std::string name_as_written;  // the name's case as New Circuit gave it (export file names)
  double base_frequency_hz = 60;
  SolutionSettings settings;
  std::vector<double> voltage_bases_kv;  // line-to-line, as listed by Set VoltageBases
  bool voltage_bases_calculated = false;
  std::map<std::string, double> bus_kv_base_ln;  // set by CalcVoltageBases / SetkVBase
  std::map<std::string, BusCoordinate> bus_coords;

  ElementList<Vsource> vsources;
  ElementList<Line> lines;
  ElementList<Transformer> transformers;
  ElementList<Capacitor> capacitors;
  ElementList<Reactor> reactors;
  ElementList<Load> loads;
  ElementList<PVSystem> pvsystems;
  ElementList<RegControl> regcontrols;
  ElementList<CapControl> capcontrols;
  ElementList<InvControl> invcontrols;
  ElementList<LineCode> linecodes;
  ElementList<XfmrCode> xfmrcodes;
  ElementList<LoadShape> loadshapes;
  ElementList<WireData> wiredata;
  ElementList<LineGeometry> linegeometries;
  ElementList<Monitor> monitors;
  ElementList<EnergyMeter> energymeters;
  ElementList<XYCurve> xycurves;
  ElementList<TShape> tshapes;
  ElementList<GrowthShape> growthshapes;
  ElementList<PassiveElement> passives;  // Fuse, Relay, ...: no power-flow effect

  // Counts the commands that reset every EnergyMeter's registers (Set Mode=, Set Year=, Reset,
  // Reset Meters); the meters' recorder resets when it sees the count change.
  int meter_resets = 0;

  std::vector<DeviceRef> device_order;  // circuit elements (not codes) in creation order
  int revision = 0;                     // bumped on every change that may alter the network
  int generation = 0;                   // bumped by every New Circuit (a different circuit)
};

// A bus that carries a load or PV system but that no enabled element connects to a source:
// OpenDSS would leave it at 0 V silently; gridrl reports it.
struct IsolatedBus {
  std::string bus;
  std::string element;  // "load.ld"
  SourceLocation defined_at;
};
std::optional<IsolatedBus> find_isolated_bus(const Circuit& circuit);

// The factor on a Load's kW and kvar besides its shape in the circuit's present solution mode
// (TLoadObj.SetNominalLoad): Set LoadMult times the load's growth factor of Set Year; a load
// of status=fixed takes the growth factor only, and one of status=exempt too except in yearly
// solutions. The growth factor is 1 in year 0; else the load's GrowthShape at the year, or
// without one the default rate to the power year - 1.
double load_growth_factor(const Circuit& circuit, const Load& load);
double load_nominal_factor(const Circuit& circuit, const Load& load);

}  // namespace gridrl::model
