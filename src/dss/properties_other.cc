// Properties of Vsource, Capacitor, Reactor, Load, PVSystem, RegControl, CapControl and
// LoadShape, and the data files of shapes and curves.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dss/properties.h"

namespace gridrl::dss {

model::Connection parse_connection(const Param& p, const SourceLocation& where) {
  const std::string v = to_lower(trim(p.value));
  if (v == "wye" || v == "y" || v == "ln" || v == "star") return model::Connection::kWye;
  if (v == "delta" || v == "d" || v == "ll") return model::Connection::kDelta;
  throw Error(where, "unknown connection '" + p.value + "' (use wye or delta)");
}

std::string number_file_path(const std::string& spec, const PropContext& c) {
  std::string path = trim(spec.substr(spec.find('=') + 1));
  for (char& ch : path) {
    if (ch == '\\') ch = '/';
  }
  if (!path.empty() && path[0] != '/') path = c.directory + "/" + path;
  return path;
}

std::vector<std::vector<double>> read_number_rows(const std::string& spec, PropContext& c) {
  const std::string path = number_file_path(spec, c);
  std::error_code ec;
  // Only regular files: /dev/zero or a FIFO would never end.
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error(c.where, "file '" + path + "' named by " + c.element +
                             " does not exist or is not a regular file");
  }
  std::ifstream in(path);
  if (!in) throw Error(c.where, "cannot open file '" + path + "' named by " + c.element);
  std::vector<std::vector<double>> rows;
  std::string line;
  int row = 0;
  while (std::getline(in, line)) {
    ++row;
    rows.emplace_back();
    for (const std::string& w : split(line, " \t\r,")) {
      double v = 0;
      if (!parse_double_strict(w, &v)) {
        throw Error(SourceLocation{path, row},
                    "bad number '" + w + "' in " + c.element + "'s data");
      }
      rows.back().push_back(v);
    }
  }
  if (c.input_digest != nullptr) {
    for (const std::vector<double>& r : rows) c.input_digest->add_doubles(r);
  }
  return rows;
}

std::vector<double> read_number_file(const std::string& spec, PropContext& c) {
  std::vector<double> values;
  for (const std::vector<double>& row : read_number_rows(spec, c)) {
    values.insert(values.end(), row.begin(), row.end());
  }
  return values;
}

std::vector<double> shape_values(const Param& p, const char* what, PropContext& c) {
  const std::string v = trim(p.value);
  if (istarts_with(v, "file") || istarts_with(v, "sngfile") || istarts_with(v, "dblfile")) {
    if (!istarts_with(v, "file")) {
      throw Error(c.where, std::string(what) + ": binary sngfile/dblfile data is not supported");
    }
    return read_number_file(v, c);
  }
  return to_doubles(p, what, c.where);
}

namespace {

using model::Capacitor;
using model::CapControl;
using model::EnergyMeter;
using model::Load;
using model::LoadShape;
using model::Monitor;
using model::PVSystem;
using model::Reactor;
using model::RegControl;
using model::Vsource;

template <class T>
Property<T> bus1_prop() {
  return {"bus1",
          [](T& o, const Param& p, PropContext& c) { o.bus1 = bus_value(p.value, "bus1", c); }};
}
template <class T>
Property<T> bus2_prop() {
  return {"bus2", [](T& o, const Param& p, PropContext& c) {
            o.bus2 = bus_value(p.value, "bus2", c);
            o.bus2_given = true;
          }};
}
template <class T>
Property<T> phases_prop() {
  return {"phases", [](T& o, const Param& p, PropContext& c) {
            const int n = to_int(p, "phases", c.where);
            if (n < 1 || n > 100) throw Error(c.where, "phases must be 1..100");
            o.phases = n;
          }};
}
template <class T>
Property<T> conn_prop() {
  return {"conn",
          [](T& o, const Param& p, PropContext& c) { o.conn = parse_connection(p, c.where); }};
}
template <class T>
Property<T> enabled_prop() {
  return bool_prop<T>("enabled", &model::ElementCommon::enabled);
}

template <class T>
Property<T> vsource_z(const char* name, double Vsource::*field, Vsource::ZSpec spec) {
  return {name, [name, field, spec](T& o, const Param& p, PropContext& c) {
            o.*field = to_double(p, name, c.where);
            o.zspec = spec;
          }};
}

// mult (pmult, csvfile): the values and where they came from, for the load data's messages.
void set_mult(LoadShape& o, const Param& p, const char* what, PropContext& c) {
  o.mult = shape_values(p, what, c);
  const std::string v = trim(p.value);
  o.mult_source = istarts_with(v, "file") ? number_file_path(v, c) : std::string();
}

// A PVSystem property naming an object of another class (DSSObjectReferenceProperty): stored
// in lower case, "none" or nothing clears it, a name that names nothing is an Error here, as
// in OpenDSS ('TShape object "x" not found'), which needs the object defined first.
template <class T>
Property<PVSystem> pv_reference(const char* name, std::string PVSystem::*field,
                                model::ElementList<T> model::Circuit::*list, const char* cls) {
  return {name, [name, field, list, cls](PVSystem& o, const Param& p, PropContext& c) {
            const std::string n = to_lower(trim(p.value));
            if (n.empty() || n == "none") {
              o.*field = "";
              return;
            }
            if ((c.circuit->*list).find(n) == nullptr) {
              throw Error(c.where, c.element + " " + name + "=" + p.value + ": " + cls + "." + n +
                                       " is not defined (define it before naming it)");
            }
            o.*field = n;
          }};
}

// A switch gridrl does not model: "no" is accepted, "yes" is an Error.
template <class T>
Property<T> refused_when_yes(const char* name, const char* why) {
  return {name, [name, why](T&, const Param& p, PropContext& c) {
            if (to_bool(p, name, c.where)) {
              throw Error(c.where, c.element + ": " + name + "=yes is not supported " + why);
            }
          }};
}

}  // namespace

const PropertyTable<Vsource>& vsource_properties() {
  using Z = Vsource::ZSpec;
  static const PropertyTable<Vsource> table = {
      bus1_prop<Vsource>(),
      real_prop<Vsource>("basekv", &Vsource::base_kv),
      real_prop<Vsource>("pu", &Vsource::pu),
      real_prop<Vsource>("angle", &Vsource::angle_deg),
      real_prop<Vsource>("frequency", &Vsource::frequency_hz),
      phases_prop<Vsource>(),
      vsource_z<Vsource>("mvasc3", &Vsource::mvasc3, Z::kMvasc),
      vsource_z<Vsource>("mvasc1", &Vsource::mvasc1, Z::kMvasc),
      real_prop<Vsource>("x1r1", &Vsource::x1r1),
      real_prop<Vsource>("x0r0", &Vsource::x0r0),
      vsource_z<Vsource>("isc3", &Vsource::isc3_a, Z::kIsc),
      vsource_z<Vsource>("isc1", &Vsource::isc1_a, Z::kIsc),
      vsource_z<Vsource>("r1", &Vsource::r1_ohm, Z::kOhms),
      vsource_z<Vsource>("x1", &Vsource::x1_ohm, Z::kOhms),
      vsource_z<Vsource>("r0", &Vsource::r0_ohm, Z::kOhms),
      vsource_z<Vsource>("x0", &Vsource::x0_ohm, Z::kOhms),
      no_effect<Vsource>("scantype"),
      no_effect<Vsource>("sequence"),
      bus2_prop<Vsource>(),
      {"z1",
       [](Vsource& o, const Param& p, PropContext& c) {
         const std::vector<double> v = to_doubles(p, "z1", c.where);
         if (v.size() != 2) throw Error(c.where, "z1 needs [R X]");
         o.r1_ohm = v[0];
         o.x1_ohm = v[1];
         o.zspec = Z::kOhms;
       }},
      {"z0",
       [](Vsource& o, const Param& p, PropContext& c) {
         const std::vector<double> v = to_doubles(p, "z0", c.where);
         if (v.size() != 2) throw Error(c.where, "z0 needs [R X]");
         o.r0_ohm = v[0];
         o.x0_ohm = v[1];
         o.zspec = Z::kOhms;
       }},
      {"z2",
       [](Vsource&, const Param&, PropContext& c) {
         throw Error(c.where,
                     "Vsource z2 (a negative-sequence impedance unlike z1) is not "
                     "supported");
       }},
      {"puz1",
       [](Vsource&, const Param&, PropContext& c) {
         throw Error(c.where, "Vsource puZ1 is not supported; give R1/X1 in ohms");
       }},
      {"puz0",
       [](Vsource&, const Param&, PropContext& c) {
         throw Error(c.where, "Vsource puZ0 is not supported; give R0/X0 in ohms");
       }},
      no_effect<Vsource>("puz2"),
      real_prop<Vsource>("basemva", &Vsource::base_mva),
      no_effect<Vsource>("yearly"),
      no_effect<Vsource>("daily"),
      no_effect<Vsource>("duty"),
      no_effect<Vsource>("model"),
      no_effect<Vsource>("puzideal"),
      no_effect<Vsource>("spectrum"),
      no_effect<Vsource>("basefreq"),
      enabled_prop<Vsource>(),
  };
  return table;
}

const PropertyTable<Capacitor>& capacitor_properties() {
  static const PropertyTable<Capacitor> table = {
      bus1_prop<Capacitor>(),
      bus2_prop<Capacitor>(),
      phases_prop<Capacitor>(),
      {"kvar",
       [](Capacitor& o, const Param& p, PropContext& c) {
         o.kvar = to_doubles(p, "kvar", c.where);
         if (o.kvar.empty()) throw Error(c.where, "kvar needs a value");
         o.numsteps = static_cast<int>(o.kvar.size());
         o.states.assign(o.kvar.size(), 1);
         o.r_ohm.resize(o.kvar.size(), o.r_ohm.empty() ? 0.0 : o.r_ohm.back());
         o.xl_ohm.resize(o.kvar.size(), o.xl_ohm.empty() ? 0.0 : o.xl_ohm.back());
         o.cuf_given = false;
       }},
      real_prop<Capacitor>("kv", &Capacitor::kv),
      conn_prop<Capacitor>(),
      {"cmatrix",
       [](Capacitor&, const Param&, PropContext& c) {
         throw Error(c.where, "Capacitor cmatrix is not supported; use kvar/kv or cuf");
       }},
      {"cuf",
       [](Capacitor& o, const Param& p, PropContext& c) {
         o.cuf = to_doubles(p, "cuf", c.where);
         o.numsteps = static_cast<int>(o.cuf.size());
         o.states.assign(o.cuf.size(), 1);
         o.r_ohm.resize(o.cuf.size(), 0.0);
         o.xl_ohm.resize(o.cuf.size(), 0.0);
         o.cuf_given = true;
       }},
      {"r",
       [](Capacitor& o, const Param& p, PropContext& c) { o.r_ohm = to_doubles(p, "r", c.where); }},
      {"xl", [](Capacitor& o, const Param& p,
                PropContext& c) { o.xl_ohm = to_doubles(p, "xl", c.where); }},
      no_effect<Capacitor>("harm"),
      {"numsteps",
       [](Capacitor& o, const Param& p, PropContext& c) {
         const int n = to_int(p, "numsteps", c.where);
         if (n < 1 || n > 1000) throw Error(c.where, "numsteps must be 1..1000");
         const double total = o.kvar.empty() ? 0 : o.kvar[0] * static_cast<double>(o.kvar.size());
         o.numsteps = n;
         o.kvar.assign(static_cast<size_t>(n), total / n);
         o.states.assign(static_cast<size_t>(n), 1);
         o.r_ohm.resize(static_cast<size_t>(n), 0.0);
         o.xl_ohm.resize(static_cast<size_t>(n), 0.0);
       }},
      {"states",
       [](Capacitor& o, const Param& p, PropContext& c) {
         const std::vector<double> v = to_doubles(p, "states", c.where);
         for (size_t k = 0; k < v.size() && k < o.states.size(); ++k) o.states[k] = v[k] != 0;
       }},
      no_effect<Capacitor>("normamps"),
      no_effect<Capacitor>("emergamps"),
      no_effect<Capacitor>("faultrate"),
      no_effect<Capacitor>("pctperm"),
      no_effect<Capacitor>("repair"),
      no_effect<Capacitor>("basefreq"),
      enabled_prop<Capacitor>(),
  };
  return table;
}

const PropertyTable<Reactor>& reactor_properties() {
  static const PropertyTable<Reactor> table = {
      bus1_prop<Reactor>(),
      bus2_prop<Reactor>(),
      phases_prop<Reactor>(),
      real_prop<Reactor>("kvar", &Reactor::kvar),
      real_prop<Reactor>("kv", &Reactor::kv),
      conn_prop<Reactor>(),
      {"rmatrix",
       [](Reactor&, const Param&, PropContext& c) {
         throw Error(c.where, "Reactor rmatrix/xmatrix is not supported; use R and X");
       }},
      {"xmatrix",
       [](Reactor&, const Param&, PropContext& c) {
         throw Error(c.where, "Reactor rmatrix/xmatrix is not supported; use R and X");
       }},
      bool_prop<Reactor>("parallel", &Reactor::parallel),
      {"r",
       [](Reactor& o, const Param& p, PropContext& c) {
         o.r_ohm = to_double(p, "r", c.where);
         o.rx_given = true;
       }},
      {"x",
       [](Reactor& o, const Param& p, PropContext& c) {
         o.x_ohm = to_double(p, "x", c.where);
         o.rx_given = true;
       }},
      {"rp", [](Reactor&, const Param&,
                PropContext& c) { throw Error(c.where, "Reactor Rp is not supported"); }},
      no_effect<Reactor>("z1"),
      no_effect<Reactor>("z2"),
      no_effect<Reactor>("z0"),
      no_effect<Reactor>("z"),
      no_effect<Reactor>("rcurve"),
      no_effect<Reactor>("lcurve"),
      no_effect<Reactor>("lmh"),
      no_effect<Reactor>("normamps"),
      no_effect<Reactor>("emergamps"),
      no_effect<Reactor>("faultrate"),
      no_effect<Reactor>("pctperm"),
      no_effect<Reactor>("repair"),
      no_effect<Reactor>("basefreq"),
      enabled_prop<Reactor>(),
  };
  return table;
}

const PropertyTable<Load>& load_properties() {
  static const PropertyTable<Load> table = {
      phases_prop<Load>(),
      bus1_prop<Load>(),
      real_prop<Load>("kv", &Load::kv),
      {"kw",
       [](Load& o, const Param& p, PropContext& c) {
         o.kw = to_double(p, "kw", c.where);
         o.spec = Load::Spec::kKwPf;  // OpenDSS: kW always returns to the kW-pf pair
       }},
      {"pf",
       [](Load& o, const Param& p, PropContext& c) {
         const double pf = to_double(p, "pf", c.where);
         if (pf == 0 || std::fabs(pf) > 1) throw Error(c.where, "pf must be in [-1, 1], not 0");
         o.pf = pf;  // does not change which pair defines the load
         o.pf_given = true;
       }},
      {"model",
       [](Load& o, const Param& p, PropContext& c) {
         const int m = to_int(p, "model", c.where);
         if (m != 1 && m != 2 && m != 4 && m != 5) {
           throw Error(c.where, "Load model=" + p.value + " on " + c.element +
                                    " is not supported (supported: 1 const PQ, 2 const Z, 4 "
                                    "exponential, 5 const |I|)");
         }
         o.model = m;
       }},
      text_prop<Load>("yearly", &Load::yearly),
      {"daily",
       [](Load& o, const Param& p, PropContext&) {
         o.daily = to_lower(p.value);
         // OpenDSS: a load without a yearly shape follows the daily one in yearly runs.
         if (trim(o.yearly).empty()) o.yearly = o.daily;
       }},
      text_prop<Load>("duty", &Load::duty),
      text_prop<Load>("growth", &Load::growth),
      conn_prop<Load>(),
      {"kvar",
       [](Load& o, const Param& p, PropContext& c) {
         o.kvar = to_double(p, "kvar", c.where);
         o.spec = Load::Spec::kKwKvar;
         o.pf_given = false;  // as OpenDSS's kvar clears PFSpecified
       }},
      no_effect<Load>("rneut"),
      no_effect<Load>("xneut"),
      {"status",
       [](Load& o, const Param& p, PropContext& c) {
         const std::string v = to_lower(trim(p.value));
         if (!v.empty() && std::string("variable").rfind(v, 0) == 0)
           o.status = Load::Status::kVariable;
         else if (!v.empty() && std::string("fixed").rfind(v, 0) == 0)
           o.status = Load::Status::kFixed;
         else if (!v.empty() && std::string("exempt").rfind(v, 0) == 0)
           o.status = Load::Status::kExempt;
         else
           throw Error(c.where, "Load status=" + p.value + " on " + c.element +
                                    " (expected variable, fixed or exempt)");
       }},
      no_effect<Load>("class"),
      real_prop<Load>("vminpu", &Load::vminpu),
      real_prop<Load>("vmaxpu", &Load::vmaxpu),
      real_prop<Load>("vminnorm", &Load::vmin_normal),
      real_prop<Load>("vminemerg", &Load::vmin_emerg),
      no_effect<Load>("xfkva"),
      no_effect<Load>("allocationfactor"),
      {"kva",
       [](Load& o, const Param& p, PropContext& c) {
         o.kva = to_double(p, "kva", c.where);
         o.spec = Load::Spec::kKvaPf;
       }},
      real_prop<Load>("%mean", &Load::pct_mean),
      real_prop<Load>("%stddev", &Load::pct_std),
      real_prop<Load>("cvrwatts", &Load::cvr_watts),
      real_prop<Load>("cvrvars", &Load::cvr_vars),
      no_effect<Load>("kwh"),
      no_effect<Load>("kwhdays"),
      no_effect<Load>("cfactor"),
      no_effect<Load>("cvrcurve"),
      no_effect<Load>("numcust"),
      {"zipv",
       [](Load&, const Param&, PropContext& c) {
         throw Error(c.where, "Load ZIPV (model 8) is not supported");
       }},
      no_effect<Load>("%seriesrl"),
      no_effect<Load>("relweight"),
      real_prop<Load>("vlowpu", &Load::vlowpu),
      no_effect<Load>("puxharm"),
      no_effect<Load>("xrharm"),
      no_effect<Load>("spectrum"),
      no_effect<Load>("basefreq"),
      enabled_prop<Load>(),
  };
  return table;
}

const PropertyTable<PVSystem>& pvsystem_properties() {
  using model::Circuit;
  static const PropertyTable<PVSystem> table = {
      phases_prop<PVSystem>(),
      bus1_prop<PVSystem>(),
      real_prop<PVSystem>("kv", &PVSystem::kv),
      real_prop<PVSystem>("irradiance", &PVSystem::irradiance),
      real_prop<PVSystem>("pmpp", &PVSystem::pmpp),
      {"%pmpp", [](PVSystem& o, const Param& p,
                   PropContext& c) { o.pu_pmpp = to_double(p, "%pmpp", c.where) / 100.0; }},
      real_prop<PVSystem>("temperature", &PVSystem::temperature_c),
      {"pf",
       [](PVSystem& o, const Param& p, PropContext& c) {
         o.pf = to_double(p, "pf", c.where);
         o.kvar_given = false;
       }},
      conn_prop<PVSystem>(),
      {"kvar",
       [](PVSystem& o, const Param& p, PropContext& c) {
         o.kvar = to_double(p, "kvar", c.where);
         o.kvar_given = true;
       }},
      {"kva",
       [](PVSystem& o, const Param& p, PropContext& c) {
         o.kva = to_double(p, "kva", c.where);
         // TPVsystemObj.PropertySideEffects: the kvar limits follow kVA until given.
         if (!o.kvar_max_given) o.kvar_max = o.kva;
         if (!o.kvar_max_given && !o.kvar_max_abs_given) o.kvar_max_abs = o.kva;
       }},
      real_prop<PVSystem>("%cutin", &PVSystem::pct_cutin),
      real_prop<PVSystem>("%cutout", &PVSystem::pct_cutout),
      pv_reference<model::XYCurve>("effcurve", &PVSystem::eff_curve, &Circuit::xycurves, "XYCurve"),
      pv_reference<model::XYCurve>("p-tcurve", &PVSystem::p_t_curve, &Circuit::xycurves, "XYCurve"),
      no_effect<PVSystem>("%r"),  // harmonics and dynamics only
      no_effect<PVSystem>("%x"),
      int_prop<PVSystem>("model", &PVSystem::model),
      real_prop<PVSystem>("vminpu", &PVSystem::vminpu),
      real_prop<PVSystem>("vmaxpu", &PVSystem::vmaxpu),
      refused_when_yes<PVSystem>("balanced", "(it solves with the positive-sequence voltage only)"),
      refused_when_yes<PVSystem>("limitcurrent", "(a current-limited model)"),
      pv_reference<model::LoadShape>("yearly", &PVSystem::yearly, &Circuit::loadshapes,
                                     "LoadShape"),
      pv_reference<model::LoadShape>("daily", &PVSystem::daily, &Circuit::loadshapes, "LoadShape"),
      pv_reference<model::LoadShape>("duty", &PVSystem::duty, &Circuit::loadshapes, "LoadShape"),
      pv_reference<model::TShape>("tyearly", &PVSystem::tyearly, &Circuit::tshapes, "TShape"),
      pv_reference<model::TShape>("tdaily", &PVSystem::tdaily, &Circuit::tshapes, "TShape"),
      pv_reference<model::TShape>("tduty", &PVSystem::tduty, &Circuit::tshapes, "TShape"),
      no_effect<PVSystem>("class"),
      {"usermodel",
       [](PVSystem&, const Param& p, PropContext& c) {
         if (!trim(p.value).empty()) {
           throw Error(c.where, c.element + ": UserModel (a user-written DLL) is not supported");
         }
       }},
      no_effect<PVSystem>("userdata"),
      no_effect<PVSystem>("debugtrace"),
      bool_prop<PVSystem>("varfollowinverter", &PVSystem::var_follow_inverter),
      {"dutystart",
       [](PVSystem& o, const Param& p, PropContext& c) {
         const double h = to_double(p, "dutystart", c.where);
         if (!(h >= 0)) throw Error(c.where, c.element + ": DutyStart must be >= 0 hours");
         o.duty_start_h = h;
       }},
      bool_prop<PVSystem>("wattpriority", &PVSystem::watt_priority),
      bool_prop<PVSystem>("pfpriority", &PVSystem::pf_priority),
      real_prop<PVSystem>("%pminnovars", &PVSystem::pct_pmin_no_vars),
      real_prop<PVSystem>("%pminkvarmax", &PVSystem::pct_pmin_kvar_max),
      {"kvarmax",
       [](PVSystem& o, const Param& p, PropContext& c) {
         o.kvar_max = std::fabs(to_double(p, "kvarmax", c.where));
         o.kvar_max_given = true;
         if (!o.kvar_max_abs_given) o.kvar_max_abs = o.kvar_max;
       }},
      {"kvarmaxabs",
       [](PVSystem& o, const Param& p, PropContext& c) {
         o.kvar_max_abs = std::fabs(to_double(p, "kvarmaxabs", c.where));
         o.kvar_max_abs_given = true;
       }},
      {"kvdc",  // kVDC ... AmpLimitGain: dynamics only (kVDC is a state variable)
       [](PVSystem& o, const Param& p, PropContext& c) {
         o.rated_vdc_v = 1000.0 * to_double(p, "kvdc", c.where);
       }},
      no_effect<PVSystem>("kp"),
      no_effect<PVSystem>("pitol"),
      no_effect<PVSystem>("safevoltage"),
      no_effect<PVSystem>("safemode"),
      {"dynamiceq",
       [](PVSystem& o, const Param& p, PropContext&) { o.dynamic_eq = to_lower(trim(p.value)); }},
      no_effect<PVSystem>("dynout"),
      {"controlmode",
       [](PVSystem&, const Param& p, PropContext& c) {
         const std::string v = to_lower(trim(p.value));
         if (v == "gfm") {
           throw Error(c.where, c.element +
                                    ": ControlMode=GFM (grid forming) is not supported; GFL is "
                                    "the default");
         }
         if (v != "gfl") throw Error(c.where, c.element + ": ControlMode must be GFL or GFM");
       }},
      no_effect<PVSystem>("amplimit"),
      no_effect<PVSystem>("amplimitgain"),
      no_effect<PVSystem>("spectrum"),
      no_effect<PVSystem>("basefreq"),
      enabled_prop<PVSystem>(),
  };
  return table;
}

const PropertyTable<RegControl>& regcontrol_properties() {
  static const PropertyTable<RegControl> table = {
      text_prop<RegControl>("transformer", &RegControl::transformer),
      int_prop<RegControl>("winding", &RegControl::winding),
      real_prop<RegControl>("vreg", &RegControl::vreg),
      real_prop<RegControl>("band", &RegControl::band),
      {"ptratio",
       [](RegControl& o, const Param& p, PropContext& c) {
         // As OpenDSS, setting ptratio also resets remoteptratio to it.
         o.ptratio = to_double(p, "ptratio", c.where);
         o.remote_ptratio = o.ptratio;
       }},
      real_prop<RegControl>("ctprim", &RegControl::ctprim),
      real_prop<RegControl>("r", &RegControl::r),
      real_prop<RegControl>("x", &RegControl::x),
      {"bus", [](RegControl& o, const Param& p, PropContext&) { o.bus = to_lower(trim(p.value)); }},
      real_prop<RegControl>("delay", &RegControl::delay_s),
      bool_prop<RegControl>("reversible", &RegControl::reversible),
      real_prop<RegControl>("revvreg", &RegControl::rev_vreg),
      real_prop<RegControl>("revband", &RegControl::rev_band),
      real_prop<RegControl>("revr", &RegControl::rev_r),
      real_prop<RegControl>("revx", &RegControl::rev_x),
      real_prop<RegControl>("tapdelay", &RegControl::tap_delay_s),
      no_effect<RegControl>("debugtrace"),
      int_prop<RegControl>("maxtapchange", &RegControl::max_tap_change),
      bool_prop<RegControl>("inversetime", &RegControl::inverse_time),
      int_prop<RegControl>("tapwinding", &RegControl::tap_winding),
      real_prop<RegControl>("vlimit", &RegControl::vlimit),
      {"ptphase",
       [](RegControl& o, const Param& p, PropContext& c) {
         const std::string v = to_lower(trim(p.value));
         if (v == "max") {
           o.pt_phase = -1;
         } else if (v == "min") {
           o.pt_phase = -2;
         } else {
           o.pt_phase = to_int(p, "ptphase", c.where);
         }
       }},
      real_prop<RegControl>("revthreshold", &RegControl::rev_threshold_kw),
      real_prop<RegControl>("revdelay", &RegControl::rev_delay_s),
      bool_prop<RegControl>("revneutral", &RegControl::rev_neutral),
      no_effect<RegControl>("eventlog"),
      real_prop<RegControl>("remoteptratio", &RegControl::remote_ptratio),
      {"tapnum",
       [](RegControl&, const Param&, PropContext& c) {
         throw Error(c.where, "RegControl TapNum is not supported; set the transformer's Tap");
       }},
      no_effect<RegControl>("reset"),
      real_prop<RegControl>("ldc_z", &RegControl::ldc_z),
      real_prop<RegControl>("rev_z", &RegControl::rev_ldc_z),
      bool_prop<RegControl>("cogen", &RegControl::cogen),
      no_effect<RegControl>("basefreq"),
      enabled_prop<RegControl>(),
  };
  return table;
}

const PropertyTable<Monitor>& monitor_properties() {
  static const PropertyTable<Monitor> table = {
      {"element",
       [](Monitor& o, const Param& p, PropContext&) { o.element = to_lower(trim(p.value)); }},
      int_prop<Monitor>("terminal", &Monitor::terminal),
      {"mode",
       [](Monitor& o, const Param& p, PropContext& c) {
         const int m = to_int(p, "mode", c.where);
         const int base = m & Monitor::kBaseModeBits;
         const bool known = base == 0 || base == 1 || base == 2 || base == 3 || base == 6 ||
                            base == 9 || base == 11;
         if (m < 0 || m > 127 || !known) {
           throw Error(c.where, "Monitor mode=" + p.value + " on " + c.element +
                                    " is not supported (0 voltages and currents, 1 powers, 2 "
                                    "taps, 3 state variables, 6 capacitor steps, 9 losses, 11 "
                                    "every terminal's voltages and currents; plus 16 "
                                    "sequences, 32 magnitudes, 64 one pair or 96 one number)");
         }
         o.mode = m;
       }},
      {"action",
       [](Monitor&, const Param& p, PropContext& c) {
         throw Error(c.where, "Monitor action=" + p.value + " on " + c.element +
                                  " is not supported (gridrl solve --monitors DIR writes every "
                                  "monitor after the run)");
       }},
      bool_prop<Monitor>("residual", &Monitor::residual),
      bool_prop<Monitor>("vipolar", &Monitor::vi_polar),
      bool_prop<Monitor>("ppolar", &Monitor::p_polar),
      no_effect<Monitor>("basefreq"),
      enabled_prop<Monitor>(),
  };
  return table;
}

namespace {

// The metered element must exist when the meter names it (OpenDSS's object reference) and be
// a line or a transformer (a power-delivery branch).
void set_metered_element(EnergyMeter& o, const Param& p, PropContext& c) {
  const std::string e = to_lower(trim(p.value));
  const size_t dot = e.find('.');
  const std::string kind = e.substr(0, dot),
                    name = dot == std::string::npos ? "" : e.substr(dot + 1);
  const bool exists = (kind == "line" && c.circuit->lines.find(name) != nullptr) ||
                      (kind == "transformer" && c.circuit->transformers.find(name) != nullptr);
  if (!exists) {
    if (kind == "line" || kind == "transformer") {
      throw Error(c.where, c.element + ": element '" + p.value +
                               "' does not exist (define it "
                               "before the meter)");
    }
    throw Error(c.where, c.element + ": element '" + p.value +
                             "' is not supported (gridrl meters a Line or a Transformer)");
  }
  o.element = e;
}

void set_meter_options(EnergyMeter& o, const Param& p, PropContext& c) {
  for (const std::string& w : to_words(p)) {
    switch (std::tolower(static_cast<unsigned char>(w.empty() ? ' ' : w[0]))) {
      case 'e':
        o.excess = true;
        break;
      case 't':
        o.excess = false;
        break;
      case 'r':
        o.radial = true;
        break;
      case 'm':
        o.radial = false;
        break;
      case 'c':
        o.voltage_ue_only = false;
        break;
      case 'v':
        o.voltage_ue_only = true;
        break;
      default:
        throw Error(c.where, c.element + ": option '" + w +
                                 "' (expected Excess/Total, Radial/Mesh, Combined/Voltage)");
    }
  }
}

}  // namespace

const PropertyTable<EnergyMeter>& energymeter_properties() {
  static const PropertyTable<EnergyMeter> table = {
      {"element", set_metered_element},
      int_prop<EnergyMeter>("terminal", &EnergyMeter::terminal),
      {"action",
       [](EnergyMeter& o, const Param& p, PropContext& c) {
         const std::string a = to_lower(trim(p.value));
         if (!a.empty() && (a[0] == 'c' || a[0] == 'r')) {  // Clear (Reset in OpenDSS's help)
           ++o.clears;
           return;
         }
         throw Error(c.where, c.element + ": action=" + p.value +
                                  " is not supported (clear is; gridrl solve --meters DIR "
                                  "writes the registers after the run)");
       }},
      {"option", set_meter_options},
      real_prop<EnergyMeter>("kvanormal", &EnergyMeter::kva_normal),
      real_prop<EnergyMeter>("kvaemerg", &EnergyMeter::kva_emerg),
      no_effect<EnergyMeter>("peakcurrent"),  // load allocation
      {"zonelist",
       [](EnergyMeter&, const Param&, PropContext& c) {
         throw Error(c.where, c.element +
                                  ": zonelist is not supported (the zone is everything "
                                  "downstream of the metered terminal)");
       }},
      bool_prop<EnergyMeter>("localonly", &EnergyMeter::local_only),
      no_effect<EnergyMeter>("mask"),  // totals across meters only
      bool_prop<EnergyMeter>("losses", &EnergyMeter::losses),
      bool_prop<EnergyMeter>("linelosses", &EnergyMeter::line_losses),
      bool_prop<EnergyMeter>("xfmrlosses", &EnergyMeter::xfmr_losses),
      bool_prop<EnergyMeter>("seqlosses", &EnergyMeter::seq_losses),
      bool_prop<EnergyMeter>("3phaselosses", &EnergyMeter::three_phase_losses),
      bool_prop<EnergyMeter>("vbaselosses", &EnergyMeter::vbase_losses),
      no_effect<EnergyMeter>("phasevoltagereport"),  // a report file, no register
      no_effect<EnergyMeter>("int_rate"),            // reliability
      no_effect<EnergyMeter>("int_duration"),
      no_effect<EnergyMeter>("saifi"),  // read-only in OpenDSS
      no_effect<EnergyMeter>("saifikw"),
      no_effect<EnergyMeter>("saidi"),
      no_effect<EnergyMeter>("caidi"),
      no_effect<EnergyMeter>("custinterrupts"),
      no_effect<EnergyMeter>("basefreq"),
      enabled_prop<EnergyMeter>(),
  };
  return table;
}

const PropertyTable<CapControl>& capcontrol_properties() {
  static const PropertyTable<CapControl> table = {
      text_prop<CapControl>("element", &CapControl::element),
      int_prop<CapControl>("terminal", &CapControl::terminal),
      text_prop<CapControl>("capacitor", &CapControl::capacitor),
      {"type",
       [](CapControl& o, const Param& p, PropContext& c) {
         const std::string v = to_lower(trim(p.value));
         using T = CapControl::Type;
         if (istarts_with(v, "c"))
           o.type = T::kCurrent;
         else if (istarts_with(v, "v"))
           o.type = T::kVoltage;
         else if (istarts_with(v, "k"))
           o.type = T::kKvar;
         else if (istarts_with(v, "p"))
           o.type = T::kPf;
         else if (istarts_with(v, "t"))
           o.type = T::kTime;
         else
           throw Error(c.where, "unknown CapControl type '" + p.value + "'");
       }},
      real_prop<CapControl>("ptratio", &CapControl::ptratio),
      real_prop<CapControl>("ctratio", &CapControl::ctratio),
      real_prop<CapControl>("onsetting", &CapControl::on_setting),
      real_prop<CapControl>("offsetting", &CapControl::off_setting),
      real_prop<CapControl>("delay", &CapControl::delay_s),
      bool_prop<CapControl>("voltoverride", &CapControl::volt_override),
      real_prop<CapControl>("vmax", &CapControl::vmax),
      real_prop<CapControl>("vmin", &CapControl::vmin),
      real_prop<CapControl>("delayoff", &CapControl::delay_off_s),
      real_prop<CapControl>("deadtime", &CapControl::dead_time_s),
      int_prop<CapControl>("ctphase", &CapControl::ct_phase),
      int_prop<CapControl>("ptphase", &CapControl::pt_phase),
      no_effect<CapControl>("vbus"),
      no_effect<CapControl>("eventlog"),
      no_effect<CapControl>("usermodel"),
      no_effect<CapControl>("userdata"),
      no_effect<CapControl>("pctminkvar"),
      no_effect<CapControl>("reset"),
      no_effect<CapControl>("basefreq"),
      enabled_prop<CapControl>(),
  };
  return table;
}

const PropertyTable<LoadShape>& loadshape_properties() {
  static const PropertyTable<LoadShape> table = {
      int_prop<LoadShape>("npts", &LoadShape::npts),
      real_prop<LoadShape>("interval", &LoadShape::interval_h),
      {"mult", [](LoadShape& o, const Param& p, PropContext& c) { set_mult(o, p, "mult", c); }},
      {"hour",
       [](LoadShape& o, const Param& p, PropContext& c) {
         o.hours = shape_values(p, "hour", c);
         o.interval_h = 0;  // OpenDSS: hour= makes the interval variable
       }},
      no_effect<LoadShape>("mean"),
      no_effect<LoadShape>("stddev"),
      {"csvfile",
       [](LoadShape& o, const Param& p, PropContext& c) {
         Param file = p;
         file.value = "file=" + p.value;
         set_mult(o, file, "csvfile", c);
       }},
      {"sngfile",
       [](LoadShape&, const Param&, PropContext& c) {
         throw Error(c.where, "LoadShape sngfile (binary) is not supported");
       }},
      {"dblfile",
       [](LoadShape&, const Param&, PropContext& c) {
         throw Error(c.where, "LoadShape dblfile (binary) is not supported");
       }},
      {"action",
       [](LoadShape& o, const Param& p, PropContext& c) {
         const std::string v = to_lower(trim(p.value));
         if (istarts_with("normalize", v) && !v.empty()) {
           model::normalize_shape(&o);
         } else if (!(istarts_with("dblsave", v) || istarts_with("sngsave", v)) || v.empty()) {
           throw Error(c.where, "LoadShape action=" + p.value + " on " + c.element +
                                    " is not supported (normalize; dblsave and sngsave are "
                                    "accepted and write nothing)");
         }
       }},
      {"qmult",
       [](LoadShape& o, const Param& p, PropContext& c) { o.qmult = shape_values(p, "qmult", c); }},
      bool_prop<LoadShape>("useactual", &LoadShape::use_actual),
      no_effect<LoadShape>("pmax"),
      no_effect<LoadShape>("qmax"),
      {"sinterval",
       [](LoadShape& o, const Param& p, PropContext& c) {
         o.interval_h = to_double(p, "sinterval", c.where) / 3600.0;
       }},
      {"minterval",
       [](LoadShape& o, const Param& p, PropContext& c) {
         o.interval_h = to_double(p, "minterval", c.where) / 60.0;
       }},
      real_prop<LoadShape>("pbase", &LoadShape::pbase),
      real_prop<LoadShape>("qbase", &LoadShape::qbase),
      {"pmult", [](LoadShape& o, const Param& p, PropContext& c) { set_mult(o, p, "pmult", c); }},
      no_effect<LoadShape>("pqcsvfile"),
      no_effect<LoadShape>("memorymapping"),
  };
  return table;
}

}  // namespace gridrl::dss
