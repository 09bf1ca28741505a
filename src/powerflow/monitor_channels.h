// The channels of a mode 0 (voltages and currents) or mode 1 (powers) Monitor with OpenDSS's
// masks added to its mode, as dss_capi's TMonitorObj.RecalcElementData names them and
// TMonitorObj.TakeSample fills them:
//
//   +16  sequence: a three-phase element's first three conductors as the symmetrical
//        components 0, 1, 2 (powers then three times V x conj(I) of each, the total power);
//        ignored on other elements
//   +32  magnitudes only: the first number of each pair (|V|, |I|, kVA; with vipolar=no or
//        ppolar=no the real part, as OpenDSS writes it)
//   +64  one pair: the positive sequence with +16, else over the element's phases the mean of
//        the magnitudes and the sum of the angles (powers: the sum of the pairs)
//   +96  one number: the positive sequence's magnitude with +16, else the mean of the phases'
//        magnitudes (powers: their sum)
//
// and residual=yes (mode 0 without +64): the sum of the phases' voltages and of their currents
// after each group. The quirks are OpenDSS's, kept so that its files read the same.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "model/elements.h"

namespace gridrl::powerflow {

// What a mode 0 or 1 Monitor records of its element: the mode with its masks, the forms and
// the element's phases and conductors per terminal.
struct ViChannelLayout {
  int mode = 0;  // 0 or 1, plus 16, 32, 64 (model::Monitor::mode)
  bool vi_polar = true;
  bool p_polar = true;
  bool residual = false;
  int phases = 3;
  int conductors = 3;

  static ViChannelLayout of(const model::Monitor& m, int phases, int conductors);
  bool powers() const { return model::Monitor::base_of(mode) == 1; }
  // The symmetrical components replace the phases (+16 on a three-phase element).
  bool sequence() const { return (mode & model::Monitor::kSequence) != 0 && phases == 3; }
  int reduction() const { return model::Monitor::reduction_of(mode); }
};

// OpenDSS's CtoPolarDeg, kept in a complex as its buffers keep it: (magnitude, angle in degrees).
std::complex<double> polar_degrees(std::complex<double> z);

// A header name as TStringList.CommaText writes it: quoted when it has a space or a comma.
std::string csv_name(const std::string& name);

// The header names after hour and t(sec), quoted where they hold a space.
std::vector<std::string> vi_channel_names(const ViChannelLayout& layout);

// One sample's values: `v` and `i` the terminal's conductor voltages (volts) and the currents
// into them (amps), as many as layout.conductors.
void vi_channel_values(const ViChannelLayout& layout, std::vector<std::complex<double>> v,
                       std::vector<std::complex<double>> i, std::vector<float>* out);

}  // namespace gridrl::powerflow
