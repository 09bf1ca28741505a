#include "app/problem_options.h"

#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>

#include "common/strings.h"

namespace gridrl::app {
namespace {

// The option's validator, from the setting's range: the same words as the settings' own check
// (EnvConfig::IsValid), the text the user gave after them.
CLI::Validator range_check(const Setting& s, bool whole) {
  std::string name = whole ? "INT" : "";
  if (std::isfinite(s.low) && std::isfinite(s.high)) {  // "(0,0.5)", "[0,1]"
    name += (s.low_open ? "(" : "[") + number_text(s.low) + "," + number_text(s.high) +
            (s.high_open ? ")" : "]");
  } else if (std::isfinite(s.low)) {
    name += (s.low_open ? ">" : ">=") + number_text(s.low);
  } else if (std::isfinite(s.high)) {
    name += (s.high_open ? "<" : "<=") + number_text(s.high);
  }
  return CLI::Validator(
      [s, whole](std::string& text) -> std::string {
        double v = 0;
        if (!parse_double_strict(text, &v)) v = std::nan("");  // words, nan, inf: out of range
        std::string why = range_error(s, v);
        if (why.empty() && whole && v != static_cast<double>(static_cast<long long>(v))) {
          why = "must be a whole number";
        }
        if (why.empty()) return why;
        return why + ", not " + (text.empty() ? std::string("empty") : "'" + text + "'");
      },
      name);
}

template <class T>
void add_setting(CLI::App* cmd, const Setting& s, T& value) {
  if (s.flag == nullptr) return;  // JSON and Python only
  if constexpr (std::is_same_v<T, bool>) {
    cmd->add_flag(s.flag, value, s.help);
  } else if constexpr (std::is_same_v<T, std::string>) {
    CLI::Option* o = cmd->add_option(s.flag, value, s.help);
    if (!value.empty()) o->capture_default_str();
  } else if constexpr (std::is_enum_v<T>) {
    T* target = &value;
    cmd->add_option_function<std::string>(
           s.flag, [target](const std::string& v) { env::parse_name(v, target); }, s.help)
        ->check(CLI::IsMember(env::names_of(value)))
        ->default_str(env::name_of(value));
  } else if constexpr (std::is_arithmetic_v<T>) {
    CLI::Option* o = cmd->add_option(s.flag, value, s.help);
    if (s.shown_default != nullptr) {
      o->default_str(s.shown_default);
    } else {
      o->capture_default_str();
    }
    if (s.bounded()) o->check(range_check(s, std::is_integral_v<T>));
  } else {
    static_assert(std::is_same_v<T, void>, "a setting of this type cannot have a flag");
  }
}

}  // namespace

void add_problem_options(CLI::App* cmd, problem::ProblemSettings* p) {
  problem::visit_problem(*p, [cmd](const Setting& s, auto& value) {
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, std::map<std::string, double>>) {
      (void)s;  // mu_per_load: JSON and Python only
    } else {
      add_setting(cmd, s, value);
    }
  });
}

}  // namespace gridrl::app
