#include "app/cli_support.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.h"
#include "common/json_file.h"
#include "common/strings.h"
#include "common/suggest.h"

namespace gridrl::app {
namespace {

// Parses all of `text` as a number; false when it is not one (or has trailing characters).
bool parse_number(const std::string& text, double* value) {
  if (text.empty()) return false;
  const char* begin = text.c_str();
  char* end = nullptr;
  *value = std::strtod(begin, &end);
  return end == begin + text.size();
}

std::vector<std::string> long_names(const CLI::App& cmd) {
  std::vector<std::string> names;
  for (const CLI::Option* opt : cmd.get_options()) {
    for (const std::string& n : opt->get_lnames()) names.push_back("--" + n);
  }
  return names;
}

// The subcommand path the user typed ("evaluate", "bench env") and the innermost subcommand.
const CLI::App* innermost(const CLI::App& app, int argc, const char* const* argv,
                          std::string* path) {
  const CLI::App* current = &app;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.empty() || arg[0] == '-') continue;
    for (const CLI::App* sub : current->get_subcommands({})) {
      if (sub->get_name() == arg) {
        current = sub;
        *path += (path->empty() ? "" : " ") + arg;
        break;
      }
    }
  }
  return current;
}

// Whether `arg` (an option as typed, maybe with "=value") names an option of `cmd` or of one of
// the apps above it.
bool known_option(const CLI::App* cmd, const std::string& arg) {
  const std::string name = arg.substr(0, arg.find('='));
  for (const CLI::App* a = cmd; a != nullptr; a = a->get_parent()) {
    if (a->get_option_no_throw(name) != nullptr) return true;
    if (name == "-h" || name == "--help") return true;
  }
  return false;
}

std::string command_help(const std::string& path) {
  return "see gridrl " + (path.empty() ? std::string() : path + " ") + "--help";
}

}  // namespace

CLI::Validator range_check(const Setting& s, bool whole) {
  std::string name = whole ? "INT" : "";  // "(0,0.5)", "[0,1]", ">0", "INT>=1"
  if (std::isfinite(s.low) && std::isfinite(s.high)) {
    name += (s.low_open ? "(" : "[") + number_text(s.low) + "," + number_text(s.high) +
            (s.high_open ? ")" : "]");
  } else if (std::isfinite(s.low)) {
    name += (s.low_open ? ">" : ">=") + number_text(s.low);
  } else if (std::isfinite(s.high)) {
    name += (s.high_open ? "<" : "<=") + number_text(s.high);
  }
  const std::string meaning = s.meaning;  // the validator outlives the caller's strings
  return CLI::Validator(
      [s, meaning, whole](std::string& text) -> std::string {
        double v = 0;
        if (!parse_number(text, &v)) v = std::nan("");  // words: out of every range
        Setting range = s;
        range.meaning = meaning.c_str();
        const std::string why = range_error(range, v, whole);
        if (why.empty()) return why;
        return why + ", not " + (text.empty() ? std::string("empty") : "'" + text + "'");
      },
      name);
}

CLI::Validator whole_at_least(long long low, const std::string& meaning) {
  return range_check(Setting("").at_least(static_cast<double>(low), meaning.c_str()), true);
}

CLI::Validator real_between(double low, double high, const std::string& meaning) {
  return range_check(Setting("").inside(low, high, meaning.c_str()), false);
}

CLI::Validator real_at_least(double low, const std::string& meaning) {
  return range_check(Setting("").at_least(low, meaning.c_str()), false);
}

std::string explain_parse_error(const CLI::App& app, const CLI::ParseError& e, int argc,
                                const char* const* argv) {
  std::string path;
  const CLI::App* cmd = innermost(app, argc, argv, &path);
  const std::string where = path.empty() ? std::string("gridrl") : path;
  if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
    // The first argument the user typed that is not an option of the command (CLI11 lists
    // them in reverse and cannot tell an unknown option from its value).
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg.size() < 2 || arg[0] != '-' || known_option(cmd, arg)) continue;
      std::string text = where + ": unknown option '" + arg.substr(0, arg.find('=')) + "'";
      const std::string guess = closest_name(arg.substr(0, arg.find('=')), long_names(*cmd));
      if (!guess.empty()) text += " (did you mean " + guess + "?)";
      return text + "; " + command_help(path);
    }
    const std::vector<std::string> extras = cmd->remaining();
    const std::string first = extras.empty() ? std::string("?") : extras.front();
    return where + ": unexpected argument '" + first + "'; " + command_help(path);
  }
  if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr && cmd == &app) {
    std::string names;
    std::vector<std::string> commands;
    for (const CLI::App* sub : app.get_subcommands({})) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      commands.push_back(sub->get_name());
    }
    // The first word that is no option is what the user meant as the command.
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg.empty() || arg[0] == '-') continue;
      std::string text = "unknown command '" + arg + "'";
      const std::string guess = closest_name(arg, commands);
      if (!guess.empty()) text += " (did you mean " + guess + "?)";
      return text + "; the commands are " + names + "; see gridrl --help";
    }
    return "a command is required (" + names + "); see gridrl --help";
  }
  if (cmd->get_subcommands({}).size() > 0 && cmd->get_subcommands().empty() &&
      dynamic_cast<const CLI::RequiredError*>(&e) != nullptr) {
    std::string names;
    for (const CLI::App* sub : cmd->get_subcommands({})) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    return where + " needs one of: " + names + "; " + command_help(path);
  }
  const std::string what = e.what();
  const std::string prefix = "Could not convert: ";
  if (dynamic_cast<const CLI::ConversionError*>(&e) != nullptr && what.rfind(prefix, 0) == 0) {
    // "Could not convert: --norm-adv = maybe": say what the option takes.
    const std::string rest = what.substr(prefix.size());
    const size_t eq = rest.find(" = ");
    const std::string name = rest.substr(0, eq);
    const CLI::Option* opt = cmd->get_option_no_throw(name);
    std::string takes = opt != nullptr ? opt->get_type_name() : std::string();
    takes = takes.substr(0, takes.find(':'));
    if (takes == "BOOLEAN") takes = "true or false";
    if (takes == "UINT") takes = "a whole number >= 0";
    if (takes == "INT") takes = "a whole number";
    if (takes == "FLOAT") takes = "a number";
    if (eq != std::string::npos && !takes.empty()) {
      return where + ": " + name + ": '" + rest.substr(eq + 3) + "' is not a valid value (" + name +
             " takes " + takes + "); " + command_help(path);
    }
  }
  return where + ": " + what + "; " + command_help(path);
}

bool given(const CLI::App* cmd, const std::string& name) {
  const CLI::Option* opt = cmd->get_option_no_throw(name);
  return opt != nullptr && opt->count() > 0;
}

std::vector<std::string> apply_json_config(CLI::App* cmd, const std::string& path,
                                           const std::vector<std::string>& refused) {
  if (!std::ifstream(path)) throw Error(path + ": cannot open the --config file");
  const nlohmann::json j = read_json_file(path);
  if (!j.is_object()) {
    throw Error(path + ": the --config file must hold one JSON object, e.g. {\"pv_scale\": 4}");
  }
  std::vector<std::string> options;
  for (const std::string& n : long_names(*cmd)) {
    if (std::find(refused.begin(), refused.end(), n) == refused.end()) options.push_back(n);
  }
  std::vector<std::string> applied;
  for (const auto& [key, value] : j.items()) {
    std::string name = "--" + key;
    std::replace(name.begin(), name.end(), '_', '-');
    CLI::Option* opt = cmd->get_option_no_throw(name);
    if (opt == nullptr || opt->get_lnames().empty() ||
        std::find(refused.begin(), refused.end(), name) != refused.end()) {
      std::string why = path + ": unknown key \"" + key + "\"";
      const std::string guess = closest_name(name, options);
      std::string suggestion = guess.empty() ? guess : guess.substr(2);
      if (key.find('_') != std::string::npos) {
        std::replace(suggestion.begin(), suggestion.end(), '-', '_');
      }
      if (!suggestion.empty()) why += " (did you mean \"" + suggestion + "\"?)";
      throw Error(why + "; keys are the long options of gridrl " + cmd->get_name() +
                  " --help, without the dashes");
    }
    if (opt->count() > 0) continue;  // the command line wins
    std::vector<std::string> inputs;
    if (value.is_string()) {
      inputs.push_back(value.get<std::string>());
    } else if (value.is_boolean() || value.is_number()) {
      inputs.push_back(value.dump());
    } else {
      throw Error(path + ": key \"" + key + "\" must be a string, number or true/false, not " +
                  value.dump());
    }
    try {
      for (const std::string& s : inputs) opt->add_result(s);
      opt->run_callback();
    } catch (const CLI::ParseError& e) {
      throw Error(path + ": key \"" + key + "\": " + e.what());
    }
    applied.push_back(name.substr(2));
  }
  return applied;
}

}  // namespace gridrl::app
