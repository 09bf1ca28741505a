// gridrl solve: run an OpenDSS script (or the built-in feeder) and report the solution.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "app/cli_support.h"
#include "app/commands.h"
#include "app/series_csv.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/log.h"
#include "powerflow/controls.h"
#include "powerflow/tap_export.h"
#include "session/feeder.h"
#include "session/session.h"

namespace gridrl::app {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

void print_csv(session::Session& s) {
  powerflow::PowerFlow& pf = s.powerflow();
  const powerflow::Network& net = pf.network();
  std::printf("bus.node,Vmag_volts,Vpu,angle_deg\n");
  for (int node = 0; node < net.num_nodes(); ++node) {
    const std::complex<double> v = pf.voltages()[static_cast<size_t>(node)];
    std::printf("%s,%.6f,%.9f,%.6f\n", net.node_name(node).c_str(), std::abs(v), pf.vmag_pu(node),
                std::arg(v) * kRadToDeg);
  }
}

// On stderr, whatever the output mode.
void warn_if_implausible(session::Session& s) {
  powerflow::PowerFlow& pf = s.powerflow();
  int lo = -1;
  for (int node = 0; node < pf.network().num_nodes(); ++node) {
    if (pf.node_vbase_v(node) <= 0) continue;
    if (lo < 0 || pf.vmag_pu(node) < pf.vmag_pu(lo)) lo = node;
  }
  if (lo >= 0 && pf.vmag_pu(lo) < 0.5) {
    log::warn("the lowest voltage is " + std::to_string(pf.vmag_pu(lo)) + " pu (at " +
              pf.network().node_name(lo) +
              "): the circuit is implausibly loaded (loads below vlowpu draw constant "
              "impedance, as in OpenDSS)");
  }
}

// The circuit's name in OpenDSS's export file names: as New Circuit spelled it.
const std::string& export_name(const model::Circuit& c) {
  return c.name_as_written.empty() ? c.name : c.name_as_written;
}

// The folder an export option names, created when missing; an Error naming the option when
// it cannot be.
void create_output_dir(const char* option, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(std::string(option) + ": cannot create " + dir + ": " + ec.message());
}

// Every Monitor's samples as a CSV in `dir` (created when missing).
void write_monitors(session::Session& s, const std::string& dir) {
  const powerflow::MonitorRecorder* m = s.monitors();
  const size_t defined = s.circuit().monitors.size();
  if (m == nullptr) {
    if (defined > 0) log::warn("--monitors: no time step was solved, so no Monitor has samples");
    return;
  }
  create_output_dir("--monitors", dir);
  for (size_t k = 0; k < m->size(); ++k) {
    write_file_atomic(
        (std::filesystem::path(dir) / m->file_name(export_name(s.circuit()), k)).string(),
        m->csv(k));
  }
  std::fprintf(stderr, "wrote %zu monitor file(s) of %d sample(s) to %s\n", m->size(), m->samples(),
               dir.c_str());
}

// The EnergyMeters' registers as OpenDSS's Export Meters writes them, in `dir`.
void write_meters(session::Session& s, const std::string& dir) {
  const powerflow::EnergyMeterRecorder* m = s.meters();
  if (m == nullptr) {
    if (s.circuit().energymeters.size() > 0) {
      log::warn(
          "--meters: no daily or yearly time step was solved, so no EnergyMeter has "
          "registers");
    }
    return;
  }
  create_output_dir("--meters", dir);
  const model::Circuit& c = s.circuit();
  const std::string file = powerflow::EnergyMeterRecorder::file_name(export_name(c));
  write_file_atomic((std::filesystem::path(dir) / file).string(), m->export_csv(s.circuit()));
  std::fprintf(stderr, "wrote %zu meter(s), %d sample(s), to %s\n", m->size(), m->samples(),
               (std::filesystem::path(dir) / file).string().c_str());
}

// Every RegControl's tap as OpenDSS's Export Taps writes them, in `dir`.
void write_taps(const model::Circuit& c, const std::string& dir) {
  create_output_dir("--taps", dir);
  const std::string path =
      (std::filesystem::path(dir) / powerflow::taps_file_name(export_name(c))).string();
  write_file_atomic(path, powerflow::export_taps_csv(c));
  std::fprintf(stderr, "wrote the taps of %zu RegControl(s) to %s\n", c.regcontrols.size(),
               path.c_str());
}

// Tap changes per RegControl and steps switched per Capacitor over the last time-mode Solve.
void print_operations(const model::Circuit& circuit, const powerflow::TimeSeriesSummary& ts) {
  for (size_t k = 0; k < ts.tap_operations.size(); ++k) {
    std::printf("operations   RegControl.%s: %d tap change(s)\n",
                circuit.regcontrols.items()[k].name.c_str(), ts.tap_operations[k]);
  }
  for (size_t k = 0; k < ts.capacitor_switchings.size(); ++k) {
    std::printf("operations   Capacitor.%s: %d step(s) switched\n",
                circuit.capacitors.items()[k].name.c_str(), ts.capacitor_switchings[k]);
  }
}

void print_summary(session::Session& s) {
  powerflow::PowerFlow& pf = s.powerflow();
  const powerflow::Network& net = pf.network();
  const powerflow::ControlSummary& c = s.last();
  model::Circuit& circuit = s.circuit();
  std::printf("circuit      %s: %zu buses, %d nodes, %zu loads, %zu lines, %zu transformers\n",
              circuit.name.c_str(), net.buses().size(), net.num_nodes(), circuit.loads.size(),
              circuit.lines.size(), circuit.transformers.size());
  if (circuit.settings.mode != model::SolveMode::kSnapshot) {
    const powerflow::TimeSeriesSummary& ts = s.last_series();
    std::printf(
        "time series  %s: %d step(s) of %g s in the last Solve, %d power-flow iterations; "
        "clock at hour %d + %g s (figures below: the last step)\n",
        model::solve_mode_name(circuit.settings.mode), ts.steps, circuit.settings.step_s,
        ts.total_iterations, circuit.settings.time.hour, circuit.settings.time.sec);
    print_operations(circuit, ts);
  }
  std::printf("solution     %s\n", c.last.report().c_str());
  std::printf("controls     %d control iteration(s), %d power-flow iterations in all%s\n",
              c.control_iterations, c.total_iterations,
              c.controls_settled ? "" : " (NOT settled: MaxControlIter reached)");
  const std::complex<double> src = pf.source_power_kva();
  std::complex<double> load(0, 0);
  for (int k = 0; k < pf.num_injections(); ++k) load += pf.injection_power_kva(k);
  std::printf("source       %.3f kW  %.3f kvar\n", src.real(), src.imag());
  std::printf("loads        %.3f kW  %.3f kvar\n", load.real(), load.imag());
  std::printf("losses       %.3f kW  %.3f kvar\n", (src - load).real(), (src - load).imag());
  int lo = -1, hi = -1;
  for (int node = 0; node < net.num_nodes(); ++node) {
    if (pf.node_vbase_v(node) <= 0) continue;
    if (lo < 0 || pf.vmag_pu(node) < pf.vmag_pu(lo)) lo = node;
    if (hi < 0 || pf.vmag_pu(node) > pf.vmag_pu(hi)) hi = node;
  }
  if (lo >= 0) {
    std::printf("lowest       %.6f pu at %s\n", pf.vmag_pu(lo), net.node_name(lo).c_str());
    std::printf("highest      %.6f pu at %s\n", pf.vmag_pu(hi), net.node_name(hi).c_str());
  }
  for (size_t k = 0; k < circuit.regcontrols.size(); ++k) {
    const model::RegControl& rc = circuit.regcontrols.items()[k];
    const model::Transformer* t = circuit.transformers.find(rc.transformer);
    if (t == nullptr || !rc.enabled) continue;
    const int w = powerflow::regulated_winding(rc);
    std::printf("regulator    %s: tap %+d (%.5f pu), sees %.2f V for vreg %.1f +- %.1f",
                rc.name.c_str(), powerflow::tap_position(*t, w),
                t->windings[static_cast<size_t>(w)].tap, powerflow::regulator_sensed_voltage(pf, k),
                rc.vreg, rc.band / 2);
    if (rc.in_reverse_mode || rc.in_cogen_mode) {
      std::printf(", in %s mode (revvreg %.1f +- %.1f%s)",
                  rc.in_reverse_mode ? "reverse" : "cogeneration", rc.rev_vreg, rc.rev_band / 2,
                  rc.rev_neutral ? ", to neutral" : "");
    }
    std::printf("\n");
  }
  for (const std::string& a : c.actions) std::printf("action       %s\n", a.c_str());
}

}  // namespace

void register_solve(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand(
      "solve",
      "Run an OpenDSS script and report the power flow. The script's commands run in order;\n"
      "it is solved where it says Solve (a snapshot, or Number steps in Mode=Daily, Yearly or\n"
      "Duty; RegControl/CapControl act as ControlMode says, static by default, or time) and\n"
      "once at the end if it never does.");
  auto script = std::make_shared<std::string>();
  auto csv = std::make_shared<bool>(false);
  auto builtin = std::make_shared<bool>(false);
  auto seed = std::make_shared<std::uint64_t>(1);
  auto tolerance = std::make_shared<double>(0);
  auto commands = std::make_shared<std::vector<std::string>>();
  auto series = std::make_shared<std::string>();
  auto monitors = std::make_shared<std::string>();
  auto meters = std::make_shared<std::string>();
  auto taps = std::make_shared<std::string>();
  cmd->add_option("script", *script, "OpenDSS script (.dss) to run");
  cmd->add_flag("--builtin", *builtin,
                "Use gridrl's built-in synthetic feeder instead of a script");
  cmd->add_option("--seed", *seed, "Seed of the built-in feeder")->capture_default_str();
  cmd->add_flag("--csv", *csv,
                "Print node voltages as CSV: bus.node,Vmag_volts,Vpu,angle_deg (Vpu on the bus's "
                "line-to-neutral base)");
  cmd->add_option("--tolerance", *tolerance,
                  "After the script, re-solve to this tolerance (pu) with up to 500 iterations, as "
                  "OpenDSS reference answers are computed (e.g. 1e-10)")
      ->check(real_between(0, 0.1, "the convergence tolerance of the re-solve in pu, e.g. 1e-10"));
  cmd->add_option("--csv-series", *series,
                  "Write every node's voltage (pu) at every time step (Mode=Daily/Yearly/Duty "
                  "solves) to FILE as CSV: step,hour,sec,<bus.node>...; a run without time steps "
                  "writes its final solution as step 0. Written atomically");
  cmd->add_option("--monitors", *monitors,
                  "After the run, write every Monitor's samples to DIR as OpenDSS's Export "
                  "Monitors does (<circuit>_Mon_<name>_1.csv: hour, t(sec), its channels; modes "
                  "0, 1, 2, 3, 6, 9, 11 and their masks), atomically");
  cmd->add_option("--meters", *meters,
                  "After the run, write every EnergyMeter's registers to DIR as OpenDSS's Export "
                  "Meters does (<circuit>_EXP_METERS.csv: Year, LDCurve, Hour, Meter, then its "
                  "registers), atomically");
  cmd->add_option("--taps", *taps,
                  "After the run, write every RegControl's tap to DIR as OpenDSS's Export Taps "
                  "does (<circuit>_EXP_Taps.csv: Name, RegControl, Tap, Min, Max, Step, Position, "
                  "Winding, Direction, CogenMode), atomically");
  cmd->add_option("-c,--command", *commands,
                  "OpenDSS command to run after the script (repeatable), e.g. "
                  "\"Transformer.reg1.taps=[1 1.05]\"");
  cmd->callback([=] {
    if (script->empty() == !*builtin) {
      throw Error("solve needs exactly one of SCRIPT or --builtin (see gridrl solve --help)");
    }
    session::Session session;
    std::unique_ptr<SeriesCsv> series_csv;
    if (!series->empty()) {
      series_csv = std::make_unique<SeriesCsv>(*series);
      session.on_step = [&series_csv](const powerflow::TimeStep& step, powerflow::PowerFlow& pf) {
        series_csv->add_step(step, pf);
      };
    }
    session::load_feeder(&session, session::FeederSpec{*builtin ? "" : *script, *seed});
    for (const std::string& c : *commands) {
      session.interpreter().run_command(c, SourceLocation{"--command", 0});
    }
    if (*tolerance > 0) {
      session.circuit().settings.tolerance = *tolerance;
      session.circuit().settings.max_iterations = 500;
      session.solve();
    }
    session.ensure_solved();
    const powerflow::ControlSummary& last = session.last();
    if (!last.last.converged()) {
      std::fprintf(stderr, "error: the power flow did not converge: %s\n",
                   last.last.report().c_str());
      *exit_code = 1;
      return;
    }
    warn_if_implausible(session);
    if (series_csv) series_csv->finish(session.powerflow(), session.circuit().settings.time);
    if (!monitors->empty()) write_monitors(session, *monitors);
    if (!meters->empty()) write_meters(session, *meters);
    if (!taps->empty()) write_taps(session.circuit(), *taps);
    if (*csv) {
      print_csv(session);
    } else {
      print_summary(session);
    }
  });
}

}  // namespace gridrl::app
