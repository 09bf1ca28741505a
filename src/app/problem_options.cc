#include "app/problem_options.h"

#include <cstdint>
#include <string>
#include <type_traits>

#include "app/cli_support.h"

namespace gridrl::app {
namespace {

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
