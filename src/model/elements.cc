#include "model/elements.h"

#include <cmath>

#include "common/strings.h"

namespace gridrl::model {

BusConnection parse_bus_connection(const std::string& text, const SourceLocation& where) {
  BusConnection out;
  const std::string t = to_lower(trim(text));
  const size_t dot = t.find('.');
  out.bus = t.substr(0, dot);
  if (out.bus.empty()) throw Error(where, "empty bus name in '" + text + "'");
  if (dot == std::string::npos) return out;
  for (const std::string& part : split(t.substr(dot + 1), ".")) {
    double v = 0;
    if (!parse_double_strict(part, &v) || v < 0 || v != static_cast<int>(v) || v > 1000) {
      throw Error(where, "bad node '" + part + "' in bus '" + text + "'");
    }
    out.nodes.push_back(static_cast<int>(v));
  }
  return out;
}

LengthUnit parse_length_unit(const std::string& text, const SourceLocation& where) {
  const std::string u = to_lower(trim(text));
  if (u == "none" || u.empty()) return LengthUnit::kNone;
  if (u == "mi" || u == "mile" || u == "miles") return LengthUnit::kMile;
  if (u == "kft") return LengthUnit::kKft;
  if (u == "km") return LengthUnit::kKm;
  if (u == "m" || u == "meter" || u == "meters") return LengthUnit::kMeter;
  if (u == "ft" || u == "feet" || u == "foot") return LengthUnit::kFoot;
  if (u == "in" || u == "inch" || u == "inches") return LengthUnit::kInch;
  if (u == "cm") return LengthUnit::kCm;
  if (u == "mm") return LengthUnit::kMm;
  throw Error(where, "unknown length unit '" + text + "' (use none, mi, kft, km, m, ft, in, cm, mm)");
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

double meters_per_unit(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kNone: return 1.0;
    case LengthUnit::kMile: return 1609.344;
    case LengthUnit::kKft: return 304.8;
    case LengthUnit::kKm: return 1000.0;
    case LengthUnit::kMeter: return 1.0;
    case LengthUnit::kFoot: return 0.3048;
    case LengthUnit::kInch: return 0.0254;
    case LengthUnit::kCm: return 0.01;
    case LengthUnit::kMm: return 0.001;
  }
  return 1.0;
}

}  // namespace gridrl::model
