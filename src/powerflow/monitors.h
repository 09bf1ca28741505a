// The circuit's Monitors (model::Monitor), sampled after every time step as OpenDSS's
// TMonitorObj.TakeSample does, and written as its `Export Monitors` writes them:
//
//   file    <circuit>_Mon_<monitor>_1.csv (dss_capi's name for it)
//   header  hour,t(sec),<channels>      OpenDSS's channel names, quoted where they have a space
//   rows    hour, seconds (5 decimals), each channel with 6 significant digits
//
// Channels: mode 0: V1, VAngle1, ... of each conductor of the terminal, then I1, IAngle1, ...
// (volts, amps, degrees; vipolar=no: V1.re, V1.im, ...); mode 1: "S1 (kVA)", Ang1, ... per
// conductor (ppolar=no: "P1 (kW)", "Q1 (kvar)"), power into the terminal; with OpenDSS's
// sequence and magnitude masks (+16, +32, +64) and residual as powerflow/monitor_channels.h
// says; mode 2: "Tap (pu)" of
// the transformer winding numbered by the terminal; mode 3: a PVSystem's state variables
// (model::pv_variable_names); mode 6: Step_1, ... of a capacitor; mode 9: the element's
// losses, watts and vars (the power into all its conductors, TDSSCktElement.Losses); mode 11:
// every terminal's conductor voltages then currents, V1T1, Deg, ... (magnitude and degrees). A
// Load's or PVSystem's currents are its model's at the converged voltages
// (PowerFlow::shunt_terminal_currents), into the terminal: a generating PV system shows negative
// power. OpenDSS keeps the ones its last iteration computed from that iteration's starting
// voltages, which differ from the converged ones by up to the solution tolerance (at the default
// 1e-4, a constant-PQ load's power is a few millionths off its nominal in OpenDSS's file, exact in
// gridrl's). Values are kept in single precision, as OpenDSS keeps them.
#pragma once

#include <string>
#include <vector>

#include "powerflow/monitor_channels.h"
#include "powerflow/solver.h"

namespace gridrl::powerflow {

class MonitorRecorder {
 public:
  // Checks every enabled Monitor's element and terminal in `pf`'s circuit; throws Error at
  // the Monitor's definition.
  explicit MonitorRecorder(const PowerFlow& pf);

  void sample(const PowerFlow& pf, const model::SolutionTime& time);
  void clear();

  size_t size() const { return monitors_.size(); }
  int samples() const { return samples_; }
  const std::string& name(size_t k) const { return monitors_[k].name; }
  std::string file_name(const std::string& circuit_name, size_t k) const;
  std::string csv(size_t k) const;  // the file's text
  // Monitor k's mode 0 and 1 inputs now, in double precision (what a sample rounds to single):
  // the monitored terminal's conductor voltages and the currents into them.
  void terminal(const PowerFlow& pf, size_t k, std::vector<cplx>* v, std::vector<cplx>* i) const;

 private:
  struct Recorded {
    size_t monitor = 0;  // index into circuit.monitors
    std::string name;
    model::ElementClass cls = model::ElementClass::kLine;
    size_t element = 0;
    ViChannelLayout layout;  // modes 0 and 1
    std::vector<std::string> channels;
    std::vector<float> values;  // hour, sec, channels..., one row after another
  };
  // The header names after hour and t(sec); throws Error at the Monitor's definition when its
  // element or terminal cannot be recorded.
  std::vector<std::string> channels(const PowerFlow& pf, const model::Monitor& m,
                                    Recorded* r) const;
  // The monitored terminal's conductor voltages and the currents into them: Yprim x V for a
  // line, transformer, capacitor or reactor; the model's currents for a Load or PVSystem.
  // With every_terminal, every terminal's conductors, terminal after terminal.
  void terminal_vi(const PowerFlow& pf, const model::Monitor& m, const Recorded& r,
                   std::vector<cplx>* v, std::vector<cplx>* i, bool every_terminal = false) const;
  void sample_one(const PowerFlow& pf, Recorded* r) const;

  const model::Circuit& circuit_;
  std::vector<Recorded> monitors_;
  int samples_ = 0;
};

}  // namespace gridrl::powerflow
