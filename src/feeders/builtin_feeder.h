// Built-in synthetic distribution feeder.
//
// gridrl must run on a fresh machine without any downloaded feeder data, so this generator writes
// a complete, physically plausible OpenDSS script from a seed: a 69/12.47 kV substation with a
// voltage regulator bank, a multi-mile three-phase overhead trunk, one- and two-phase laterals
// (some long, so that large PV injections cause over-voltage), centre-tapped 120/240 V and
// three-phase 208 V service transformers, a shunt capacitor, and hourly load profiles for every
// load. Everything is deterministic: the same options give byte-identical output on every
// platform (the random numbers come from std::mt19937_64 only, never from <random>
// distributions, whose output is implementation-defined).
#ifndef GRIDRL_FEEDERS_BUILTIN_FEEDER_H_
#define GRIDRL_FEEDERS_BUILTIN_FEEDER_H_

#include <cstdint>
#include <string>
#include <vector>

namespace gridrl::feeders {

struct BuiltinFeederOptions {
  std::uint64_t seed = 1;        // all randomness derives from this
  int target_buses = 160;        // approximate number of buses (100..300)
  double peak_load_kw = 3500.0;  // target sum of Load kW (each load's peak); less if laterals cap
  double trunk_length_mi = 5.5;  // total length of the three-phase trunk
  double regulator_vreg_v = 122.5;  // RegControl set point on the 120 V base: no-PV base inside 1
                                    // +- 0.03, MPPT over-voltage at k >= 2
  int profile_days = 365;           // profile length in days; 365 gives 8760 hourly rows
};

// Hourly profile of one Load; row i is hour i of a year that starts on a Monday, 1 January.
// p_kw peaks at exactly the Load's kW in the script, so the script itself is the peak case.
struct BuiltinLoadProfile {
  std::string load_name;       // e.g. "load_001", as in "New Load.load_001"
  std::vector<double> p_kw;    // real power, kW, always > 0
  std::vector<double> q_kvar;  // reactive power, kvar = p_kw * tan(acos(pf)), fixed pf per load
};

struct BuiltinFeeder {
  // Complete OpenDSS script: Clear, New Circuit ..., elements, Set VoltageBases,
  // CalcVoltageBases, Solve.
  std::string dss_script;
  std::vector<BuiltinLoadProfile> profiles;  // one per Load in the script, same order
  // Header "bus,x,y" then one "name,x_ft,y_ft" line per bus (feet; trunk along x, laterals
  // along y), for plotting feeder maps.
  std::string bus_coords_csv;
};

// Throws Error if target_buses is outside 100..300, profile_days < 1,
// or peak_load_kw / trunk_length_mi is not positive.
BuiltinFeeder make_builtin_feeder(const BuiltinFeederOptions& options);

}  // namespace gridrl::feeders

#endif  // GRIDRL_FEEDERS_BUILTIN_FEEDER_H_
