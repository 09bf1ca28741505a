#include "data/load_profiles.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/log.h"
#include "common/strings.h"
#include "data/csv_table.h"

namespace gridrl::data {
namespace {
namespace fs = std::filesystem;

double peak_of(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

// Adds a profile with a non-zero peak; says whether it was added.
bool add_profile(ProfilePool* pool, std::string name, std::vector<double> values) {
  if (!(peak_of(values) > 0)) return false;
  pool->names.push_back(std::move(name));
  pool->values.push_back(std::move(values));
  return true;
}

ProfilePool iowa_pool(const std::string& index_csv) {
  const LoadData data = read_load_index(index_csv);
  ProfilePool pool;
  pool.minutes_per_row = data.minutes_per_row;
  pool.files_read = data.files_read;
  for (const LoadSeries& s : data.loads) add_profile(&pool, s.load_name, s.p_kw);
  return pool;
}

// One value per line, finite and >= 0; blank lines only after the last value.
std::vector<double> read_value_file(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(SourceLocation{path.string(), 0}, "cannot read the profile");
  std::vector<double> values;
  int blank_line = 0;  // the first blank line, 0 while none
  int line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    const std::string text = trim(line);
    if (text.empty()) {
      if (blank_line == 0) blank_line = line_number;
      continue;
    }
    const SourceLocation where{path.string(), line_number};
    if (blank_line != 0) {
      throw Error(SourceLocation{path.string(), blank_line},
                  "blank line inside the profile (one value per minute, no gaps)");
    }
    double value = 0;
    if (!parse_double_strict(text, &value) || !std::isfinite(value)) {
      throw Error(where, "'" + text + "' is not a finite number");
    }
    if (value < 0) throw Error(where, "negative load " + text + " is not supported");
    values.push_back(value);
  }
  if (values.empty()) throw Error(SourceLocation{path.string(), 0}, "the profile has no values");
  return values;
}

ProfilePool lv_pool(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw Error(SourceLocation{dir, 0}, "lv: no such folder of profiles");
  }
  std::vector<fs::path> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".txt") files.push_back(e.path());
  }
  if (files.empty()) throw Error(SourceLocation{dir, 0}, "lv: the folder has no *.txt profile");
  std::sort(files.begin(), files.end());  // by name, so that the pool's order is the same anywhere
  ProfilePool pool;
  pool.minutes_per_row = 1;
  int zero_peak = 0;
  for (const fs::path& file : files) {
    std::vector<double> values = read_value_file(file);
    if (!pool.values.empty() && values.size() != pool.values[0].size()) {
      throw Error(SourceLocation{file.string(), 0},
                  std::to_string(values.size()) + " values, but " + pool.files_read[0] + " has " +
                      std::to_string(pool.values[0].size()) +
                      "; every profile must share one time grid");
    }
    pool.files_read.push_back(file.string());
    if (!add_profile(&pool, file.filename().string(), std::move(values))) ++zero_peak;
  }
  if (zero_peak > 0) {
    log::warn("lv:" + dir + ": " + std::to_string(zero_peak) +
              " profiles are zero throughout and are not used");
  }
  return pool;
}

ProfilePool builtin_pool(std::uint64_t seed) {
  feeders::BuiltinFeederOptions options;
  options.seed = seed;
  ProfilePool pool;
  pool.minutes_per_row = 60;
  for (feeders::BuiltinLoadProfile& p : feeders::make_builtin_feeder(options).profiles) {
    add_profile(&pool, p.load_name, std::move(p.p_kw));
  }
  return pool;
}

// Uniform integer in [0, n) from raw mt19937_64 output by rejection, as env::Rng::below does
// (the data module cannot use env's; <random>'s distributions differ between platforms).
std::uint64_t below(std::mt19937_64* engine, std::uint64_t n) {
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  std::uint64_t x;
  do {
    x = (*engine)();
  } while (x >= limit);
  return x % n;
}

// Rounds of shuffled pool indices: every profile once per round.
class ProfileDraw {
 public:
  ProfileDraw(size_t pool_size, std::uint64_t seed) : rng_(seed), order_(pool_size) {}
  size_t next() {
    if (used_ == 0) shuffle();
    const size_t k = order_[used_];
    used_ = (used_ + 1) % order_.size();
    return k;
  }

 private:
  void shuffle() {
    std::iota(order_.begin(), order_.end(), size_t{0});
    for (size_t i = order_.size(); i > 1; --i) {
      std::swap(order_[i - 1], order_[static_cast<size_t>(below(&rng_, i))]);
    }
  }
  std::mt19937_64 rng_;
  std::vector<size_t> order_;
  size_t used_ = 0;
};

LoadSeries scaled_series(const ProfileAssignment& a, const std::vector<double>* values,
                         size_t rows) {
  LoadSeries s;
  s.load_name = a.load;
  s.p_kw.assign(rows, 0.0);
  s.q_kvar.assign(rows, 0.0);
  if (values == nullptr) return s;
  for (size_t r = 0; r < rows; ++r) {
    const double unit = (*values)[r] / a.profile_peak;  // 1 exactly at the peak
    s.p_kw[r] = a.peak_kw * unit;
    s.q_kvar[r] = a.peak_kvar * unit;
  }
  return s;
}

std::string number_text(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

}  // namespace

ProfilePool read_profile_pool(const ProfileSource& source, std::uint64_t builtin_seed) {
  ProfilePool pool;
  switch (source.kind) {
    case ProfileSource::Kind::kIowaIndex:
      pool = iowa_pool(source.path);
      break;
    case ProfileSource::Kind::kLvFolder:
      pool = lv_pool(source.path);
      break;
    case ProfileSource::Kind::kBuiltin:
      pool = builtin_pool(builtin_seed);
      break;
    case ProfileSource::Kind::kNone:
      throw Error("--load-profiles: no source given; use iowa:INDEX.csv, lv:DIR or builtin");
  }
  pool.source = text_of(source);
  if (pool.values.empty()) {
    throw Error("--load-profiles " + pool.source + ": no profile with a non-zero peak");
  }
  return pool;
}

LoadData synthesize_load_data(const model::Circuit& circuit, const ProfilePool& pool,
                              std::uint64_t seed, const std::string& script,
                              std::vector<ProfileAssignment>* map) {
  LoadData data;
  data.source = "profiles " + pool.source + " (seed " + std::to_string(seed) + ")";
  data.rows = static_cast<int>(pool.values.at(0).size());
  data.minutes_per_row = pool.minutes_per_row;
  data.files_read = pool.files_read;
  ProfileDraw draw(pool.values.size(), seed);
  int zero_loads = 0;
  for (const model::Load& load : circuit.loads.items()) {
    if (!load.enabled) continue;
    ProfileAssignment a;
    a.load = to_lower(load.name);
    model::load_kw_kvar(load, &a.peak_kw, &a.peak_kvar);
    a.peak_kw *= circuit.settings.load_mult;
    a.peak_kvar *= circuit.settings.load_mult;
    const std::vector<double>* values = nullptr;
    if (a.peak_kw > 0) {
      const size_t k = draw.next();
      a.profile = pool.names[k];
      a.profile_peak = peak_of(pool.values[k]);
      values = &pool.values[k];
    } else {
      a.peak_kvar = 0;
      ++zero_loads;
    }
    data.loads.push_back(scaled_series(a, values, static_cast<size_t>(data.rows)));
    if (map != nullptr) map->push_back(a);
  }
  if (data.loads.empty()) {
    throw Error(SourceLocation{script, 0},
                "the feeder has no enabled Load: nothing to give load profiles to");
  }
  if (zero_loads > 0) {
    log::warn(script + ": " + std::to_string(zero_loads) + " of " +
              std::to_string(data.loads.size()) +
              " enabled loads have kW <= 0; they get zero load and no profile");
  }
  char note[200];
  std::snprintf(note, sizeof note, "load data %s: %zu loads x %d rows of %g min, %zu profiles",
                data.source.c_str(), data.loads.size(), data.rows, data.minutes_per_row,
                pool.values.size());
  log::info(note);
  return data;
}

void write_profile_map(const std::vector<ProfileAssignment>& map, const std::string& path) {
  std::string text = "load,profile,profile_peak,peak_kw,peak_kvar,scale\n";
  for (const ProfileAssignment& a : map) {
    text += a.load + "," + a.profile + "," + number_text(a.profile_peak) + "," +
            number_text(a.peak_kw) + "," + number_text(a.peak_kvar) + "," + number_text(a.scale()) +
            "\n";
  }
  write_file_atomic(path, text);
}

std::vector<ProfileAssignment> read_profile_map(const std::string& path) {
  const CsvTable table = CsvTable::read_file(path);
  std::vector<int> columns;
  for (const char* name : {"load", "profile", "profile_peak", "peak_kw", "peak_kvar"}) {
    columns.push_back(table.find_column(name));
    if (columns.back() < 0) {
      throw Error(SourceLocation{path, table.header_line()},
                  std::string("profile map has no column '") + name + "'");
    }
  }
  std::vector<ProfileAssignment> map;
  for (int row = 0; row < table.rows(); ++row) {
    ProfileAssignment a;
    a.load = std::string(table.cell(row, columns[0]));
    a.profile = std::string(table.cell(row, columns[1]));
    a.profile_peak = table.required_number(row, columns[2]);
    a.peak_kw = table.required_number(row, columns[3]);
    a.peak_kvar = table.required_number(row, columns[4]);
    map.push_back(a);
  }
  return map;
}

}  // namespace gridrl::data
