#include "env/hourly_cache.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <vector>

#include "common/atomic_file.h"
#include "common/build_id.h"
#include "common/digest.h"
#include "common/error.h"
#include "common/log.h"

namespace gridrl::env {
namespace fs = std::filesystem;
namespace {

// The file's first line; a change of the layout below changes it.
constexpr const char* kMagic = "gridrl regulator pass v1\n";

std::string file_for(const std::string& directory, const std::string& key) {
  return (fs::path(directory) / ("regulator-pass-" + key + ".bin")).string();
}

template <class T>
void put(std::string* out, const T& value) {
  out->append(reinterpret_cast<const char*>(&value), sizeof value);
}

template <class T>
bool get(const std::string& in, size_t* at, T* value) {
  if (in.size() - *at < sizeof(T)) return false;
  std::memcpy(value, in.data() + *at, sizeof(T));
  *at += sizeof(T);
  return true;
}

// Removes the oldest cache files beyond kHourlyCacheFiles (another process may be doing the
// same: a file already gone is no error).
void prune(const std::string& directory) {
  std::vector<std::pair<fs::file_time_type, fs::path>> files;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(directory, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("regulator-pass-", 0) != 0 || e.path().extension() != ".bin") continue;
    files.emplace_back(e.last_write_time(ec), e.path());
  }
  if (files.size() <= static_cast<size_t>(kHourlyCacheFiles)) return;
  std::sort(files.begin(), files.end());
  for (size_t i = 0; i + kHourlyCacheFiles < files.size(); ++i) fs::remove(files[i].second, ec);
}

}  // namespace

std::string hourly_cache_directory() {
  const char* off = std::getenv("GRIDRL_CACHE");
  if (off != nullptr && (std::strcmp(off, "off") == 0 || std::strcmp(off, "0") == 0)) return "";
  if (const char* dir = std::getenv("GRIDRL_CACHE_DIR"); dir != nullptr && *dir != '\0') {
    return dir;
  }
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg != '\0') {
    return (fs::path(xdg) / "gridrl").string();
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    return (fs::path(home) / ".cache" / "gridrl").string();
  }
  return "";
}

std::string hourly_pass_key(const std::string& circuit_digest, const data::LoadData& data,
                            const powerflow::SolveOptions& options) {
  const std::string build = code_build_id();
  if (build.empty()) return "";
  Digest d;
  d.add_bytes(kMagic).add_bytes(build).add_bytes(circuit_digest);
  d.add_int(data.rows).add_double(data.minutes_per_row);
  d.add_int(static_cast<std::int64_t>(data.loads.size()));
  for (const data::LoadSeries& s : data.loads) {
    d.add_bytes(s.load_name).add_doubles(s.p_kw).add_doubles(s.q_kvar);
  }
  d.add_double(options.tolerance).add_int(options.max_iterations);
  return d.hex();
}

std::optional<HourlyControls> read_cached_pass(const std::string& directory, const std::string& key,
                                               size_t taps, size_t capacitor_steps, int rows) {
  if (directory.empty() || key.empty()) return std::nullopt;
  std::ifstream file(file_for(directory, key), std::ios::binary);
  if (!file) return std::nullopt;
  std::ostringstream text;
  text << file.rdbuf();
  const std::string in = text.str();
  const std::string head = std::string(kMagic) + key + "\n";
  if (in.compare(0, head.size(), head) != 0) return std::nullopt;
  size_t at = head.size();
  std::int64_t n_rows = 0, n_taps = 0, n_steps = 0;
  if (!get(in, &at, &n_rows) || !get(in, &at, &n_taps) || !get(in, &at, &n_steps)) {
    return std::nullopt;
  }
  if (n_rows != rows || n_taps != static_cast<std::int64_t>(taps) ||
      n_steps != static_cast<std::int64_t>(capacitor_steps)) {
    return std::nullopt;
  }
  HourlyControls pass;
  pass.states.resize(static_cast<size_t>(rows));
  pass.failed.resize(static_cast<size_t>(rows));
  for (int r = 0; r < rows; ++r) {
    ControlState& s = pass.states[static_cast<size_t>(r)];
    s.taps.resize(taps);
    s.capacitor_steps.resize(capacitor_steps);
    std::int32_t step = 0;
    if (!get(in, &at, &pass.failed[static_cast<size_t>(r)])) return std::nullopt;
    for (double& t : s.taps)
      if (!get(in, &at, &t)) return std::nullopt;
    for (int& c : s.capacitor_steps) {
      if (!get(in, &at, &step)) return std::nullopt;
      c = step;
    }
    pass.failures += pass.failed[static_cast<size_t>(r)] != 0 ? 1 : 0;
  }
  if (at != in.size()) return std::nullopt;
  pass.from_cache = true;
  return pass;
}

void write_cached_pass(const std::string& directory, const std::string& key,
                       const HourlyControls& pass) {
  if (directory.empty() || key.empty() || pass.states.empty()) return;
  std::string out = std::string(kMagic) + key + "\n";
  const ControlState& first = pass.states.front();
  put(&out, static_cast<std::int64_t>(pass.states.size()));
  put(&out, static_cast<std::int64_t>(first.taps.size()));
  put(&out, static_cast<std::int64_t>(first.capacitor_steps.size()));
  for (size_t r = 0; r < pass.states.size(); ++r) {
    put(&out, pass.failed[r]);
    for (double t : pass.states[r].taps) put(&out, t);
    for (int c : pass.states[r].capacitor_steps) put(&out, static_cast<std::int32_t>(c));
  }
  try {
    std::error_code ec;
    fs::create_directories(directory, ec);
    write_file_atomic(file_for(directory, key), out);
    prune(directory);
  } catch (const std::exception& e) {
    log::warn(std::string("regulator pass not cached (") + e.what() +
              "); GRIDRL_CACHE=off stops trying, GRIDRL_CACHE_DIR=DIR puts the cache elsewhere");
  }
}

}  // namespace gridrl::env
