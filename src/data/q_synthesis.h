// ISU's documented rule for reactive power that the load data lack.
//
// The ISU 240-node data set made every Q as Q = P * tan(acos(pf)) with pf drawn i.i.d. per bus
// and hour, uniform on [0.90, 0.99] (checked on feeders A and B). Where Q is missing (feeder C)
// gridrl draws it by the same rule. The draws must be identical on every platform and standard
// library, so they come from std::mt19937_64 (its output sequence is fixed by the standard),
// seeded from the user's seed and a fixed hash of the load name (std::hash is
// implementation-defined), with our own mapping of the raw 64-bit integers to [0, 1).
#ifndef GRIDRL_DATA_Q_SYNTHESIS_H_
#define GRIDRL_DATA_Q_SYNTHESIS_H_

#include <cstdint>
#include <string_view>
#include <vector>

namespace gridrl::data {

// FNV-1a 64-bit hash of the lower-cased name: stable across platforms and runs.
std::uint64_t stable_name_hash(std::string_view name);

// Seed of one load's generator: q_seed mixed with the name hash by SplitMix64 so that nearby
// seeds and similar names still give unrelated streams.
std::uint64_t load_stream_seed(std::uint64_t q_seed, std::string_view load_name);

// Maps 64 random bits to [0, 1) using the top 53 bits (every result is exactly representable).
double unit_interval(std::uint64_t bits);

// Power factor of every hour 0..hours-1 for `load_name`, uniform on [pf_min, pf_max).
// One draw per hour whether or not the hour is missing, so hour h's value does not depend on
// which other hours a data file happens to provide.
std::vector<double> synthesized_power_factors(std::uint64_t q_seed, std::string_view load_name,
                                              int hours, double pf_min, double pf_max);

// tan(acos(pf)) = sqrt(1 - pf^2) / pf: kvar per kW at lagging power factor pf in (0, 1].
double q_per_p(double power_factor);

}  // namespace gridrl::data

#endif  // GRIDRL_DATA_Q_SYNTHESIS_H_
