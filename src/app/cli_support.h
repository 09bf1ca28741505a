// Command-line plumbing shared by the subcommands: validators whose messages say what a value
// means, the one-line replacement of CLI11's parse errors (with a "did you mean"), and a
// --config FILE.json reader.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "common/setting.h"

namespace gridrl::app {

// Validators. The message names the option (CLI11 prefixes it) and the meaning, e.g.
// "--iterations: must be a whole number >= 1 (PPO iterations in total), not 0": the words of
// the settings' own check (common/setting.h: range_error).
// The range of a declared setting (whole: and a whole number).
CLI::Validator range_check(const Setting& s, bool whole);
CLI::Validator whole_at_least(long long low, const std::string& meaning);
// low < x < high (either bound may be infinite).
CLI::Validator real_between(double low, double high, const std::string& meaning);
// low <= x.
CLI::Validator real_at_least(double low, const std::string& meaning);

// One line (without "error: ") for a CLI11 parse error: unknown options with a suggestion,
// the missing subcommand, a bad value. `argv` locates the subcommand the user was in.
std::string explain_parse_error(const CLI::App& app, const CLI::ParseError& e, int argc,
                                const char* const* argv);

// Reads FILE.json, a flat object whose keys are `cmd`'s long option names ("pv_scale" or
// "pv-scale"), and gives each option not already given on the command line the file's value,
// running its validators. Unknown keys, keys in `refused`, invalid JSON, a missing file and
// bad values are gridrl::Errors naming the file (and the key). Returns the keys applied, as
// option names without the dashes.
std::vector<std::string> apply_json_config(CLI::App* cmd, const std::string& path,
                                           const std::vector<std::string>& refused);

// True when the option named `name` (e.g. "--pv-scale") was given, on the command line or by
// apply_json_config.
bool given(const CLI::App* cmd, const std::string& name);

}  // namespace gridrl::app
