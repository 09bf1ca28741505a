// gridrl bench qsts: a time-series script timed in gridrl and in OpenDSS itself, side by side
// in the same run, with the last step's voltages compared as a check that both did the same.
//
//   gridrl bench qsts --model Master.dss -c "Redirect DIR/loadshapes.dss"
//       -c "Set mode=yearly" -c Solve
//
// Both engines compile the script (timed apart), then run the commands (timed: the Solves).
// OpenDSS runs through dss-python (the DSS C-API engine) in a Python interpreter that has it;
// without one the gridrl figures are printed alone, saying why.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/commands.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/strings.h"
#include "session/session.h"

namespace gridrl::app {
namespace {

// Runs argv[1] then the commands in argv[2:] through OpenDSS; prints one JSON object.
const char* const kOpenDssRunner = R"PY(
import json, sys, time
try:
    from dss import DSS
except ImportError as e:
    print(json.dumps({"error": "dss-python is not importable: %s" % e}))
    sys.exit(0)
text = DSS.Text
DSS.AllowForms = False
t0 = time.perf_counter()
text.Command = "clear"
text.Command = 'compile "%s"' % sys.argv[1]
t1 = time.perf_counter()
each = []
for c in sys.argv[2:]:
    tc = time.perf_counter()
    text.Command = c
    each.append(time.perf_counter() - tc)
t2 = time.perf_counter()
ckt = DSS.ActiveCircuit
print(json.dumps({"compile_s": t1 - t0, "run_s": t2 - t1, "command_s": each, "converged": ckt.Solution.Converged,
                  "hour": ckt.Solution.Hour, "sec": ckt.Solution.Seconds,
                  "nodes": list(ckt.AllNodeNames), "vpu": list(ckt.AllBusVmagPu),
                  "version": DSS.Version.splitlines()[0]}))
)PY";

struct EngineRun {
  double compile_s = 0, run_s = 0;
  std::vector<double> command_s;  // each -c command's seconds
  int steps = 0;
  std::map<std::string, double> vpu;  // node name (lower case) -> pu voltage at the end
  std::string version, unavailable;   // why OpenDSS did not run, when it did not
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

EngineRun run_gridrl(const std::string& model, const std::vector<std::string>& commands) {
  EngineRun r;
  session::Session s;
  s.on_step = [&r](const powerflow::TimeStep&, powerflow::PowerFlow&) { ++r.steps; };
  auto t0 = std::chrono::steady_clock::now();
  s.run_file(model);
  r.compile_s = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  for (const std::string& c : commands) {
    const auto tc = std::chrono::steady_clock::now();
    s.interpreter().run_command(c, SourceLocation{"-c", 0});
    r.command_s.push_back(seconds_since(tc));
  }
  s.ensure_solved();
  r.run_s = seconds_since(t0);
  const powerflow::PowerFlow& pf = s.powerflow();
  for (int n = 0; n < pf.network().num_nodes(); ++n) {
    r.vpu[to_lower(pf.network().node_name(n))] = pf.vmag_pu(n);
  }
  r.version = std::string("gridrl ") + GRIDRL_VERSION;
  return r;
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

EngineRun run_opendss(const std::string& python, const std::string& model,
                      const std::vector<std::string>& commands) {
  EngineRun r;
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::string stem = (dir / ("gridrl_opendss_" + std::to_string(::getpid()))).string();
  write_file_atomic(stem + ".py", kOpenDssRunner);
  std::string cmd = shell_quote(python) + " " + shell_quote(stem + ".py") + " " +
                    shell_quote(std::filesystem::absolute(model).string());
  for (const std::string& c : commands) cmd += " " + shell_quote(c);
  const int rc = std::system(
      (cmd + " > " + shell_quote(stem + ".json") + " 2> " + shell_quote(stem + ".err")).c_str());
  std::ifstream out(stem + ".json"), err(stem + ".err");
  const std::string text((std::istreambuf_iterator<char>(out)), std::istreambuf_iterator<char>());
  const std::string why((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  std::filesystem::remove(stem + ".py");
  std::filesystem::remove(stem + ".json");
  std::filesystem::remove(stem + ".err");
  if (rc != 0 || text.empty()) {
    r.unavailable = python + " failed (status " + std::to_string(rc) + "): " + trim(why);
    return r;
  }
  const nlohmann::json j = nlohmann::json::parse(text);
  if (j.contains("error")) {
    r.unavailable = j["error"].get<std::string>();
    return r;
  }
  r.compile_s = j["compile_s"];
  r.run_s = j["run_s"];
  r.command_s = j["command_s"].get<std::vector<double>>();
  r.version = j["version"];
  const auto& nodes = j["nodes"];
  const auto& vpu = j["vpu"];
  for (size_t k = 0; k < nodes.size() && k < vpu.size(); ++k) {
    r.vpu[to_lower(nodes[k].get<std::string>())] = vpu[k].get<double>();
  }
  return r;
}

// The largest |V| difference over the nodes both engines have (pu), and how many they share.
double max_difference(const EngineRun& a, const EngineRun& b, int* shared) {
  double worst = 0;
  *shared = 0;
  for (const auto& [node, v] : b.vpu) {
    const auto it = a.vpu.find(node);
    if (it == a.vpu.end()) continue;
    ++*shared;
    worst = std::max(worst, std::fabs(it->second - v));
  }
  return worst;
}

std::string default_python() {
  const char* home = std::getenv("HOME");
  if (home != nullptr) {
    const std::string venv = std::string(home) + "/.cache/gridrl-python/bin/python";
    if (std::filesystem::exists(venv)) return venv;
  }
  return "/usr/bin/python3";
}

}  // namespace

void register_bench_qsts(CLI::App& bench, int* exit_code) {
  auto* cmd = bench.add_subcommand(
      "qsts",
      "Time a time-series (QSTS) script in gridrl and in OpenDSS itself in the same run: both\n"
      "compile --model (timed apart), then run the -c commands (timed), e.g.\n"
      "  -c \"Redirect DIR/loadshapes.dss\" -c \"Set mode=yearly\" -c Solve\n"
      "(gridrl shapes writes DIR). Prints seconds, steps per second, the speed-up and the largest\n"
      "difference of the last step's node voltages. OpenDSS runs through dss-python.");
  auto model = std::make_shared<std::string>();
  auto commands = std::make_shared<std::vector<std::string>>();
  auto python = std::make_shared<std::string>(default_python());
  auto json = std::make_shared<bool>(false);
  cmd->add_option("--model", *model, "OpenDSS script (.dss) of the feeder")->required();
  cmd->add_option("-c,--command", *commands, "Command to run and time after the script (repeat)");
  cmd->add_option("--opendss-python", *python,
                  "Python interpreter with dss-python (scripts/setup installs one)")
      ->capture_default_str();
  cmd->add_flag("--json", *json, "Print the figures as one JSON object");
  cmd->callback([=] {
    if (!std::filesystem::exists(*model)) throw Error("file not found: " + *model);
    const EngineRun g = run_gridrl(*model, *commands);
    const EngineRun o = run_opendss(*python, *model, *commands);
    nlohmann::json j;
    j["model"] = *model;
    j["steps"] = g.steps;
    j["commands"] = *commands;
    j["gridrl"] = {{"compile_s", g.compile_s},
                   {"run_s", g.run_s},
                   {"command_s", g.command_s},
                   {"version", g.version}};
    int shared = 0;
    double dv = 0;
    if (o.unavailable.empty()) {
      dv = max_difference(g, o, &shared);
      j["opendss"] = {{"compile_s", o.compile_s},
                      {"run_s", o.run_s},
                      {"command_s", o.command_s},
                      {"version", o.version}};
      j["speedup"] = o.run_s / g.run_s;
      j["max_dv_pu_last_step"] = dv;
      j["nodes_compared"] = shared;
    } else {
      j["opendss"] = {{"unavailable", o.unavailable}};
    }
    if (*json) {
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("%-8s %10s %10s %12s  %s\n", "engine", "compile_s", "run_s", "steps/s",
                  "version");
      std::printf("%-8s %10.3f %10.3f %12.0f  %s\n", "gridrl", g.compile_s, g.run_s,
                  g.steps / g.run_s, g.version.c_str());
      if (o.unavailable.empty()) {
        std::printf("%-8s %10.3f %10.3f %12.0f  %s\n", "OpenDSS", o.compile_s, o.run_s,
                    g.steps / o.run_s, o.version.c_str());
        std::printf("%d steps; gridrl %.2fx faster; last step: max |dV| %.2g pu over %d nodes\n",
                    g.steps, o.run_s / g.run_s, dv, shared);
        for (size_t k = 0; k < commands->size() && k < o.command_s.size(); ++k) {
          std::printf("  %-40.40s gridrl %8.3f s  OpenDSS %8.3f s\n", (*commands)[k].c_str(),
                      g.command_s[k], o.command_s[k]);
        }
      } else {
        std::printf("%d steps; OpenDSS not run: %s\n", g.steps, o.unavailable.c_str());
      }
    }
    *exit_code = 0;
  });
}

}  // namespace gridrl::app
