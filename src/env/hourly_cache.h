// The regulator pass (hourly_controls.h) kept on disk, so a second run on the same feeder and
// data starts in seconds: on IEEE 8500-Node the pass costs about a minute of CPU, and every
// train, evaluate, compare and bench paid it again.
//
// A file is keyed by a digest (common/digest.h) of everything the pass depends on: the code
// (the build ID of the running binary, common/build_id.h), every command and data file the
// feeder's script was made from (dss::Interpreter::input_digest), every value of the load data
// and the solve options. Any edit to a script, a file it redirects to, a data file, or a
// rebuild of gridrl gives another key, so a stale answer cannot be served; a file that does not
// read back whole (truncated, another format) is a miss and is written anew.
//
// Where: $GRIDRL_CACHE_DIR, else $XDG_CACHE_HOME/gridrl, else ~/.cache/gridrl. GRIDRL_CACHE=off
// turns it off. Each file is written atomically; the directory keeps the newest
// kHourlyCacheFiles files.
#pragma once

#include <optional>
#include <string>

#include "data/load_data.h"
#include "env/hourly_controls.h"
#include "powerflow/solver.h"

namespace gridrl::env {

inline constexpr int kHourlyCacheFiles = 64;

// The cache directory, or empty when caching is off (GRIDRL_CACHE=off, or no home directory).
std::string hourly_cache_directory();

// The key of a pass, or empty when the running code has no build ID (then nothing is cached).
std::string hourly_pass_key(const std::string& circuit_digest, const data::LoadData& data,
                            const powerflow::SolveOptions& options);

// The pass stored under `key` in `directory`, if a file of that key reads back whole with
// `taps` taps and `capacitor_steps` steps per row and `rows` rows.
std::optional<HourlyControls> read_cached_pass(const std::string& directory, const std::string& key,
                                               size_t taps, size_t capacitor_steps, int rows);
// Stores the pass (atomically), then removes the oldest files beyond kHourlyCacheFiles. A
// directory that cannot be written is reported with log::warn, never an error.
void write_cached_pass(const std::string& directory, const std::string& key,
                       const HourlyControls& pass);

}  // namespace gridrl::env
