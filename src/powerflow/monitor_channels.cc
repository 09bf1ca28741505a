#include "powerflow/monitor_channels.h"

#include <cmath>

namespace gridrl::powerflow {
namespace {

using cplx = std::complex<double>;

constexpr double kRadToDeg = 57.29577951308232;
constexpr int kMagnitudes = model::Monitor::kMagnitudes, kOnePair = model::Monitor::kOnePair;

// dss_capi's Phase2SymComp with its full-precision matrix (mathutil.pas, SetAMatrix_inv):
// the zero, positive and negative sequence of the first three values.
void to_sequence(std::vector<cplx>* abc) {
  const cplx a3(-0.5 / 3, 0.8660254037844387 / 3), aa3(-0.5 / 3, -0.8660254037844387 / 3);
  const cplx one3(1.0 / 3, 0);
  const cplx x = (*abc)[0], y = (*abc)[1], z = (*abc)[2];
  *abc = {one3 * x + one3 * y + one3 * z, one3 * x + a3 * y + aa3 * z, one3 * x + aa3 * y + a3 * z};
}

cplx sum_first(const std::vector<cplx>& z, int n) {
  cplx s(0, 0);
  for (int k = 0; k < n; ++k) s += z[static_cast<size_t>(k)];
  return s;
}

void push_pair(cplx z, std::vector<float>* out) {
  out->push_back(static_cast<float>(z.real()));
  out->push_back(static_cast<float>(z.imag()));
}

void add_pair(bool polar, const std::string& a, const std::string& b, const std::string& c,
              const std::string& d, std::vector<std::string>* names) {
  names->push_back(csv_name(polar ? a : c));
  names->push_back(csv_name(polar ? b : d));
}

// The names of the unmasked layout: each conductor's pair (or each sequence's, 0 to 2), a
// residual after each group.
void paired_names(const ViChannelLayout& l, int count, std::vector<std::string>* names) {
  const int first = l.sequence() ? 0 : 1;
  if (l.powers()) {
    for (int k = first; k < first + count; ++k) {
      const std::string n = std::to_string(k);
      add_pair(l.p_polar, "S" + n + " (kVA)", "Ang" + n, "P" + n + " (kW)", "Q" + n + " (kvar)",
               names);
    }
    return;
  }
  for (const char* q : {"V", "I"}) {
    for (int k = first; k < first + count; ++k) {
      const std::string n = std::to_string(k);
      add_pair(l.vi_polar, q + n, std::string(q) + "Angle" + n, q + n + ".re", q + n + ".im",
               names);
    }
    if (l.residual) {
      add_pair(l.vi_polar, std::string(q) + "N", std::string(q) + "NAngle", std::string(q) + "N.re",
               std::string(q) + "N.im", names);
    }
  }
}

}  // namespace

cplx polar_degrees(cplx z) { return {std::abs(z), std::atan2(z.imag(), z.real()) * kRadToDeg}; }

std::string csv_name(const std::string& name) {
  return name.find_first_of(" ,") == std::string::npos ? name : "\"" + name + "\"";
}

ViChannelLayout ViChannelLayout::of(const model::Monitor& m, int phases, int conductors) {
  ViChannelLayout l;
  l.mode = m.mode;
  l.vi_polar = m.vi_polar;
  l.p_polar = m.p_polar;
  l.residual = m.residual;
  l.phases = phases;
  l.conductors = conductors;
  return l;
}

std::vector<std::string> vi_channel_names(const ViChannelLayout& l) {
  const int count = l.sequence() ? 3 : l.conductors;
  std::vector<std::string> names;
  switch (l.reduction()) {
    case kMagnitudes:
      if (l.powers()) {
        for (int k = 1; k <= count; ++k) {
          const std::string n = std::to_string(k);
          names.push_back(csv_name(l.p_polar ? "S" + n + " (kVA)" : "P" + n + " (kW)"));
        }
        return names;
      }
      for (int k = 1; k <= count; ++k)
        names.push_back(csv_name("|V|" + std::to_string(k) + " (volts)"));
      if (l.residual) names.push_back(csv_name("|VN| (volts)"));
      for (int k = 1; k <= count; ++k)
        names.push_back(csv_name("|I|" + std::to_string(k) + " (amps)"));
      if (l.residual) names.push_back(csv_name("|IN| (amps)"));
      return names;
    case kOnePair:
      if (l.powers()) {
        add_pair(l.p_polar, "S1 (kVA)", "Ang", "P1 (kW)", "Q1 (kvar)", &names);
      } else {
        add_pair(l.vi_polar, "V1", "V1ang", "V1.re", "V1.im", &names);
        add_pair(l.vi_polar, "I1", "I1ang", "I1.re", "I1.im", &names);
      }
      return names;
    case kMagnitudes + kOnePair:
      if (l.powers()) {
        names.push_back(csv_name(l.p_polar ? "S1 (kVA)" : "P1 (kW)"));
      } else {
        names = {"V", "I"};
      }
      return names;
    default:
      paired_names(l, count, &names);
      return names;
  }
}

void vi_channel_values(const ViChannelLayout& l, std::vector<cplx> v, std::vector<cplx> i,
                       std::vector<float>* out) {
  if (l.sequence()) {
    to_sequence(&v);
    to_sequence(&i);
  }
  const int count = l.sequence() ? 3 : l.conductors;
  cplx residual_v(0, 0), residual_i(0, 0);
  const auto n = [](int k) { return static_cast<size_t>(k); };
  if (l.powers()) {  // CalcKPowers: V x conj(I), kVA; the sequences' total power
    for (int k = 0; k < count; ++k) {
      v[n(k)] *= std::conj(i[n(k)]) * 0.001;
      if (l.sequence()) v[n(k)] *= 3.0;
      if (l.p_polar) v[n(k)] = polar_degrees(v[n(k)]);
    }
  } else {
    if (l.residual) {  // over the phases, after the sequences replaced them
      residual_v = sum_first(v, l.phases);
      residual_i = sum_first(i, l.phases);
      if (l.vi_polar) {
        residual_v = polar_degrees(residual_v);
        residual_i = polar_degrees(residual_i);
      }
    }
    if (l.vi_polar) {
      for (int k = 0; k < count; ++k) {
        v[n(k)] = polar_degrees(v[n(k)]);
        i[n(k)] = polar_degrees(i[n(k)]);
      }
    }
  }
  const bool with_currents = !l.powers();
  switch (l.reduction()) {
    case kMagnitudes:
      for (int k = 0; k < count; ++k) out->push_back(static_cast<float>(v[n(k)].real()));
      if (l.residual) out->push_back(static_cast<float>(residual_v.real()));
      if (!with_currents) return;
      for (int k = 0; k < count; ++k) out->push_back(static_cast<float>(i[n(k)].real()));
      if (l.residual) out->push_back(static_cast<float>(residual_i.real()));
      return;
    case kOnePair:
      if (l.sequence()) {
        push_pair(v[1], out);
        if (with_currents) push_pair(i[1], out);
      } else if (!with_currents) {
        push_pair(sum_first(v, l.phases), out);
      } else {  // the mean of the magnitudes, the sum of the angles
        for (const std::vector<cplx>* z : {&v, &i}) {
          cplx s = sum_first(*z, l.phases);
          push_pair({s.real() / l.phases, s.imag()}, out);
        }
      }
      return;
    case kMagnitudes + kOnePair:
      if (l.sequence()) {
        out->push_back(static_cast<float>(v[1].real()));
        if (with_currents) out->push_back(static_cast<float>(i[1].real()));
        return;
      }
      for (const std::vector<cplx>* z : {&v, &i}) {
        if (z == &i && !with_currents) break;
        const double s = sum_first(*z, l.phases).real();
        out->push_back(static_cast<float>(with_currents ? s / l.phases : s));
      }
      return;
    default:
      for (int k = 0; k < count; ++k) push_pair(v[n(k)], out);
      if (!with_currents) return;
      if (l.residual) push_pair(residual_v, out);
      for (int k = 0; k < count; ++k) push_pair(i[n(k)], out);
      if (l.residual) push_pair(residual_i, out);
  }
}

}  // namespace gridrl::powerflow
