// Properties of LineCode, Line, WireData and LineGeometry.
#include <cmath>
#include <type_traits>

#include "dss/properties.h"

namespace gridrl::dss {
namespace {

using model::ImpedanceData;
using model::Line;
using model::LineCode;

constexpr double kTwoPi = 6.283185307179586;

// On a Line, impedance data given directly replaces what a LineCode brought.
template <class T>
void mark_direct(T& o) {
  if constexpr (std::is_same_v<T, Line>) {
    o.impedance_given_directly = true;
    o.linecode.clear();
    // OpenDSS resets the length units when impedances are given on the line itself.
    o.units = model::LengthUnit::kNone;
    o.length_units = model::LengthUnit::kNone;
  }
}

template <class T>
Property<T> sequence(const char* name, double ImpedanceData::*field) {
  return {name, [name, field](T& o, const Param& p, PropContext& c) {
            o.*field = to_double(p, name, c.where);
            if (field == &ImpedanceData::c1 || field == &ImpedanceData::c0) {
              o.c_given = true;
              o.cmatrix_given = false;
            } else {
              o.matrices_given = false;
            }
            mark_direct(o);
          }};
}

// b1/b0 in microsiemens per unit length at the base frequency -> nF per unit length.
template <class T>
Property<T> susceptance(const char* name, double ImpedanceData::*cap_field) {
  return {name, [name, cap_field](T& o, const Param& p, PropContext& c) {
            o.*cap_field = to_double(p, name, c.where) * 1e3 / (kTwoPi * o.base_frequency_hz);
            o.c_given = true;
            o.cmatrix_given = false;
            mark_direct(o);
          }};
}

template <class T>
Property<T> matrix(const char* name, std::vector<double> ImpedanceData::*field) {
  return {name, [name, field](T& o, const Param& p, PropContext& c) {
            o.*field = to_matrix(p, o.nphases, std::string(name) + " of " + c.element, c.where);
            if (field == &ImpedanceData::cmatrix) {
              o.cmatrix_given = true;
              o.c_given = true;
            } else {
              o.matrices_given = true;
            }
            mark_direct(o);
          }};
}

template <class T>
Property<T> phases_prop(const char* name) {
  return {name, [name](T& o, const Param& p, PropContext& c) {
            const int n = to_int(p, name, c.where);
            if (n < 1 || n > 100) throw Error(c.where, std::string(name) + " must be 1..100");
            o.nphases = n;
            if constexpr (std::is_same_v<T, Line>) o.phases_given = true;
          }};
}

}  // namespace

const PropertyTable<LineCode>& linecode_properties() {
  static const PropertyTable<LineCode> table = {
      phases_prop<LineCode>("nphases"),
      sequence<LineCode>("r1", &ImpedanceData::r1),
      sequence<LineCode>("x1", &ImpedanceData::x1),
      sequence<LineCode>("r0", &ImpedanceData::r0),
      sequence<LineCode>("x0", &ImpedanceData::x0),
      sequence<LineCode>("c1", &ImpedanceData::c1),
      sequence<LineCode>("c0", &ImpedanceData::c0),
      {"units", [](LineCode& o, const Param& p,
                   PropContext& c) { o.units = model::parse_length_unit(p.value, c.where); }},
      matrix<LineCode>("rmatrix", &ImpedanceData::rmatrix),
      matrix<LineCode>("xmatrix", &ImpedanceData::xmatrix),
      matrix<LineCode>("cmatrix", &ImpedanceData::cmatrix),
      real_prop<LineCode>("basefreq", &ImpedanceData::base_frequency_hz),
      real_prop<LineCode>("normamps", &ImpedanceData::normamps),
      real_prop<LineCode>("emergamps", &ImpedanceData::emergamps),
      no_effect<LineCode>("faultrate"),
      no_effect<LineCode>("pctperm"),
      no_effect<LineCode>("repair"),
      bool_prop<LineCode>("kron", &ImpedanceData::kron),
      real_prop<LineCode>("rg", &ImpedanceData::rg_ohm),
      real_prop<LineCode>("xg", &ImpedanceData::xg_ohm),
      real_prop<LineCode>("rho", &ImpedanceData::rho_ohm_m),
      int_prop<LineCode>("neutral", &ImpedanceData::neutral),
      susceptance<LineCode>("b1", &ImpedanceData::c1),
      susceptance<LineCode>("b0", &ImpedanceData::c0),
      no_effect<LineCode>("seasons"),
      no_effect<LineCode>("ratings"),
      no_effect<LineCode>("linetype"),
  };
  return table;
}

const PropertyTable<Line>& line_properties() {
  static const PropertyTable<Line> table = {
      {"bus1",
       [](Line& o, const Param& p, PropContext& c) { o.bus1 = bus_value(p.value, "bus1", c); }},
      {"bus2",
       [](Line& o, const Param& p, PropContext& c) {
         o.bus2 = bus_value(p.value, "bus2", c);
         o.bus2_given = true;
       }},
      {"linecode",
       [](Line& o, const Param& p, PropContext& c) {
         const std::string code = to_lower(p.value);
         const LineCode* lc = c.circuit->linecodes.find(code);
         if (lc == nullptr) {
           throw Error(c.where, "LineCode '" + p.value + "' used by " + c.element +
                                    " is not defined (define it before the line)");
         }
         static_cast<ImpedanceData&>(o) = static_cast<const ImpedanceData&>(*lc);
         o.linecode = code;
         o.impedance_given_directly = false;
         o.geometry.clear();
       }},
      real_prop<Line>("length", &Line::length),
      phases_prop<Line>("phases"),
      sequence<Line>("r1", &ImpedanceData::r1),
      sequence<Line>("x1", &ImpedanceData::x1),
      sequence<Line>("r0", &ImpedanceData::r0),
      sequence<Line>("x0", &ImpedanceData::x0),
      sequence<Line>("c1", &ImpedanceData::c1),
      sequence<Line>("c0", &ImpedanceData::c0),
      matrix<Line>("rmatrix", &ImpedanceData::rmatrix),
      matrix<Line>("xmatrix", &ImpedanceData::xmatrix),
      matrix<Line>("cmatrix", &ImpedanceData::cmatrix),
      {"switch",
       [](Line& o, const Param& p, PropContext& c) {
         o.is_switch = to_bool(p, "switch", c.where);
         if (!o.is_switch) return;
         // OpenDSS resets a switch to a tiny, almost lossless impedance; later properties
         // on the same command override these.
         o.r1 = o.x1 = o.r0 = o.x0 = 1.0;
         o.c1 = 1.1;
         o.c0 = 1.0;
         o.matrices_given = o.cmatrix_given = false;
         o.c_given = true;
         o.length = 0.001;
         o.length_units = model::LengthUnit::kNone;
         o.units = model::LengthUnit::kNone;
         mark_direct(o);
       }},
      real_prop<Line>("rg", &ImpedanceData::rg_ohm),
      real_prop<Line>("xg", &ImpedanceData::xg_ohm),
      real_prop<Line>("rho", &ImpedanceData::rho_ohm_m),
      {"geometry",
       [](Line& o, const Param& p, PropContext& c) {
         const std::string g = to_lower(p.value);
         const model::LineGeometry* geo = c.circuit->linegeometries.find(g);
         if (geo == nullptr) {
           throw Error(c.where,
                       "LineGeometry '" + p.value + "' used by " + c.element + " is not defined");
         }
         o.geometry = g;
         o.nphases = geo->nphases;
         o.normamps = geo->normamps;
         o.emergamps = geo->emergamps;
         o.linecode.clear();
         o.impedance_given_directly = false;
       }},
      {"units",
       [](Line& o, const Param& p, PropContext& c) {
         o.length_units = model::parse_length_unit(p.value, c.where);
       }},
      {"spacing",
       [](Line&, const Param&, PropContext& c) {
         throw Error(c.where,
                     "Line property 'spacing' (LineSpacing + wires) is not supported; "
                     "use a LineCode or a LineGeometry");
       }},
      {"wires",
       [](Line&, const Param&, PropContext& c) {
         throw Error(c.where, "Line property 'wires' is not supported; use a LineGeometry");
       }},
      no_effect<Line>("earthmodel"),
      {"cncables",
       [](Line&, const Param&, PropContext& c) {
         throw Error(c.where, "Line property 'cncables' is not supported");
       }},
      {"tscables",
       [](Line&, const Param&, PropContext& c) {
         throw Error(c.where, "Line property 'tscables' is not supported");
       }},
      susceptance<Line>("b1", &ImpedanceData::c1),
      susceptance<Line>("b0", &ImpedanceData::c0),
      no_effect<Line>("seasons"),
      no_effect<Line>("ratings"),
      no_effect<Line>("linetype"),
      real_prop<Line>("normamps", &ImpedanceData::normamps),
      real_prop<Line>("emergamps", &ImpedanceData::emergamps),
      no_effect<Line>("faultrate"),
      no_effect<Line>("pctperm"),
      no_effect<Line>("repair"),
      real_prop<Line>("basefreq", &ImpedanceData::base_frequency_hz),
      bool_prop<Line>("enabled", &model::ElementCommon::enabled),
  };
  return table;
}

const PropertyTable<model::WireData>& wiredata_properties() {
  using model::WireData;
  static const PropertyTable<WireData> table = {
      real_prop<WireData>("rdc", &WireData::rdc),
      real_prop<WireData>("rac", &WireData::rac),
      {"runits", [](WireData& o, const Param& p,
                    PropContext& c) { o.r_units = model::parse_length_unit(p.value, c.where); }},
      real_prop<WireData>("gmrac", &WireData::gmr),
      {"gmrunits",
       [](WireData& o, const Param& p, PropContext& c) {
         o.gmr_units = model::parse_length_unit(p.value, c.where);
       }},
      real_prop<WireData>("radius", &WireData::radius),
      {"radunits",
       [](WireData& o, const Param& p, PropContext& c) {
         o.radius_units = model::parse_length_unit(p.value, c.where);
       }},
      real_prop<WireData>("normamps", &WireData::normamps),
      real_prop<WireData>("emergamps", &WireData::emergamps),
      real_prop<WireData>("diam", &WireData::diameter),
      no_effect<WireData>("seasons"),
      no_effect<WireData>("ratings"),
      no_effect<WireData>("capradius"),
  };
  return table;
}

namespace {
// OpenDSS's geometry takes the ratings of the first wire that has them, unless given.
void take_wire_ratings(model::LineGeometry& g, const model::WireData& w) {
  if (g.normamps == 0 && w.normamps > 0) g.normamps = w.normamps;
  if (g.emergamps == 0 && w.emergamps > 0) g.emergamps = w.emergamps;
}
}  // namespace

const PropertyTable<model::LineGeometry>& linegeometry_properties() {
  using model::LineGeometry;
  auto per_cond = [](LineGeometry& o) -> size_t {
    const size_t k = static_cast<size_t>(o.active_cond - 1);
    if (o.x.size() <= k) o.x.resize(k + 1, 0.0);
    if (o.h.size() <= k) o.h.resize(k + 1, 0.0);
    if (o.wires.size() <= k) o.wires.resize(k + 1);
    return k;
  };
  static const PropertyTable<LineGeometry> table = {
      {"nconds",
       [](LineGeometry& o, const Param& p, PropContext& c) {
         const int n = to_int(p, "nconds", c.where);
         if (n < 1 || n > 100) throw Error(c.where, "nconds must be 1..100");
         o.nconds = n;
       }},
      {"nphases",
       [](LineGeometry& o, const Param& p, PropContext& c) {
         const int n = to_int(p, "nphases", c.where);
         if (n < 1 || n > 100) throw Error(c.where, "nphases must be 1..100");
         o.nphases = n;
       }},
      {"cond",
       [](LineGeometry& o, const Param& p, PropContext& c) {
         const int k = to_int(p, "cond", c.where);
         if (k < 1 || k > o.nconds) throw Error(c.where, "cond out of range 1..nconds");
         o.active_cond = k;
       }},
      {"wire",
       [per_cond](LineGeometry& o, const Param& p, PropContext& c) {
         const std::string w = to_lower(p.value);
         if (c.circuit->wiredata.find(w) == nullptr) {
           throw Error(c.where, "WireData '" + p.value + "' is not defined");
         }
         o.wires[per_cond(o)] = w;
         take_wire_ratings(o, *c.circuit->wiredata.find(w));
       }},
      {"x", [per_cond](LineGeometry& o, const Param& p,
                       PropContext& c) { o.x[per_cond(o)] = to_double(p, "x", c.where); }},
      {"h", [per_cond](LineGeometry& o, const Param& p,
                       PropContext& c) { o.h[per_cond(o)] = to_double(p, "h", c.where); }},
      {"units", [](LineGeometry& o, const Param& p,
                   PropContext& c) { o.units = model::parse_length_unit(p.value, c.where); }},
      real_prop<LineGeometry>("normamps", &LineGeometry::normamps),
      real_prop<LineGeometry>("emergamps", &LineGeometry::emergamps),
      bool_prop<LineGeometry>("reduce", &LineGeometry::reduce),
      no_effect<LineGeometry>("spacing"),
      {"wires",
       [](LineGeometry& o, const Param& p, PropContext& c) {
         o.wires.clear();
         for (const std::string& w : to_words(p)) {
           const std::string wl = to_lower(w);
           if (c.circuit->wiredata.find(wl) == nullptr) {
             throw Error(c.where, "WireData '" + w + "' is not defined");
           }
           o.wires.push_back(wl);
           take_wire_ratings(o, *c.circuit->wiredata.find(wl));
         }
       }},
      {"cncable",
       [](LineGeometry&, const Param&, PropContext& c) {
         throw Error(c.where, "LineGeometry 'cncable' is not supported");
       }},
      {"tscable",
       [](LineGeometry&, const Param&, PropContext& c) {
         throw Error(c.where, "LineGeometry 'tscable' is not supported");
       }},
      no_effect<LineGeometry>("seasons"),
      no_effect<LineGeometry>("ratings"),
      no_effect<LineGeometry>("linetype"),
  };
  return table;
}

}  // namespace gridrl::dss
