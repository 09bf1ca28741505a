// Synthesized load data for any OpenDSS feeder (`--load-profiles SOURCE`, docs/problem.md): each
// enabled Load of the script is given one profile of a pool, drawn with a seeded generator, and
// scaled so that its peak equals the Load's kW.
//
// Sources (the pool and its time grid):
//   iowa:INDEX.csv  the P (kW) series of an ISU load index (load_data.h) with a non-zero peak;
//                   hourly, one row per hour of the files (8760 for Iowa 2017)
//   lv:DIR          every *.txt file of DIR (sorted by name), one value per line, one line per
//                   minute (the European LV case's Daily_1min_100profiles: 1440 rows); blank
//                   lines only at the end; every file must have as many values
//   builtin         the built-in feeder's synthetic hourly profiles (8760 rows), the feeder of
//                   --feeder-seed; no external data
//
// The rule (reproducible from the seed and the source alone): the enabled Loads are visited in
// script order; each with kW > 0 takes the next profile of a shuffled copy of the pool
// (Fisher-Yates on std::mt19937_64(seed)), and a fresh shuffle starts when the pool runs out, so no
// profile repeats before every one is used. A Load's series is
//   P[r] = kW x v[r] / max(v),   Q[r] = kvar x v[r] / max(v)
// with kW and kvar the Load's own after its kW/pf/kvar/kVA rules, times Set loadmult (as
// --loads shapes computes them), so the peak of P is exactly kW and Q keeps the Load's kvar/kW
// ratio. An enabled Load with kW <= 0 draws no profile and gets P = Q = 0 in every row (it is
// never an agent); disabled Loads get no series (the environment ignores them).
#ifndef GRIDRL_DATA_LOAD_PROFILES_H_
#define GRIDRL_DATA_LOAD_PROFILES_H_

#include <cstdint>
#include <string>
#include <vector>

#include "data/load_data.h"
#include "data/load_source.h"
#include "model/circuit.h"

namespace gridrl::data {

// How a synthesized load got its series: P = peak_kw x v / profile_peak.
struct ProfileAssignment {
  std::string load;         // lower-case Load name
  std::string profile;      // the profile's name in its source; empty: kW <= 0, all zero
  double profile_peak = 0;  // max of the profile's values (kW, or as the file gives them)
  double peak_kw = 0;       // the Load's kW (x loadmult): the series' peak
  double peak_kvar = 0;     // the Load's kvar at that peak
  double scale() const { return profile_peak > 0 ? peak_kw / profile_peak : 0.0; }
};

// The profiles a source offers, all on one time grid.
struct ProfilePool {
  std::vector<std::string> names;           // the profile's name in its source
  std::vector<std::vector<double>> values;  // same length for all; each peak > 0
  double minutes_per_row = 60;
  std::string source;                   // the source as given ("lv:DIR")
  std::vector<std::string> files_read;  // data files read
};

// Reads the pool of `source` (see above; data/load_source.h parses its text); builtin_seed
// selects the built-in feeder. Throws gridrl::Error for a source not given, a missing file or
// folder (named), a bad value (file and line) or a pool without any profile of non-zero peak.
ProfilePool read_profile_pool(const ProfileSource& source, std::uint64_t builtin_seed = 1);

// The data of every enabled load of `circuit` (see the rule above), and into `map` (when not
// null) how each got its series, in the same order. `script` names the feeder in messages.
// Throws gridrl::Error when the circuit has no enabled Load.
LoadData synthesize_load_data(const model::Circuit& circuit, const ProfilePool& pool,
                              std::uint64_t seed, const std::string& script,
                              std::vector<ProfileAssignment>* map = nullptr);

// profile_map.csv: header load,profile,profile_peak,peak_kw,peak_kvar,scale (scale = peak_kw /
// profile_peak, kW per unit of the profile; profile empty for a load with kW <= 0). Values are
// written with 17 significant digits, so reading gives back the same numbers.
void write_profile_map(const std::vector<ProfileAssignment>& map, const std::string& path);
std::vector<ProfileAssignment> read_profile_map(const std::string& path);

}  // namespace gridrl::data

#endif  // GRIDRL_DATA_LOAD_PROFILES_H_
