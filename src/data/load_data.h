// Load data of a feeder's OpenDSS Loads, one row per time step: the ISU 240-node year of 2017
// (hourly), the built-in feeder's synthetic profiles (hourly), or a script's own LoadShapes
// (load_shapes.h; any fixed interval, e.g. the European LV case's 1-minute day).
//
// read_load_index() reads an index CSV (columns by header name, any order, extra columns
// ignored):
//   load      OpenDSS Load name ("Load_1003"); each load at most once (case-insensitive)
//   P_file    CSV of real power, kW, relative to the index's directory (or absolute)
//   column    the P (and Q) file column of this load ("Bus1003")
//   Q_file    optional: CSV of reactive power, kvar; an empty cell, a value starting with
//             "MISSING" (the ISU index's marker) or no Q_file column means "no Q data"
//   has_data  optional: yes/no (also true/false, 1/0); "no" keeps the load with zero P and Q
//   feeder    optional: a group name (the ISU index: A, B, C), for --agents feeder:A
// P and Q files have a header, an `hour` column and one column per bus. P files must have hours
// 1..N in order, N the same in every P file, every cell a finite number >= 0. A Q file may give
// any subset of hours (strictly increasing, within 1..N), and may leave cells empty or lack a
// load's column; every hour without a Q value is synthesized by ISU's rule (q_synthesis.h).
// Each file is read once however many loads use it. All bad data throws gridrl::Error naming
// the file, the 1-based line and the column.
#ifndef GRIDRL_DATA_LOAD_DATA_H_
#define GRIDRL_DATA_LOAD_DATA_H_

#include <cstdint>
#include <string>
#include <vector>

#include "feeders/builtin_feeder.h"

namespace gridrl::data {

// One OpenDSS Load's demand, one value per row of its LoadData.
struct LoadSeries {
  std::string load_name;        // lower-case, as the Load is named in the feeder ("load_1003")
  std::vector<double> p_kw;     // row r (0-based) covers minutes [r, r + 1) x minutes_per_row
  std::vector<double> q_kvar;   // same length
  bool q_synthesized = false;   // true where Q came from the ISU rule (any hour)
  int q_synthesized_hours = 0;  // how many hours of q_kvar were synthesized
  std::string group;            // lower-case `feeder` column of the index ("a"), may be empty
  double peak_p_kw() const;     // annual peak (used to size inverters); 0 for an empty series
};

struct LoadData {
  std::vector<LoadSeries> loads;  // in the index's order
  int rows = 0;                   // rows per series (8760 for the Iowa data)
  double minutes_per_row = 60;    // time step of a row: 60 for ISU and built-in data
  // Row 0 starts at midnight, January 1st (the solar scenario's clock and the day split).
  std::string source;                   // file it came from, for messages and reports
  std::vector<std::string> files_read;  // data files read (each once), in first-use order

  // Case-insensitive; nullptr when absent. Linear search: a feeder has a few hundred loads.
  const LoadSeries* find(const std::string& load_name) const;
  int synthesized_loads() const;        // loads with any synthesized hour
  long long synthesized_hours() const;  // load-hours synthesized, over all loads
};

struct LoadDataOptions {
  std::uint64_t q_seed = 2017;          // seed of the synthesized power factors
  double pf_min = 0.90, pf_max = 0.99;  // ISU's documented rule for missing Q
};

// Throws gridrl::Error on any bad input (see above) and when 0 < pf_min <= pf_max <= 1 fails.
LoadData read_load_index(const std::string& index_csv_path, const LoadDataOptions& options = {});

// Wraps the built-in feeder's profiles (names lower-cased; no Q is synthesized). Throws
// gridrl::Error when the profiles are empty, of unequal length, or Q and P lengths differ.
LoadData from_builtin_profiles(const std::vector<feeders::BuiltinLoadProfile>& profiles);

}  // namespace gridrl::data

#endif  // GRIDRL_DATA_LOAD_DATA_H_
