// The circuit's Monitors (model::Monitor), sampled after every time step as OpenDSS's
// TMonitorObj.TakeSample does, and written as its `Export Monitors` writes them:
//
//   file    <circuit>_Mon_<monitor>_1.csv (dss_capi's name for it)
//   header  hour,t(sec),<channels>      OpenDSS's channel names, quoted where they have a space
//   rows    hour, seconds (5 decimals), each channel with 6 significant digits
//
// Channels: mode 0: V1, VAngle1, ... of each conductor of the terminal, then I1, IAngle1, ...
// (volts, amps, degrees; vipolar=no: V1.re, V1.im, ...); mode 1: "S1 (kVA)", Ang1, ... per
// conductor (ppolar=no: "P1 (kW)", "Q1 (kvar)"), power into the terminal; mode 2: "Tap (pu)" of
// the transformer winding numbered by the terminal; mode 6: Step_1, ... of a capacitor. Values
// are kept in single precision, as OpenDSS keeps them.
#pragma once

#include <string>
#include <vector>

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

 private:
  struct Recorded {
    size_t monitor = 0;  // index into circuit.monitors
    std::string name;
    model::ElementClass cls = model::ElementClass::kLine;
    size_t element = 0;
    std::vector<std::string> channels;
    std::vector<float> values;  // hour, sec, channels..., one row after another
  };
  void sample_one(const PowerFlow& pf, Recorded* r) const;

  const model::Circuit& circuit_;
  std::vector<Recorded> monitors_;
  int samples_ = 0;
};

}  // namespace gridrl::powerflow
