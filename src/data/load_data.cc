#include "data/load_data.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <utility>

#include "common/error.h"
#include "common/log.h"
#include "common/strings.h"
#include "data/csv_table.h"
#include "data/q_synthesis.h"

namespace gridrl::data {
namespace fs = std::filesystem;

namespace {

// One row of the index.
struct IndexEntry {
  int line = 0;        // 1-based line in the index file
  std::string name;    // as written ("Load_1003")
  std::string p_file;  // as written, relative to the index's directory
  std::string column;  // column in the P and Q files
  std::string q_file;  // empty when the load has no Q data
  bool has_data = true;
  std::string group;  // optional `feeder` column ("A"), for agent selection by feeder
};

struct IndexColumns {
  int load = -1, p_file = -1, column = -1, q_file = -1, has_data = -1, feeder = -1;
};

std::string in_quotes(const std::string& text) { return "'" + text + "'"; }

int required_column(const CsvTable& index, const char* name) {
  const int column = index.find_column(name);
  if (column < 0) {
    throw Error(SourceLocation{index.path(), index.header_line()},
                std::string("load index has no column '") + name +
                    "' (needs load, P_file, column; optional Q_file, has_data)");
  }
  return column;
}

IndexColumns find_index_columns(const CsvTable& index) {
  IndexColumns columns;
  columns.load = required_column(index, "load");
  columns.p_file = required_column(index, "P_file");
  columns.column = required_column(index, "column");
  columns.q_file = index.find_column("Q_file");
  columns.has_data = index.find_column("has_data");
  columns.feeder = index.find_column("feeder");
  return columns;
}

bool parse_has_data(const CsvTable& index, int row, int column) {
  const std::string value = to_lower(index.cell(row, column));
  if (value.empty() || value == "yes" || value == "y" || value == "true" || value == "1") {
    return true;
  }
  if (value == "no" || value == "n" || value == "false" || value == "0") return false;
  throw Error(index.where(row), "column 'has_data': " + in_quotes(value) + " is not yes or no");
}

std::string required_text(const CsvTable& index, int row, int column) {
  std::string text(index.cell(row, column));
  if (text.empty()) {
    throw Error(index.where(row), "column " + in_quotes(index.header()[column]) + ": empty cell");
  }
  return text;
}

IndexEntry read_entry(const CsvTable& index, const IndexColumns& columns, int row) {
  IndexEntry entry;
  entry.line = index.line_of_row(row);
  entry.name = required_text(index, row, columns.load);
  entry.p_file = required_text(index, row, columns.p_file);
  entry.column = required_text(index, row, columns.column);
  if (columns.q_file >= 0) {
    entry.q_file = std::string(index.cell(row, columns.q_file));
    // The ISU index writes "MISSING(FeederC_Q not recovered)" where there is no Q file.
    if (istarts_with(entry.q_file, "missing")) entry.q_file.clear();
  }
  if (columns.has_data >= 0) entry.has_data = parse_has_data(index, row, columns.has_data);
  if (columns.feeder >= 0) entry.group = to_lower(std::string(index.cell(row, columns.feeder)));
  return entry;
}

std::vector<IndexEntry> read_entries(const CsvTable& index) {
  const IndexColumns columns = find_index_columns(index);
  if (index.rows() == 0) throw Error(SourceLocation{index.path(), 0}, "load index lists no loads");
  std::vector<IndexEntry> entries;
  std::map<std::string, int> line_of_name;  // lower-case name -> first line
  for (int row = 0; row < index.rows(); ++row) {
    IndexEntry entry = read_entry(index, columns, row);
    const auto [it, inserted] = line_of_name.emplace(to_lower(entry.name), entry.line);
    if (!inserted) {
      throw Error(index.where(row), "column 'load': " + in_quotes(entry.name) +
                                        " is listed twice (first at line " +
                                        std::to_string(it->second) + ")");
    }
    entries.push_back(std::move(entry));
  }
  return entries;
}

// A P or Q file with the hour of each of its rows.
struct DataFile {
  CsvTable table;
  std::vector<int> row_hours;                 // 1-based hour of each data row
  std::vector<int> wanted;                    // columns some load needs, in first-use order
  std::map<int, std::vector<double>> values;  // column -> numbers (NaN: empty cell)

  void want(int column) {
    if (std::find(wanted.begin(), wanted.end(), column) == wanted.end()) wanted.push_back(column);
  }
  // Parses all wanted columns in one row-by-row pass.
  void parse_wanted() {
    std::vector<std::vector<double>> parsed = table.number_columns(wanted);
    for (std::size_t k = 0; k < wanted.size(); ++k) values[wanted[k]] = std::move(parsed[k]);
  }
};

// Parses the `hour` cell of `row` as an integer hour.
int hour_of_row(const CsvTable& table, int hour_column, int row) {
  const double value = table.required_number(row, hour_column);
  if (value != std::floor(value) || value < 1 || value > 1e9) {
    throw Error(table.where(row), "column " + in_quotes(table.header()[hour_column]) + ": " +
                                      in_quotes(std::string(table.cell(row, hour_column))) +
                                      " is not an hour number (1, 2, ...)");
  }
  return static_cast<int>(value);
}

// Data files by resolved path: each is read and its hours checked once, however many loads use
// it. Also enforces that all P files have the same hours 1..N.
class FileCache {
 public:
  explicit FileCache(const std::string& index_path)
      : index_path_(index_path), base_dir_(fs::path(index_path).parent_path()) {}

  DataFile& p_file(const IndexEntry& entry) {
    const std::string path = resolve(entry, entry.p_file, "P_file");
    auto found = files_.find(path);
    if (found != files_.end()) {
      if (!found->second.is_p) check_hours_as_p(found->second.data);
      found->second.is_p = true;
      return found->second.data;
    }
    Entry& added = add(path);
    check_hours_as_p(added.data);
    added.is_p = true;
    return added.data;
  }

  // Requires a P file to have been read first (so N is known).
  DataFile& q_file(const IndexEntry& entry) {
    const std::string path = resolve(entry, entry.q_file, "Q_file");
    auto found = files_.find(path);
    if (found != files_.end()) return found->second.data;
    Entry& added = add(path);
    check_hours_as_q(added.data);
    return added.data;
  }

  void parse_wanted() {
    for (auto& [path, entry] : files_) entry.data.parse_wanted();
  }
  int hours() const { return hours_; }
  const std::vector<std::string>& files_read() const { return files_read_; }

 private:
  struct Entry {
    DataFile data;
    bool is_p = false;
  };

  std::string resolve(const IndexEntry& entry, const std::string& file, const char* column) {
    const std::string path = (base_dir_ / fs::path(file)).lexically_normal().string();
    std::error_code error;
    if (!fs::is_regular_file(path, error)) {
      throw Error(SourceLocation{index_path_, entry.line},
                  std::string("column '") + column + "': file " + in_quotes(file) + " of load " +
                      in_quotes(entry.name) + " not found (looked for " + path + ")");
    }
    return path;
  }

  Entry& add(const std::string& path) {
    Entry entry;
    entry.data.table = CsvTable::read_file(path);
    const CsvTable& table = entry.data.table;
    const int hour_column = table.find_column("hour");
    if (hour_column < 0) {
      throw Error(SourceLocation{path, table.header_line()}, "no 'hour' column in the header");
    }
    entry.data.row_hours.resize(static_cast<std::size_t>(table.rows()));
    for (int row = 0; row < table.rows(); ++row) {
      entry.data.row_hours[static_cast<std::size_t>(row)] = hour_of_row(table, hour_column, row);
    }
    files_read_.push_back(path);
    return files_.emplace(path, std::move(entry)).first->second;
  }

  // P files: hours 1..N in order, the same N in every P file.
  void check_hours_as_p(const DataFile& file) {
    const CsvTable& table = file.table;
    if (table.rows() == 0) throw Error(SourceLocation{table.path(), 0}, "no data rows");
    for (int row = 0; row < table.rows(); ++row) {
      if (file.row_hours[static_cast<std::size_t>(row)] != row + 1) {
        throw Error(table.where(row),
                    "column 'hour': expected hour " + std::to_string(row + 1) + ", found " +
                        std::to_string(file.row_hours[static_cast<std::size_t>(row)]) +
                        " (P files must list hours 1..N in order)");
      }
    }
    if (hours_ == 0) {
      hours_ = table.rows();
      hours_file_ = table.path();
    } else if (table.rows() != hours_) {
      throw Error(table.where(table.rows() - 1),
                  "ends after hour " + std::to_string(table.rows()) + ", but " + hours_file_ +
                      " has " + std::to_string(hours_) + " hours (all P files need the same)");
    }
  }

  // Q files: any subset of hours 1..N, strictly increasing.
  void check_hours_as_q(const DataFile& file) const {
    const CsvTable& table = file.table;
    int previous = 0;
    for (int row = 0; row < table.rows(); ++row) {
      const int hour = file.row_hours[static_cast<std::size_t>(row)];
      if (hour <= previous || hour > hours_) {
        throw Error(table.where(row), "column 'hour': hour " + std::to_string(hour) +
                                          " is out of order or beyond the P files' " +
                                          std::to_string(hours_) + " hours");
      }
      previous = hour;
    }
  }

  std::string index_path_;
  fs::path base_dir_;
  std::map<std::string, Entry> files_;
  std::vector<std::string> files_read_;
  int hours_ = 0;
  std::string hours_file_;
};

int data_column(const DataFile& file, const IndexEntry& entry, const std::string& index_path) {
  const int column = file.table.find_column(entry.column);
  if (column < 0) {
    throw Error(SourceLocation{file.table.path(), file.table.header_line()},
                "no column " + in_quotes(entry.column) + " for load " + in_quotes(entry.name) +
                    " (listed at " + index_path + ":" + std::to_string(entry.line) + ")");
  }
  return column;
}

std::string table_column(const CsvTable& table, int column) {
  return "column " + in_quotes(table.header()[static_cast<std::size_t>(column)]);
}

std::vector<double> read_p_kw(const DataFile& file, int column) {
  const CsvTable& table = file.table;
  std::vector<double> p_kw(static_cast<std::size_t>(table.rows()));
  for (int row = 0; row < table.rows(); ++row) {
    const double value = file.values.at(column)[static_cast<std::size_t>(row)];
    if (std::isnan(value))
      throw Error(table.where(row), table_column(table, column) + ": empty cell");
    if (value < 0) {
      throw Error(table.where(row), "column " + in_quotes(table.header()[column]) + ": " +
                                        in_quotes(std::string(table.cell(row, column))) +
                                        " kW is negative (load P must be >= 0)");
    }
    p_kw[static_cast<std::size_t>(row)] = value;
  }
  return p_kw;
}

// Copies the Q file's values of `column` into q_kvar by hour and marks those hours known.
void read_q_kvar(const DataFile& file, int column, std::vector<double>* q_kvar,
                 std::vector<char>* known) {
  for (int row = 0; row < file.table.rows(); ++row) {
    const std::size_t h =
        static_cast<std::size_t>(file.row_hours[static_cast<std::size_t>(row)] - 1);
    const double value = file.values.at(column)[static_cast<std::size_t>(row)];
    if (!std::isnan(value)) {  // an empty cell stays unknown
      (*q_kvar)[h] = value;
      (*known)[h] = 1;
    }
  }
}

// Fills every unknown hour by ISU's rule Q = P * tan(acos(pf)).
void synthesize_q(const LoadDataOptions& options, const std::vector<char>& known,
                  LoadSeries* series) {
  const int hours = static_cast<int>(series->p_kw.size());
  const int missing = static_cast<int>(std::count(known.begin(), known.end(), 0));
  if (missing == 0) return;
  const std::vector<double> pf = synthesized_power_factors(options.q_seed, series->load_name, hours,
                                                           options.pf_min, options.pf_max);
  for (std::size_t h = 0; h < known.size(); ++h) {
    if (!known[h]) series->q_kvar[h] = series->p_kw[h] * q_per_p(pf[h]);
  }
  series->q_synthesized = true;
  series->q_synthesized_hours = missing;
}

// Registers the columns each load needs, so that every file is then parsed in one pass.
void plan_columns(const std::vector<IndexEntry>& entries, const std::string& index_path,
                  FileCache* cache) {
  for (const IndexEntry& entry : entries) {
    DataFile& p_file = cache->p_file(entry);  // read even without data: it fixes N
    if (!entry.has_data) continue;
    p_file.want(data_column(p_file, entry, index_path));
    if (entry.q_file.empty()) continue;
    DataFile& q_file = cache->q_file(entry);
    const int q_column = q_file.table.find_column(entry.column);  // absent: all synthesized
    if (q_column >= 0) q_file.want(q_column);
  }
  cache->parse_wanted();
}

LoadSeries read_series(const IndexEntry& entry, const LoadDataOptions& options,
                       const std::string& index_path, FileCache* cache) {
  LoadSeries series;
  series.load_name = to_lower(entry.name);
  series.group = entry.group;
  const DataFile& p_file = cache->p_file(entry);
  const std::size_t hours = static_cast<std::size_t>(cache->hours());
  if (!entry.has_data) {
    series.p_kw.assign(hours, 0.0);
    series.q_kvar.assign(hours, 0.0);
    return series;
  }
  series.p_kw = read_p_kw(p_file, data_column(p_file, entry, index_path));
  series.q_kvar.assign(hours, 0.0);
  std::vector<char> known(hours, 0);
  if (!entry.q_file.empty()) {
    const DataFile& q_file = cache->q_file(entry);
    const int q_column = q_file.table.find_column(entry.column);  // absent: all synthesized
    if (q_column >= 0) read_q_kvar(q_file, q_column, &series.q_kvar, &known);
  }
  synthesize_q(options, known, &series);
  return series;
}

void check_options(const LoadDataOptions& options) {
  if (!(options.pf_min > 0 && options.pf_min <= options.pf_max && options.pf_max <= 1)) {
    throw Error("load data: power factor range [" + std::to_string(options.pf_min) + ", " +
                std::to_string(options.pf_max) + "] must satisfy 0 < pf_min <= pf_max <= 1");
  }
}

void log_summary(const LoadData& data, const LoadDataOptions& options) {
  char note[320];
  std::snprintf(note, sizeof note, "load data %s: %zu loads x %d h from %zu files",
                data.source.c_str(), data.loads.size(), data.rows, data.files_read.size());
  std::string message = note;
  if (data.synthesized_loads() > 0) {
    std::snprintf(note, sizeof note,
                  "; Q synthesized for %d loads (%lld load-hours) as P*tan(acos(pf)), "
                  "pf ~ U[%g, %g], seed %llu",
                  data.synthesized_loads(), data.synthesized_hours(), options.pf_min,
                  options.pf_max, static_cast<unsigned long long>(options.q_seed));
    message += note;
  }
  log::info(message);
}

}  // namespace

double LoadSeries::peak_p_kw() const {
  return p_kw.empty() ? 0.0 : *std::max_element(p_kw.begin(), p_kw.end());
}

const LoadSeries* LoadData::find(const std::string& load_name) const {
  for (const LoadSeries& series : loads) {
    if (iequals(series.load_name, load_name)) return &series;
  }
  return nullptr;
}

int LoadData::synthesized_loads() const {
  return static_cast<int>(std::count_if(loads.begin(), loads.end(),
                                        [](const LoadSeries& s) { return s.q_synthesized; }));
}

long long LoadData::synthesized_hours() const {
  long long total = 0;
  for (const LoadSeries& series : loads) total += series.q_synthesized_hours;
  return total;
}

LoadData read_load_index(const std::string& index_csv_path, const LoadDataOptions& options) {
  check_options(options);
  std::error_code error;
  if (!fs::is_regular_file(index_csv_path, error)) {
    throw Error(SourceLocation{index_csv_path, 0}, "load index not found");
  }
  const CsvTable index = CsvTable::read_file(index_csv_path);
  const std::vector<IndexEntry> entries = read_entries(index);
  FileCache cache(index_csv_path);
  LoadData data;
  data.source = index_csv_path;
  plan_columns(entries, index_csv_path, &cache);
  data.loads.reserve(entries.size());
  for (const IndexEntry& entry : entries) {
    data.loads.push_back(read_series(entry, options, index_csv_path, &cache));
  }
  data.rows = cache.hours();
  data.files_read = cache.files_read();
  log_summary(data, options);
  return data;
}

LoadData from_builtin_profiles(const std::vector<feeders::BuiltinLoadProfile>& profiles) {
  const SourceLocation where{"built-in feeder profiles", 0};
  if (profiles.empty()) throw Error(where, "no load profiles");
  LoadData data;
  data.source = where.file;
  data.rows = static_cast<int>(profiles.front().p_kw.size());
  for (const feeders::BuiltinLoadProfile& profile : profiles) {
    if (static_cast<int>(profile.p_kw.size()) != data.rows ||
        profile.q_kvar.size() != profile.p_kw.size()) {
      throw Error(where, "profile of " + in_quotes(profile.load_name) + " has " +
                             std::to_string(profile.p_kw.size()) + " P and " +
                             std::to_string(profile.q_kvar.size()) + " Q hours, expected " +
                             std::to_string(data.rows));
    }
    if (data.find(profile.load_name)) {
      throw Error(where, "load " + in_quotes(profile.load_name) + " is listed twice");
    }
    LoadSeries series;
    series.load_name = to_lower(profile.load_name);
    series.p_kw = profile.p_kw;
    series.q_kvar = profile.q_kvar;
    data.loads.push_back(std::move(series));
  }
  if (data.rows == 0) throw Error(where, "load profiles are empty");
  return data;
}

}  // namespace gridrl::data
