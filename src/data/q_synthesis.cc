#include "data/q_synthesis.h"

#include <cctype>
#include <cmath>
#include <random>

namespace gridrl::data {
namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace

std::uint64_t stable_name_hash(std::string_view name) {
  constexpr std::uint64_t kFnvOffset = 0xCBF29CE484222325ULL;
  constexpr std::uint64_t kFnvPrime = 0x100000001B3ULL;
  std::uint64_t hash = kFnvOffset;
  for (char c : name) {
    hash ^= static_cast<unsigned char>(std::tolower(static_cast<unsigned char>(c)));
    hash *= kFnvPrime;
  }
  return hash;
}

std::uint64_t load_stream_seed(std::uint64_t q_seed, std::string_view load_name) {
  return splitmix64(splitmix64(q_seed) ^ stable_name_hash(load_name));
}

double unit_interval(std::uint64_t bits) {
  constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
  return static_cast<double>(bits >> 11) * kTwoToMinus53;
}

std::vector<double> synthesized_power_factors(std::uint64_t q_seed, std::string_view load_name,
                                              int hours, double pf_min, double pf_max) {
  std::mt19937_64 generator(load_stream_seed(q_seed, load_name));
  std::vector<double> power_factors(static_cast<std::size_t>(hours > 0 ? hours : 0));
  for (double& pf : power_factors) pf = pf_min + (pf_max - pf_min) * unit_interval(generator());
  return power_factors;
}

double q_per_p(double power_factor) {
  return std::sqrt(1.0 - power_factor * power_factor) / power_factor;
}

}  // namespace gridrl::data
