// A declared setting (common/setting.h) as a CLI11 option bound to its member: the flag, the
// help, the present value as the default shown (or the setting's shown default) and the range
// check. add_problem_options and train's PPO options are made with it.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <type_traits>

#include "app/cli_support.h"
#include "common/setting.h"

namespace gridrl::app {

// --help's default: the setting's shown default, else the member's present value.
inline void show_default(CLI::Option* o, const Setting& s) {
  if (s.shown_default != nullptr) {
    o->default_str(s.shown_default);
  } else {
    o->capture_default_str();
  }
}

// A setting without a flag (JSON and Python only) adds nothing. A bool is a flag (`--q-only`)
// unless the setting takes true or false (`--norm-adv false`); an enum takes one of its names
// (names_of, name_of and parse_name, found by argument-dependent lookup beside the enum); a
// value type is read from its text (parse_text and text_of, found the same way).
template <class T>
void add_setting(CLI::App* cmd, const Setting& s, T& value) {
  if (s.flag == nullptr) return;
  if constexpr (std::is_same_v<T, bool>) {
    if (s.true_false_value) {
      show_default(cmd->add_option(s.flag, value, s.help), s);
    } else {
      cmd->add_flag(s.flag, value, s.help);
    }
  } else if constexpr (std::is_same_v<T, std::string>) {
    CLI::Option* o = cmd->add_option(s.flag, value, s.help);
    if (!value.empty()) o->capture_default_str();
  } else if constexpr (std::is_enum_v<T>) {
    T* target = &value;
    cmd->add_option_function<std::string>(
           s.flag, [target](const std::string& v) { parse_name(v, target); }, s.help)
        ->check(CLI::IsMember(names_of(value)))
        ->default_str(s.shown_default != nullptr ? s.shown_default : name_of(value));
  } else if constexpr (std::is_class_v<T>) {  // a value read from its text (env::AgentChoice)
    T* target = &value;
    cmd->add_option_function<std::string>(
           s.flag, [target](const std::string& v) { parse_text(v, target); }, s.help)
        ->default_str(text_of(value));
  } else if constexpr (std::is_arithmetic_v<T>) {
    CLI::Option* o = cmd->add_option(s.flag, value, s.help);
    show_default(o, s);
    if (s.bounded()) o->check(range_check(s, std::is_integral_v<T>));
  } else {
    static_assert(std::is_same_v<T, void>, "a setting of this type cannot have a flag");
  }
}

}  // namespace gridrl::app
