// Properties of Transformer and XfmrCode, with OpenDSS's order-dependent side effects
// (windings= resets windings, kVA on winding 1 propagates, arrays leave the last winding
// active, %loadloss splits over windings 1 and 2).
#include <algorithm>
#include <cmath>

#include "dss/properties.h"

namespace gridrl::dss {
namespace {

using model::Transformer;
using model::Winding;

Winding& active(Transformer& t) { return t.windings[static_cast<size_t>(t.active_winding)]; }

void set_num_windings(Transformer& t, int n, const SourceLocation& where) {
  if (n < 2 || n > 10) throw Error(where, "windings must be 2..10");
  const size_t old_pairs = t.xsc.size();
  t.windings.assign(static_cast<size_t>(n), Winding{});
  const size_t pairs = static_cast<size_t>(n * (n - 1) / 2);
  t.xsc.resize(pairs);
  for (size_t k = old_pairs; k < pairs; ++k) t.xsc[k] = 30.0;
  t.active_winding = 0;
}

// Array properties set one value per winding and leave the last winding active.
template <class Fn>
Property<Transformer> per_winding_array(const char* name, Fn set_one) {
  return {name, [name, set_one](Transformer& t, const Param& p, PropContext& c) {
            const std::vector<std::string> words = to_words(p);
            const size_t n = std::min(words.size(), t.windings.size());
            for (size_t k = 0; k < n; ++k) {
              Param one;
              one.value = words[k];
              set_one(t, t.windings[k], k, one, c);
            }
            (void)name;
            t.active_winding = static_cast<int>(t.windings.size()) - 1;
          }};
}

Property<Transformer> winding_real(const char* name, double Winding::*field) {
  return {name, [name, field](Transformer& t, const Param& p, PropContext& c) {
            active(t).*field = to_double(p, name, c.where);
          }};
}

Property<Transformer> reactance(const char* name, double Transformer::*field) {
  return {name, [name, field](Transformer& t, const Param& p, PropContext& c) {
            double v = to_double(p, name, c.where);
            if (v == 0.0) {  // OpenDSS puts the default back for a zero reactance
              v = field == &Transformer::xhl ? 7.0 : (field == &Transformer::xht ? 35.0 : 30.0);
            }
            t.*field = v;
            c.transformer_x_named = true;
          }};
}

// OpenDSS sets the ratings back to 1.1 and 1.5 x winding 1's kVA whenever that is given.
void default_ratings(Transformer& t) { t.norm_hkva = t.emerg_hkva = -1; }

void set_kva(Transformer& t, double kva) {
  active(t).kva = kva;
  if (t.active_winding == 0) {
    default_ratings(t);
    for (Winding& w : t.windings) w.kva = kva;
  } else if (t.windings.size() == 2) {
    t.windings[0].kva = kva;
  }
}

void fetch_xfmrcode(Transformer& t, const std::string& code_name, PropContext& c) {
  const model::XfmrCode* code = c.circuit->xfmrcodes.find(code_name);
  if (code == nullptr) {
    throw Error(c.where, "XfmrCode '" + code_name + "' used by " + c.element + " is not defined");
  }
  std::vector<model::BusConnection> buses;
  for (const Winding& w : t.windings) buses.push_back(w.bus);
  const std::string name = t.name;
  const SourceLocation at = t.defined_at;
  const bool sub = t.sub;
  const std::string bank = t.bank;
  static_cast<Transformer&>(t) = static_cast<const Transformer&>(*code);
  t.name = name;
  t.defined_at = at;
  t.sub = sub;
  t.bank = bank;
  t.xfmrcode = code_name;
  for (size_t k = 0; k < t.windings.size() && k < buses.size(); ++k) t.windings[k].bus = buses[k];
  // The code replaces the reactances named earlier in this edit; its XSC already holds its own.
  c.transformer_x_named = false;
}

PropertyTable<Transformer> make_table(bool is_code) {
  PropertyTable<Transformer> table = {
      {"phases",
       [](Transformer& t, const Param& p, PropContext& c) {
         const int n = to_int(p, "phases", c.where);
         if (n < 1 || n > 100) throw Error(c.where, "phases must be 1..100");
         t.phases = n;
       }},
      {"windings",
       [](Transformer& t, const Param& p, PropContext& c) {
         set_num_windings(t, to_int(p, "windings", c.where), c.where);
       }},
      {"wdg",
       [](Transformer& t, const Param& p, PropContext& c) {
         const int k = to_int(p, "wdg", c.where);
         if (k < 1 || k > static_cast<int>(t.windings.size())) {
           throw Error(c.where, "wdg=" + p.value + " but " + c.element + " has " +
                                    std::to_string(t.windings.size()) + " windings");
         }
         t.active_winding = k - 1;
       }},
      {"bus", [](Transformer& t, const Param& p,
                 PropContext& c) { active(t).bus = bus_value(p.value, "bus", c); }},
      {"conn", [](Transformer& t, const Param& p,
                  PropContext& c) { active(t).conn = parse_connection(p, c.where); }},
      winding_real("kv", &Winding::kv),
      {"kva", [](Transformer& t, const Param& p,
                 PropContext& c) { set_kva(t, to_double(p, "kva", c.where)); }},
      winding_real("tap", &Winding::tap),
      winding_real("%r", &Winding::pct_r),
      winding_real("rneut", &Winding::rneut),
      winding_real("xneut", &Winding::xneut),
      per_winding_array("buses", [](Transformer&, Winding& w, size_t, const Param& one,
                                    PropContext& c) { w.bus = bus_value(one.value, "buses", c); }),
      per_winding_array("conns", [](Transformer&, Winding& w, size_t, const Param& one,
                                    PropContext& c) { w.conn = parse_connection(one, c.where); }),
      per_winding_array("kvs", [](Transformer&, Winding& w, size_t, const Param& one,
                                  PropContext& c) { w.kv = to_double(one, "kvs", c.where); }),
      per_winding_array("kvas",
                        [](Transformer& t, Winding& w, size_t, const Param& one, PropContext& c) {
                          w.kva = to_double(one, "kvas", c.where);
                          default_ratings(t);
                        }),
      per_winding_array("taps", [](Transformer&, Winding& w, size_t, const Param& one,
                                   PropContext& c) { w.tap = to_double(one, "taps", c.where); }),
      reactance("xhl", &Transformer::xhl),
      reactance("xht", &Transformer::xht),
      reactance("xlt", &Transformer::xlt),
      {"xscarray",
       [](Transformer& t, const Param& p, PropContext& c) {
         const std::vector<double> v = to_doubles(p, "xscarray", c.where);
         for (size_t k = 0; k < v.size() && k < t.xsc.size(); ++k) t.xsc[k] = v[k];
       }},
      no_effect<Transformer>("thermal"),
      no_effect<Transformer>("n"),
      no_effect<Transformer>("m"),
      no_effect<Transformer>("flrise"),
      no_effect<Transformer>("hsrise"),
      {"%loadloss",
       [](Transformer& t, const Param& p, PropContext& c) {
         const double v = to_double(p, "%loadloss", c.where);
         t.windings[0].pct_r = v / 2;
         t.windings[1].pct_r = v / 2;
       }},
      real_prop<Transformer>("%noloadloss", &Transformer::pct_noloadloss),
      real_prop<Transformer>("normhkva", &Transformer::norm_hkva),
      real_prop<Transformer>("emerghkva", &Transformer::emerg_hkva),
      bool_prop<Transformer>("sub", &Transformer::sub),
      winding_real("maxtap", &Winding::max_tap),
      winding_real("mintap", &Winding::min_tap),
      {"numtaps", [](Transformer& t, const Param& p,
                     PropContext& c) { active(t).num_taps = to_int(p, "numtaps", c.where); }},
      no_effect<Transformer>("subname"),
      real_prop<Transformer>("%imag", &Transformer::pct_imag),
      real_prop<Transformer>("ppm_antifloat", &Transformer::ppm_antifloat),
      per_winding_array("%rs", [](Transformer&, Winding& w, size_t, const Param& one,
                                  PropContext& c) { w.pct_r = to_double(one, "%rs", c.where); }),
      text_prop<Transformer>("bank", &Transformer::bank),
  };
  if (!is_code) {
    table.push_back({"xfmrcode", [](Transformer& t, const Param& p, PropContext& c) {
                       fetch_xfmrcode(t, to_lower(p.value), c);
                     }});
  }
  table.push_back(no_effect<Transformer>("xrconst"));
  table.push_back(reactance("x12", &Transformer::xhl));
  table.push_back(reactance("x13", &Transformer::xht));
  table.push_back(reactance("x23", &Transformer::xlt));
  table.push_back({"leadlag", [](Transformer& t, const Param& p, PropContext&) {
                     const std::string v = to_lower(p.value);
                     t.lead = !v.empty() && (v[0] == 'l' ? v.rfind("lead", 0) == 0 : v[0] == 'e');
                   }});
  table.push_back(no_effect<Transformer>("wdgcurrents"));
  table.push_back(no_effect<Transformer>("core"));
  table.push_back(no_effect<Transformer>("rdcohms"));
  table.push_back(no_effect<Transformer>("seasons"));
  table.push_back(no_effect<Transformer>("ratings"));
  table.push_back(no_effect<Transformer>("normamps"));
  table.push_back(no_effect<Transformer>("emergamps"));
  table.push_back(no_effect<Transformer>("faultrate"));
  table.push_back(no_effect<Transformer>("pctperm"));
  table.push_back(no_effect<Transformer>("repair"));
  table.push_back(no_effect<Transformer>("basefreq"));
  table.push_back(bool_prop<Transformer>("enabled", &model::ElementCommon::enabled));
  return table;
}

}  // namespace

const PropertyTable<Transformer>& transformer_properties() {
  static const PropertyTable<Transformer> table = make_table(false);
  return table;
}

const PropertyTable<model::XfmrCode>& xfmrcode_properties() {
  // XfmrCode is a Transformer without buses; reuse the setters through a cast.
  static const PropertyTable<model::XfmrCode> table = [] {
    PropertyTable<model::XfmrCode> out;
    for (const Property<Transformer>& p : make_table(true)) {
      auto set = p.set;
      out.push_back({p.name, [set](model::XfmrCode& t, const Param& v, PropContext& c) {
                       set(static_cast<Transformer&>(t), v, c);
                     }});
    }
    return out;
  }();
  return table;
}

void end_transformer_edit(Transformer& t, const PropContext& edit) {
  if (edit.transformer_x_named && t.windings.size() <= 3) {
    const double x[3] = {t.xhl, t.xht, t.xlt};
    for (size_t k = 0; k < t.xsc.size() && k < 3; ++k) t.xsc[k] = x[k];
  }
}

}  // namespace gridrl::dss
