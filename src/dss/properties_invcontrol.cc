// Properties of InvControl (dss_capi's InvControl.pas, in its property order): what gridrl runs
// (volt-var, volt-watt, their combination VV_VW on PVSystems) is read; the properties of the
// other functions are accepted where they do nothing while those functions are off, and an
// Error where they would change the result.
#include <cctype>
#include <cmath>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/strings.h"
#include "dss/properties.h"
#include "dss/time_units.h"

namespace gridrl::dss {
namespace {

using model::InvControl;

// One of `names` by OpenDSS's enum lookup: the first that the value (lower case) begins; -1
// for none.
int enum_index(const std::string& value, const std::vector<const char*>& names) {
  const std::string v = to_lower(trim(value));
  if (v.empty()) return -1;
  for (size_t i = 0; i < names.size(); ++i)
    if (v == names[i]) return static_cast<int>(i);
  for (size_t i = 0; i < names.size(); ++i)
    if (istarts_with(names[i], v)) return static_cast<int>(i);
  return -1;
}

std::string listed(const std::vector<const char*>& names) {
  std::string s;
  for (const char* n : names) s += std::string(s.empty() ? "" : ", ") + n;
  return s;
}

[[noreturn]] void unknown_value(const PropContext& c, const char* prop, const Param& p,
                                const std::vector<const char*>& names) {
  throw Error(c.where, c.element + ": unknown " + prop + " '" + p.value + "' (OpenDSS's are " +
                           listed(names) + ")");
}

[[noreturn]] void unsupported_value(const PropContext& c, const char* prop, const Param& p,
                                    const char* supported) {
  throw Error(c.where, c.element + ": " + prop + "=" + p.value +
                           " is not supported by gridrl (supported: " + supported +
                           "; see docs/opendss-support.md)");
}

// An XYCurve reference: lower case, "none" or nothing clears it; an XYCurve that is not
// defined (yet) is an Error here, as OpenDSS needs the curve defined first.
Property<InvControl> curve_ref(const char* name, std::string InvControl::*field) {
  return {name, [name, field](InvControl& o, const Param& p, PropContext& c) {
            const std::string n = to_lower(trim(p.value));
            if (n.empty() || n == "none") {
              o.*field = "";
              return;
            }
            const model::XYCurve* curve = c.circuit->xycurves.find(n);
            if (curve == nullptr) {
              throw Error(c.where, c.element + " " + name + "=" + p.value + ": XYCurve." + n +
                                       " is not defined (define the XYCurve before naming it)");
            }
            if (field == &InvControl::voltwatt_curve) {
              // ValidateXYCurve: a volt-watt curve's watts are within 0..1 pu.
              model::check_curve(*curve);
              for (size_t i = 0; i < model::curve_points(*curve); ++i) {
                if (curve->y[i] < 0.0 || curve->y[i] > 1.0) {
                  throw Error(c.where, c.element + " " + name + "=" + p.value + ": XYCurve." + n +
                                           " has active power values outside 0..1 pu (" +
                                           number_text(curve->y[i]) +
                                           "), which OpenDSS refuses for VOLTWATT");
                }
              }
            }
            o.*field = n;
          }};
}

// A reference to a curve of a function gridrl does not run: must name an XYCurve, no effect.
Property<InvControl> unused_curve_ref(const char* name) {
  return {name, [name](InvControl&, const Param& p, PropContext& c) {
            const std::string n = to_lower(trim(p.value));
            if (n.empty() || n == "none") return;
            if (c.circuit->xycurves.find(n) == nullptr) {
              throw Error(c.where, c.element + " " + name + "=" + p.value + ": XYCurve." + n +
                                       " is not defined (define the XYCurve before naming it)");
            }
          }};
}

// A number of a function gridrl does not run (DRC, AVR, the rate-of-change filters): checked
// to be a number, no effect while that function is off.
Property<InvControl> unused_number(const char* name) {
  return {name,
          [name](InvControl&, const Param& p, PropContext& c) { to_double(p, name, c.where); }};
}

// avgwindowlen: whole seconds, or a whole number ending in h, m or s (IntervalUnits).
int interval_seconds(const Param& p, const char* name, const PropContext& c) {
  std::string v;
  double scale = 1;
  if (!split_time_unit(p.value, &v, &scale)) {
    throw Error(c.where, c.element + " " + name + "=" + p.value +
                             ": the unit can only be h, m or s (s when omitted)");
  }
  double n = 0;
  if (!parse_double_strict(v, &n) || n != std::floor(n) || !(std::fabs(n) < 1e9)) {
    throw Error(c.where, c.element + " " + name + "=" + p.value +
                             ": a whole number (with an optional h, m or s) is needed");
  }
  return static_cast<int>(n) * static_cast<int>(scale);
}

Property<InvControl> unused_interval(const char* name) {
  return {name,
          [name](InvControl&, const Param& p, PropContext& c) { interval_seconds(p, name, c); }};
}

// DERList entries: "PVSystem.name" (PVSystemList: bare names, which it takes as PVSystems).
void set_der_list(InvControl& o, const Param& p, PropContext& c, bool bare_names_are_pv) {
  o.der_list.clear();
  for (const std::string& word : to_words(p)) {
    const std::string w = to_lower(trim(word));
    if (w.empty()) continue;
    const size_t dot = w.find('.');
    std::string cls = dot == std::string::npos ? "" : w.substr(0, dot);
    std::string name = dot == std::string::npos ? w : w.substr(dot + 1);
    if (bare_names_are_pv) {
      cls = "pvsystem";
      name = w;
    }
    if (cls.empty()) {
      throw Error(c.where, c.element + " DERList: '" + word + "' needs its class (PVSystem." +
                               word + "): OpenDSS skips an entry without one and controls nothing");
    }
    if (cls == "storage") {
      throw Error(c.where, c.element + " DERList: '" + word +
                               "': InvControl on Storage is not supported by gridrl (PVSystems "
                               "only)");
    }
    if (cls != "pvsystem") {
      throw Error(c.where, c.element + " DERList: '" + word +
                               "' is neither a PVSystem nor a Storage element");
    }
    o.der_list.push_back(name);
  }
  // OpenDSS makes the list of controlled elements again (its state starts over).
  o.resolved = false;
  o.ders.clear();
}

// RecalcElementData: PF priority is allowed under VOLTWATT (and WATTPF) only; the PVSystems
// of any other mode lose it.
void drop_pf_priority(const InvControl& ic, model::Circuit& circuit) {
  if (ic.mode == InvControl::Mode::kVoltWatt && !ic.vv_vw) return;
  for (const model::InvControlState& s : ic.ders)
    circuit.pvsystems.items()[s.pv].pf_priority = false;
}

}  // namespace

const PropertyTable<InvControl>& invcontrol_properties() {
  static const PropertyTable<InvControl> table = {
      {"derlist",
       [](InvControl& o, const Param& p, PropContext& c) { set_der_list(o, p, c, false); }},
      {"mode",
       [](InvControl& o, const Param& p, PropContext& c) {
         static const std::vector<const char*> names = {
             "voltvar", "voltwatt", "dynamicreaccurr", "wattpf", "wattvar", "avr", "gfm"};
         const int k = enum_index(p.value, names);
         if (k < 0) unknown_value(c, "Mode", p, names);
         if (k > 1) unsupported_value(c, "Mode", p, "VOLTVAR, VOLTWATT, CombiMode=VV_VW");
         o.mode = k == 0 ? InvControl::Mode::kVoltVar : InvControl::Mode::kVoltWatt;
         o.vv_vw = false;  // PropertySideEffects: Mode clears CombiMode
       }},
      {"combimode",
       [](InvControl& o, const Param& p, PropContext& c) {
         static const std::vector<const char*> names = {"vv_vw", "vv_drc"};
         const int k = enum_index(p.value, names);
         if (k < 0) unknown_value(c, "CombiMode", p, names);
         if (k == 1) unsupported_value(c, "CombiMode", p, "VV_VW");
         o.vv_vw = true;
       }},
      curve_ref("vvc_curve1", &InvControl::vvc_curve),
      {"hysteresis_offset",
       [](InvControl&, const Param& p, PropContext& c) {
         const double v = to_double(p, "hysteresis_offset", c.where);
         if (v > 0) {
           throw Error(c.where, c.element + ": hysteresis_offset must be <= 0 (OpenDSS)");
         }
         if (v != 0) {
           throw Error(c.where, c.element + ": hysteresis_offset=" + p.value +
                                    " (a volt-var hysteresis) is not supported by gridrl (only 0)");
         }
       }},
      {"voltage_curvex_ref",
       [](InvControl& o, const Param& p, PropContext& c) {
         static const std::vector<const char*> names = {"rated", "avg", "ravg"};
         const int k = enum_index(p.value, names);
         if (k < 0) unknown_value(c, "voltage_curvex_ref", p, names);
         o.curve_x_ref = static_cast<InvControl::CurveXRef>(k);
       }},
      {"avgwindowlen",
       [](InvControl& o, const Param& p, PropContext& c) {
         o.avg_window_s = interval_seconds(p, "avgwindowlen", c);
       }},
      curve_ref("voltwatt_curve", &InvControl::voltwatt_curve),
      unused_number("dbvmin"),  // DbVMin ... DynReacavgwindowlen: the DRC function's
      unused_number("dbvmax"),
      unused_number("argralowv"),
      unused_number("argrahiv"),
      unused_interval("dynreacavgwindowlen"),
      real_prop<InvControl>("deltaq_factor", &InvControl::delta_q_factor),
      real_prop<InvControl>("voltagechangetolerance", &InvControl::voltage_change_tolerance),
      real_prop<InvControl>("varchangetolerance", &InvControl::var_change_tolerance),
      {"voltwattyaxis",
       [](InvControl& o, const Param& p, PropContext& c) {
         static const std::vector<const char*> names = {"pavailablepu", "pmpppu", "pctpmpppu",
                                                        "kvaratingpu"};
         const int k = enum_index(p.value, names);
         if (k < 0) unknown_value(c, "VoltwattYAxis", p, names);
         o.watt_axis = static_cast<InvControl::WattAxis>(k);
       }},
      {"rateofchangemode",
       [](InvControl&, const Param& p, PropContext& c) {
         static const std::vector<const char*> names = {"inactive", "lpf", "risefall"};
         const int k = enum_index(p.value, names);
         if (k < 0) unknown_value(c, "RateofChangeMode", p, names);
         if (k != 0) unsupported_value(c, "RateofChangeMode", p, "INACTIVE");
       }},
      unused_number("lpftau"),  // the LPF and RISEFALL filters' (RateofChangeMode)
      unused_number("risefalllimit"),
      real_prop<InvControl>("deltap_factor", &InvControl::delta_p_factor),
      bool_prop<InvControl>("eventlog", &InvControl::event_log),
      {"refreactivepower",
       [](InvControl& o, const Param& p, PropContext& c) {
         static const std::vector<const char*> names = {"varaval", "varmax"};
         const int k = enum_index(p.value, names);
         if (k < 0) unknown_value(c, "RefReactivePower", p, names);
         o.ref_var_max = k == 1;
       }},
      real_prop<InvControl>("activepchangetolerance", &InvControl::active_p_change_tolerance),
      {"monvoltagecalc",
       [](InvControl& o, const Param& p, PropContext& c) {
         static const std::vector<const char*> names = {"avg", "max", "min"};
         const int k = enum_index(p.value, names);
         if (k >= 0) {
           o.mon_phase = -1 - k;
           return;
         }
         const int phase = to_int(p, "monVoltageCalc", c.where);
         if (phase < 1) {
           throw Error(c.where, c.element + ": monVoltageCalc=" + p.value +
                                    " must be AVG, MAX, MIN or a phase number (1, 2, ...)");
         }
         o.mon_phase = phase;
       }},
      {"monbus",
       [](InvControl&, const Param& p, PropContext& c) {
         if (!to_words(p).empty()) {
           throw Error(c.where, c.element +
                                    ": monBus (monitoring other buses than the PVSystems' own) "
                                    "is not supported by gridrl");
         }
       }},
      no_effect<InvControl>("monbusesvbase"),  // only with monBus
      {"voltwattch_curve",
       [](InvControl&, const Param& p, PropContext& c) {
         const std::string n = to_lower(trim(p.value));
         if (!n.empty() && n != "none") {
           throw Error(c.where, c.element +
                                    ": voltwattCH_curve (Storage charging) is not supported by "
                                    "gridrl (PVSystems only)");
         }
       }},
      unused_curve_ref("wattpf_curve"),
      unused_curve_ref("wattvar_curve"),
      {"vv_refreactivepower",
       [](InvControl&, const Param&, PropContext& c) {
         throw Error(c.where, c.element +
                                  ": VV_RefReactivePower was removed from OpenDSS; use "
                                  "RefReactivePower");
       }},
      {"pvsystemlist",
       [](InvControl& o, const Param& p, PropContext& c) { set_der_list(o, p, c, true); }},
      unused_number("vsetpoint"),  // AVR's
      {"controlmodel",
       [](InvControl&, const Param& p, PropContext& c) {
         static const std::vector<const char*> names = {"linear", "exponential"};
         int k = enum_index(p.value, names);
         if (k < 0) {
           double v = -1;
           if (parse_double_strict(trim(p.value), &v) && (v == 0 || v == 1))
             k = static_cast<int>(v);
         }
         if (k < 0) unknown_value(c, "ControlModel", p, names);
         if (k != 0) unsupported_value(c, "ControlModel", p, "Linear (0)");
       }},
      no_effect<InvControl>("basefreq"),
      bool_prop<InvControl>("enabled", &model::ElementCommon::enabled),
  };
  return table;
}

void end_invcontrol_edit(InvControl& ic, model::Circuit& circuit, const SourceLocation& where) {
  if (ic.resolved) {
    drop_pf_priority(ic, circuit);
    return;
  }
  // TInvControlObj.RecalcElementData -> MakeDERList: the PVSystems named, or every enabled one
  // there is now; disabled ones are left out.
  ic.ders.clear();
  const std::vector<model::PVSystem>& pvs = circuit.pvsystems.items();
  if (ic.der_list.empty()) {
    for (size_t i = 0; i < pvs.size(); ++i) {
      if (pvs[i].enabled) ic.ders.emplace_back().pv = i;
    }
    if (ic.ders.empty()) {
      throw Error(where, "InvControl." + ic.name +
                             ": no PVSystem to control (its DERList is empty and no enabled "
                             "PVSystem is defined yet; OpenDSS then fails to settle: define the "
                             "PVSystems first)");
    }
  } else {
    for (const std::string& name : ic.der_list) {
      const model::PVSystem* pv = circuit.pvsystems.find(name);
      if (pv == nullptr) {
        throw Error(where, "InvControl." + ic.name + " DERList: PVSystem." + name +
                               " is not defined (define the PVSystems before the InvControl)");
      }
      if (pv->enabled) ic.ders.emplace_back().pv = circuit.pvsystems.position(name);
    }
  }
  ic.resolved = true;
  drop_pf_priority(ic, circuit);
}

}  // namespace gridrl::dss
