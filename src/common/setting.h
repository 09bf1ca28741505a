// A setting declared once: its key (in JSON files and as a Python keyword), its command-line
// flag, its help and the range its value must lie in. A struct of settings lists its fields
// with one of these each in a `visit` function (env/config.h: visit_config), and the JSON
// mapping, the CLI options, the validation and Python's list of settings are all made from that
// one list, so that adding a setting is one line in one place.
#pragma once

#include <cmath>
#include <string>
#include <type_traits>

namespace gridrl {

struct Setting {
  explicit Setting(const char* key_) : key(key_) {}

  const char* key;
  const char* flag = nullptr;  // "--pv-scale"; null: JSON and Python only
  const char* help = "";
  const char* meaning = "";  // for a range error: what the number is, and its unit
  double low = -HUGE_VAL, high = HUGE_VAL;
  bool low_open = false, high_open = false;  // open: the bound itself is outside
  const char* shown_default = nullptr;       // --help's default when the value reads badly
  bool finite_only = false;                  // no bounds, but checked: a finite number (finite())
  bool true_false_value = false;  // a bool option given a value (`--norm-adv false`), not a flag

  Setting& cli(const char* f, const char* h) {
    flag = f;
    help = h;
    return *this;
  }
  Setting& described(const char* h) {  // help for a setting without a flag
    help = h;
    return *this;
  }
  Setting& above(double v, const char* what) { return bound(v, true, HUGE_VAL, false, what); }
  Setting& at_least(double v, const char* what) { return bound(v, false, HUGE_VAL, false, what); }
  Setting& inside(double lo, double hi, const char* what) {
    return bound(lo, true, hi, true, what);
  }
  Setting& within(double lo, double hi, const char* what) {
    return bound(lo, false, hi, false, what);
  }
  Setting& at_least_below(double lo, double hi, const char* what) {  // [lo, hi)
    return bound(lo, false, hi, true, what);
  }
  Setting& finite(const char* what) {
    finite_only = true;
    meaning = what;
    return *this;
  }
  Setting& true_or_false() {
    true_false_value = true;
    return *this;
  }
  Setting& default_shown_as(const char* text) {
    shown_default = text;
    return *this;
  }

  // Whether the value is checked (range_error): a bound on either side, or finite().
  bool bounded() const { return finite_only || std::isfinite(low) || std::isfinite(high); }

 private:
  Setting& bound(double lo, bool lo_open, double hi, bool hi_open, const char* what) {
    low = lo;
    low_open = lo_open;
    high = hi;
    high_open = hi_open;
    meaning = what;
    return *this;
  }
};

// "" when `value` lies in the setting's range (never for NaN or an infinity: every setting is
// a finite number) and, when `whole`, is a whole number; else why not: "must be a number with
// 0 < x < 0.5 (the band's half-width, pu)", "must be a whole number >= 1 (steps per episode)".
std::string range_error(const Setting& s, double value, bool whole = false);

// The same said of a field: "gamma (--gamma) must be a number with 0 <= x <= 1 (the discount
// factor), not 1.5"; "" in range.
std::string field_range_error(const Setting& s, double value, bool whole);

// The first field of `object` outside its setting's range, as field_range_error says it; ""
// when every checked field is in range. `visit(object, field)` lists the fields as
// field(Setting, member) (env::visit_config, rl::visit_ppo_options).
template <class T, class Visit>
std::string first_range_error(const T& object, Visit visit) {
  std::string why;
  visit(object, [&why](const Setting& s, const auto& value) {
    using V = std::decay_t<decltype(value)>;
    if constexpr (std::is_arithmetic_v<V> && !std::is_same_v<V, bool>) {
      if (why.empty() && s.bounded()) {
        why = field_range_error(s, static_cast<double>(value), std::is_integral_v<V>);
      }
    }
  });
  return why;
}

}  // namespace gridrl
