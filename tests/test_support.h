// Helpers shared by the physics tests: where the shared data lives, the OpenDSS reference
// tables (nodes.csv, vll.csv, summary.txt) and the comparison of a solved power flow with them.
//
// Header-only on purpose: tests/CMakeLists.txt compiles only tests/**/*_test.cc, so a .cc
// file here would never be built. Everything is `inline`.
#pragma once

#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/error.h"
#include "powerflow/solver.h"

namespace gridrl::test_support {

inline std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

inline std::string trim(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  const size_t last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

inline std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> fields;
  std::istringstream stream(text);
  for (std::string field; std::getline(stream, field, separator);) fields.push_back(trim(field));
  return fields;
}

// The message of the Error `f` throws, or "" if it throws none.
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The rows of a training run's metrics.csv (header included) without the two timing columns
// at their end (steps_per_s, wall_s), the only ones that differ between identical runs.
inline std::vector<std::string> metrics_without_timings(const std::string& csv) {
  std::vector<std::string> rows;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) {
    const size_t wall = line.rfind(',');
    rows.push_back(line.substr(0, line.rfind(',', wall - 1)));
  }
  return rows;
}

inline bool path_exists(const std::string& path) {
  std::error_code ec;
  return !path.empty() && std::filesystem::exists(path, ec);
}

// The folder next to the repository that holds feeders/ and data/ (never copied into the
// repository), or "" when this checkout has none.
inline std::string shared_dir() {
  const std::string dir = std::string(GRIDRL_SOURCE_DIR) + "/../shared";
  std::error_code ec;
  return std::filesystem::is_directory(dir, ec) ? dir : "";
}

// The folder that holds shared/: paths in the reference recipes start there.
inline std::string shared_root() {
  const std::string dir = shared_dir();
  return dir.empty() ? "" : dir + "/..";
}

// `relative` under shared/ ("feeders/13Bus/IEEE13Nodeckt.dss"), or "" when it is absent.
inline std::string shared_path(const std::string& relative) {
  const std::string dir = shared_dir();
  if (dir.empty()) return "";
  const std::string path = dir + "/" + relative;
  return path_exists(path) ? path : "";
}

// Whether a test whose data lives in ../shared (or whose reference is the OpenDSS engine
// scripts/setup installs) may skip when that is missing. Not where the data must be there: under
// CI (CI=true) or scripts/test (GRIDRL_REQUIRE_DATA_TESTS=1) with ../shared beside the checkout
// a skip would turn a broken path or a missing engine into a silent pass, so it fails instead.
inline bool data_skips_allowed() {
  const char* ci = std::getenv("CI");
  const char* required = std::getenv("GRIDRL_REQUIRE_DATA_TESTS");
  const bool strict = (ci != nullptr && lower(ci) == "true") ||
                      (required != nullptr && std::string(required) == "1");
  return !(strict && !shared_dir().empty());
}

// In a test body (or SetUp): skips, streaming `why` as GTEST_SKIP does, where
// data_skips_allowed(), and fails saying so where not. Every data-dependent test skips this way.
#define GRIDRL_SKIP_DATA_TEST(why)                                                   \
  do {                                                                               \
    if (::gridrl::test_support::data_skips_allowed()) GTEST_SKIP() << why;           \
    FAIL() << "../shared is present and this run requires every data test: " << why; \
  } while (0)

// Declares `var` as `relative`'s path under ../shared, skipping (GRIDRL_SKIP_DATA_TEST) when it
// is absent.
#define GRIDRL_SHARED_PATH_OR_SKIP(var, relative)                        \
  const std::string var = ::gridrl::test_support::shared_path(relative); \
  if (var.empty()) GRIDRL_SKIP_DATA_TEST("../shared/" << (relative) << " is absent")

// A one-feature circuit of tests/dss_cases (part of the repository, so always present).
inline std::string dss_case_path(const std::string& file) {
  return std::string(GRIDRL_SOURCE_DIR) + "/tests/dss_cases/" + file;
}

inline std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

inline std::string shell_quote(const std::string& s) { return "'" + s + "'"; }

// The lines of a file joined by `separator`, "" when it cannot be read (a reference script's
// stderr, to say why it skipped or failed).
inline std::string joined_lines(const std::string& path, const std::string& separator) {
  std::ifstream in(path);
  std::string text;
  for (std::string line; std::getline(in, line);) text += line + separator;
  return text;
}

// Runs the OpenDSS reference script tests/opendss/<name> with OpenDSS's Python (dss-python) on
// `script`, each of `cmds` as a -c command, then `args` (quoted by the caller), its stderr into
// `err_path`. Returns its exit status: 0 it ran, 3 dss-python is absent, -1 it did not exit.
inline int run_opendss_reference(const std::string& name, const std::string& script,
                                 const std::vector<std::string>& cmds, const std::string& args,
                                 const std::string& err_path) {
  std::string command = std::string(GRIDRL_OPENDSS_PYTHON) + " " +
                        shell_quote(std::string(GRIDRL_SOURCE_DIR) + "/tests/opendss/" + name) +
                        " " + shell_quote(script) + " " + args;
  for (const std::string& c : cmds) command += " -c " + shell_quote(c);
  const int rc = std::system((command + " 2>" + shell_quote(err_path)).c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

inline double parse_double(const std::string& text, const std::string& where) {
  size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0) throw std::runtime_error(where + ": not a number: '" + text + "'");
  return value;
}

// One row of nodes.csv: `bus.node, Vmag_volts, Vpu, angle_deg`.
struct ReferenceNode {
  std::string name;  // lower case, "bus.node"
  double vmag_v = 0, vpu = 0, angle_deg = 0;
};

inline std::vector<ReferenceNode> read_reference_nodes(const std::string& path) {
  const std::vector<std::string> lines = read_lines(path);
  std::vector<ReferenceNode> nodes;
  for (size_t i = 1; i < lines.size(); ++i) {  // line 0 is the header
    if (trim(lines[i]).empty()) continue;
    const std::vector<std::string> f = split(lines[i], ',');
    const std::string where = path + ":" + std::to_string(i + 1);
    if (f.size() < 4) throw std::runtime_error(where + ": expected 4 fields");
    nodes.push_back({lower(f[0]), parse_double(f[1], where), parse_double(f[2], where),
                     parse_double(f[3], where)});
  }
  return nodes;
}

// One row of vll.csv: `bus, pair ("1-2"), VLL_volts, VLL_pu..., angle_deg`.
struct ReferenceVll {
  std::string bus;  // lower case
  int node_a = 0, node_b = 0;
  double vll_v = 0, vll_pu = 0;
};

// Reads vll.csv. The per-unit column is found by its header name (it starts with "VLL_pu"),
// so a renamed or reordered column is not silently misread.
inline std::vector<ReferenceVll> read_reference_vll(const std::string& path) {
  const std::vector<std::string> lines = read_lines(path);
  if (lines.empty()) throw std::runtime_error(path + ": empty");
  const std::vector<std::string> header = split(lines[0], ',');
  int pu_col = -1, volts_col = -1;
  for (size_t c = 0; c < header.size(); ++c) {
    if (lower(header[c]).rfind("vll_pu", 0) == 0) pu_col = static_cast<int>(c);
    if (lower(header[c]) == "vll_volts") volts_col = static_cast<int>(c);
  }
  if (pu_col < 0 || volts_col < 0) throw std::runtime_error(path + ": no VLL_pu/VLL_volts column");
  std::vector<ReferenceVll> rows;
  for (size_t i = 1; i < lines.size(); ++i) {
    if (trim(lines[i]).empty()) continue;
    const std::vector<std::string> f = split(lines[i], ',');
    const std::string where = path + ":" + std::to_string(i + 1);
    if (f.size() <= static_cast<size_t>(std::max(pu_col, volts_col))) {
      throw std::runtime_error(where + ": too few fields");
    }
    const std::vector<std::string> pair = split(f[1], '-');
    if (pair.size() != 2) throw std::runtime_error(where + ": bad pair '" + f[1] + "'");
    rows.push_back({lower(f[0]), static_cast<int>(parse_double(pair[0], where)),
                    static_cast<int>(parse_double(pair[1], where)),
                    parse_double(f[static_cast<size_t>(volts_col)], where),
                    parse_double(f[static_cast<size_t>(pu_col)], where)});
  }
  return rows;
}

// Difference of two angles in degrees, wrapped into [0, 180] (so 179.99 vs -179.99 is 0.02).
inline double angle_difference_deg(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d < -180.0) d += 360.0;
  return std::abs(d);
}

constexpr double kPi = 3.14159265358979323846;

inline double angle_deg(std::complex<double> v) { return std::arg(v) * 180.0 / kPi; }

// "bus.node" (lower case) -> system node index.
inline std::unordered_map<std::string, int> node_index(const powerflow::Network& network) {
  std::unordered_map<std::string, int> index;
  for (int i = 0; i < network.num_nodes(); ++i) index[lower(network.node_name(i))] = i;
  return index;
}

// System node of `bus` with OpenDSS node number `number`, or -1.
inline int find_node(const powerflow::Network& network, const std::string& bus, int number) {
  const int b = network.find_bus(lower(bus));
  if (b < 0) return -1;
  for (int node : network.buses()[static_cast<size_t>(b)].nodes) {
    if (network.nodes()[static_cast<size_t>(node)].number == number) return node;
  }
  return -1;
}

struct Comparison {
  int compared = 0;
  std::vector<std::string> missing;  // reference rows we have no node (or bus pair) for
  double max_dvpu = 0;
  std::string worst_vpu;  // node (or "bus pair") of max_dvpu
  double max_dangle_deg = 0;
  std::string worst_angle;
};

// Compares every node of nodes.csv: |Vpu - Vpu_ref| on the bus's line-to-neutral base and
// the wrapped angle difference in degrees.
inline Comparison compare_nodes(const powerflow::PowerFlow& pf,
                                const std::vector<ReferenceNode>& reference) {
  const std::unordered_map<std::string, int> index = node_index(pf.network());
  Comparison result;
  for (const ReferenceNode& ref : reference) {
    const auto it = index.find(ref.name);
    if (it == index.end()) {
      result.missing.push_back(ref.name);
      continue;
    }
    ++result.compared;
    const double dv = std::abs(pf.vmag_pu(it->second) - ref.vpu);
    const double da = angle_difference_deg(
        angle_deg(pf.voltages()[static_cast<size_t>(it->second)]), ref.angle_deg);
    if (dv > result.max_dvpu || result.worst_vpu.empty()) {
      result.max_dvpu = std::max(dv, result.max_dvpu);
      result.worst_vpu = ref.name;
    }
    if (da > result.max_dangle_deg || result.worst_angle.empty()) {
      result.max_dangle_deg = std::max(da, result.max_dangle_deg);
      result.worst_angle = ref.name;
    }
  }
  return result;
}

// Line-to-line magnitude between two system nodes, per unit of sqrt(3) x the bus's
// line-to-neutral base (vll.csv's convention); 0 when the bus has no base.
inline double vll_pu(const powerflow::PowerFlow& pf, int node_a, int node_b) {
  const double vbase_ln = pf.node_vbase_v(node_a);
  if (vbase_ln <= 0) return 0;
  const auto& v = pf.voltages();
  return std::abs(v[static_cast<size_t>(node_a)] - v[static_cast<size_t>(node_b)]) /
         (std::sqrt(3.0) * vbase_ln);
}

// Compares every row of vll.csv (magnitudes only; the angle column is not compared).
inline Comparison compare_vll(const powerflow::PowerFlow& pf,
                              const std::vector<ReferenceVll>& reference) {
  Comparison result;
  for (const ReferenceVll& ref : reference) {
    const std::string label =
        ref.bus + " " + std::to_string(ref.node_a) + "-" + std::to_string(ref.node_b);
    const int a = find_node(pf.network(), ref.bus, ref.node_a);
    const int b = find_node(pf.network(), ref.bus, ref.node_b);
    if (a < 0 || b < 0) {
      result.missing.push_back(label);
      continue;
    }
    ++result.compared;
    const double dv = std::abs(vll_pu(pf, a, b) - ref.vll_pu);
    if (dv > result.max_dvpu || result.worst_vpu.empty()) {
      result.max_dvpu = std::max(dv, result.max_dvpu);
      result.worst_vpu = label;
    }
  }
  return result;
}

}  // namespace gridrl::test_support
