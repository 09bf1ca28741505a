#include "feeders/builtin_feeder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"

namespace gridrl::feeders {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

bool starts_with(const std::string& text, const std::string& prefix) {
  return text.compare(0, prefix.size(), prefix) == 0;
}

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// Bus name without node suffix: "n001.1.2" -> "n001".
std::string bus_name(const std::string& bus_with_nodes) {
  return bus_with_nodes.substr(0, bus_with_nodes.find('.'));
}

// Every bus referenced by the script via bus1=, bus2=, bus= or buses=[...].
std::set<std::string> buses_in_script(const std::string& script) {
  std::set<std::string> buses;
  std::istringstream stream(script);
  bool in_bus_array = false;
  for (std::string token; stream >> token;) {
    const std::string t = lower(token);
    if (in_bus_array || starts_with(t, "buses=[")) {
      std::string value = starts_with(t, "buses=[") ? t.substr(7) : t;
      in_bus_array = value.find(']') == std::string::npos;
      value = value.substr(0, value.find(']'));
      if (!value.empty()) buses.insert(bus_name(value));
      continue;
    }
    for (const char* key : {"bus1=", "bus2=", "bus="}) {
      if (starts_with(t, key)) buses.insert(bus_name(t.substr(std::string(key).size())));
    }
  }
  return buses;
}

std::set<std::string> buses_in_csv(const std::string& csv) {
  std::set<std::string> buses;
  const std::vector<std::string> lines = lines_of(csv);
  for (std::size_t i = 1; i < lines.size(); ++i)
    buses.insert(lines[i].substr(0, lines[i].find(',')));
  return buses;
}

std::vector<std::string> load_lines(const std::string& script) {
  std::vector<std::string> loads;
  for (const std::string& line : lines_of(script)) {
    if (starts_with(line, "New Load.")) loads.push_back(line);
  }
  return loads;
}

double value_of(const std::string& line, const std::string& key) {
  const std::size_t at = line.find(" " + key + "=");
  if (at == std::string::npos) return std::nan("");
  return std::strtod(line.c_str() + at + key.size() + 2, nullptr);
}

BuiltinFeeder make(std::uint64_t seed, int target_buses = 160, int profile_days = 365) {
  BuiltinFeederOptions options;
  options.seed = seed;
  options.target_buses = target_buses;
  options.profile_days = profile_days;
  return make_builtin_feeder(options);
}

TEST(BuiltinFeederTest, SameSeedGivesIdenticalFeeder) {
  const BuiltinFeeder a = make(7);
  const BuiltinFeeder b = make(7);
  EXPECT_EQ(a.dss_script, b.dss_script);
  EXPECT_EQ(a.bus_coords_csv, b.bus_coords_csv);
  ASSERT_EQ(a.profiles.size(), b.profiles.size());
  for (std::size_t i = 0; i < a.profiles.size(); ++i) {
    EXPECT_EQ(a.profiles[i].p_kw, b.profiles[i].p_kw);
    EXPECT_EQ(a.profiles[i].q_kvar, b.profiles[i].q_kvar);
  }
}

TEST(BuiltinFeederTest, DifferentSeedsGiveDifferentFeeders) {
  const BuiltinFeeder a = make(1);
  const BuiltinFeeder b = make(2);
  EXPECT_NE(a.dss_script, b.dss_script);
  EXPECT_NE(a.bus_coords_csv, b.bus_coords_csv);
  EXPECT_NE(a.profiles.front().p_kw, b.profiles.front().p_kw);
}

TEST(BuiltinFeederTest, ProfilesDoNotChangeTopology) {
  BuiltinFeederOptions options;
  options.profile_days = 3;
  const BuiltinFeeder short_profiles = make_builtin_feeder(options);
  EXPECT_EQ(short_profiles.dss_script, make(1).dss_script);
  EXPECT_EQ(short_profiles.profiles.front().p_kw.size(), 72u);
}

TEST(BuiltinFeederTest, BusCountNearTargetAndWithinRange) {
  for (int target : {100, 160, 230, 300}) {
    for (std::uint64_t seed : {1u, 2u, 3u, 99u}) {
      const BuiltinFeeder feeder = make(seed, target, /*profile_days=*/1);  // topology only
      const std::set<std::string> script_buses = buses_in_script(feeder.dss_script);
      const int count = static_cast<int>(script_buses.size());
      EXPECT_GE(count, 100) << "target " << target << " seed " << seed;
      EXPECT_LE(count, 300) << "target " << target << " seed " << seed;
      EXPECT_NEAR(count, target, 0.05 * target) << "seed " << seed;
      EXPECT_EQ(buses_in_csv(feeder.bus_coords_csv), script_buses) << "seed " << seed;
    }
  }
}

TEST(BuiltinFeederTest, CoordinatesHaveHeaderAndOneRowPerBus) {
  const BuiltinFeeder feeder = make(1);
  const std::vector<std::string> lines = lines_of(feeder.bus_coords_csv);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.front(), "bus,x,y");
  EXPECT_EQ(lines.size() - 1, buses_in_csv(feeder.bus_coords_csv).size());  // no duplicates
  for (std::size_t i = 1; i < lines.size(); ++i) {
    EXPECT_EQ(std::count(lines[i].begin(), lines[i].end(), ','), 2) << lines[i];
  }
}

TEST(BuiltinFeederTest, ScriptHasAllRequiredElementKinds) {
  for (std::uint64_t seed : {1u, 5u, 12345u}) {
    const std::string script = make(seed).dss_script;
    const std::vector<std::string> lines = lines_of(script);
    EXPECT_EQ(lines.front(), "Clear");
    EXPECT_TRUE(starts_with(lines[1],
                            "New Circuit.builtin basekv=69 pu=1.0 phases=3 "
                            "bus1=sourcebus"));
    for (const char* fragment : {"conns=[delta wye] kvs=[69 12.47]",
                                 "bank=reg1",
                                 "NumTaps=32 MaxTap=1.1 MinTap=0.9",
                                 "New RegControl.reg1a",
                                 "New RegControl.reg1b",
                                 "New RegControl.reg1c",
                                 "ptratio=60",
                                 "band=2",
                                 "nphases=3 units=mi",
                                 "nphases=2 units=mi",
                                 "nphases=1 units=mi",
                                 "rmatrix=[",
                                 "xmatrix=[",
                                 "cmatrix=[",
                                 "New Line.",
                                 "units=ft",
                                 "units=kft",
                                 "phases=1 bus1=",
                                 "phases=2 bus1=",
                                 "New Capacitor.",
                                 "phases=1 windings=3",
                                 "kvs=[7.2 0.12 0.12]",
                                 ".1.0 ",
                                 ".0.2]",
                                 "kvs=[12.47 0.208]",
                                 "conn=delta kV=0.24",
                                 "conn=wye kV=0.12",
                                 "phases=3 bus1=",
                                 "conn=wye kV=0.208",
                                 "conn=delta kV=0.208",
                                 "model=1",
                                 "model=2",
                                 "model=5"}) {
      EXPECT_NE(script.find(fragment), std::string::npos) << "seed " << seed << ": " << fragment;
    }
    const std::size_t n = lines.size();
    ASSERT_GE(n, 3u);
    EXPECT_TRUE(starts_with(lines[n - 3], "Set VoltageBases=["));
    EXPECT_EQ(lines[n - 2], "CalcVoltageBases");
    EXPECT_EQ(lines[n - 1], "Solve");
  }
}

TEST(BuiltinFeederTest, LoadsHaveSensibleSizesAndPowerFactors) {
  const BuiltinFeeder feeder = make(1);
  const std::vector<std::string> loads = load_lines(feeder.dss_script);
  ASSERT_FALSE(loads.empty());
  double total_kw = 0.0;
  for (const std::string& line : loads) {
    const double p_kw = value_of(line, "kW");
    const double q_kvar = value_of(line, "kvar");
    const double pf = p_kw / std::hypot(p_kw, q_kvar);
    EXPECT_GE(p_kw, 2.0) << line;
    EXPECT_LE(p_kw, 60.0) << line;
    EXPECT_GE(pf, 0.9 - 1e-3) << line;
    EXPECT_LE(pf, 0.98 + 1e-3) << line;
    total_kw += p_kw;
  }
  EXPECT_NEAR(total_kw, BuiltinFeederOptions{}.peak_load_kw, 5.0);
}

TEST(BuiltinFeederTest, OneProfilePerLoadInScriptOrder) {
  const BuiltinFeeder feeder = make(3);
  const std::vector<std::string> loads = load_lines(feeder.dss_script);
  ASSERT_EQ(feeder.profiles.size(), loads.size());
  for (std::size_t i = 0; i < loads.size(); ++i) {
    const BuiltinLoadProfile& profile = feeder.profiles[i];
    EXPECT_TRUE(starts_with(loads[i], "New Load." + profile.load_name + " ")) << loads[i];
    ASSERT_EQ(profile.p_kw.size(), 8760u);
    ASSERT_EQ(profile.q_kvar.size(), 8760u);
    EXPECT_TRUE(
        std::all_of(profile.p_kw.begin(), profile.p_kw.end(), [](double p) { return p > 0.0; }));
    // Peak equals the scripted kW; Q follows P at the load's fixed power factor.
    const double script_kw = value_of(loads[i], "kW");
    const double script_kvar = value_of(loads[i], "kvar");
    EXPECT_NEAR(*std::max_element(profile.p_kw.begin(), profile.p_kw.end()), script_kw, 1e-9);
    for (std::size_t h = 0; h < profile.p_kw.size(); h += 97) {
      EXPECT_NEAR(profile.q_kvar[h] / profile.p_kw[h], script_kvar / script_kw, 1e-3);
    }
  }
}

// Mean of the weekday (or weekend) values at each hour of the day.
std::vector<double> mean_day(const std::vector<double>& p_kw, bool weekend) {
  std::vector<double> sum(24, 0.0);
  std::vector<int> count(24, 0);
  for (std::size_t h = 0; h < p_kw.size(); ++h) {
    const bool is_weekend = (h / 24) % 7 >= 5;
    if (is_weekend != weekend) continue;
    sum[h % 24] += p_kw[h];
    ++count[h % 24];
  }
  for (int i = 0; i < 24; ++i) sum[i] /= count[i];
  return sum;
}

double mean_over(const std::vector<double>& values, int first, int last) {
  double sum = 0.0;
  for (int i = first; i <= last; ++i) sum += values[i];
  return sum / (last - first + 1);
}

double mean_days(const std::vector<double>& p_kw, int first_day, int last_day) {
  double sum = 0.0;
  for (int h = first_day * 24; h < (last_day + 1) * 24; ++h) sum += p_kw[h];
  return sum / ((last_day - first_day + 1) * 24);
}

TEST(BuiltinFeederTest, ProfileShapesAreResidentialOrCommercial) {
  const BuiltinFeeder feeder = make(1);
  const std::vector<std::string> loads = load_lines(feeder.dss_script);
  int residential = 0;
  int commercial = 0;
  for (std::size_t i = 0; i < loads.size(); ++i) {
    const std::vector<double>& p_kw = feeder.profiles[i].p_kw;
    const std::vector<double> weekday = mean_day(p_kw, false);
    const std::vector<double> weekend = mean_day(p_kw, true);
    // Three-phase loads are commercial, split-phase/120 V loads residential.
    if (loads[i].find("phases=3") != std::string::npos) {
      ++commercial;
      EXPECT_GT(mean_over(weekday, 10, 15), 1.5 * mean_over(weekday, 0, 4)) << loads[i];
      EXPECT_GT(mean_over(weekday, 10, 15), 1.3 * mean_over(weekend, 10, 15)) << loads[i];
    } else {
      ++residential;
      const double night = mean_over(weekday, 2, 4);
      const double morning = *std::max_element(weekday.begin() + 5, weekday.begin() + 10);
      const double midday = mean_over(weekday, 12, 14);
      const double evening = *std::max_element(weekday.begin() + 17, weekday.begin() + 22);
      EXPECT_GT(morning, 1.2 * night) << loads[i];
      EXPECT_GT(morning, 1.1 * midday) << loads[i];
      EXPECT_GT(evening, 1.3 * midday) << loads[i];
    }
    // Summer (July) above spring (April): air-conditioning season.
    EXPECT_GT(mean_days(p_kw, 181, 211), mean_days(p_kw, 90, 119)) << loads[i];
  }
  EXPECT_GT(residential, 0);
  EXPECT_GT(commercial, 0);
}

TEST(BuiltinFeederTest, RejectsOutOfRangeOptions) {
  BuiltinFeederOptions options;
  options.target_buses = 99;
  EXPECT_THROW(make_builtin_feeder(options), Error);
  options.target_buses = 301;
  EXPECT_THROW(make_builtin_feeder(options), Error);
  options = BuiltinFeederOptions{};
  options.profile_days = 0;
  EXPECT_THROW(make_builtin_feeder(options), Error);
}

}  // namespace
}  // namespace gridrl::feeders
