// gridrl: decentralized RL control of PV inverters on unbalanced distribution feeders.
#include <cstdio>
#include <exception>

#include "app/cli_support.h"
#include "app/commands.h"
#include "common/error.h"
#include "common/log.h"
#include "dist/world.h"

#ifndef GRIDRL_VERSION
#define GRIDRL_VERSION "unknown"
#endif

int main(int argc, char** argv) {
  CLI::App app{
      "gridrl: exact three-phase power flow for OpenDSS feeders, and learned decentralized\n"
      "control of PV smart inverters compared with IEEE 1547 Volt-VAR / Volt-Watt."};
  app.require_subcommand(1);
  app.footer(
      "Environment: GRIDRL_CACHE_DIR=DIR keeps the regulator pass of each feeder and load data\n"
      "(default $XDG_CACHE_HOME/gridrl, else ~/.cache/gridrl; keyed by the script, the data and\n"
      "this build, so never stale); GRIDRL_CACHE=off computes it every run.");
  app.set_version_flag("--version", std::string("gridrl ") + GRIDRL_VERSION);
  bool verbose = false, quiet = false;
  app.add_flag("-v,--verbose", verbose, "Print progress and informational messages");
  app.add_flag("-q,--quiet", quiet, "Print errors only");
  int exit_code = 0;
  gridrl::app::register_solve(app, &exit_code);
  gridrl::app::register_evaluate(app, &exit_code);
  gridrl::app::register_compare(app, &exit_code);
  gridrl::app::register_simulate(app, &exit_code);
#if GRIDRL_WITH_TORCH
  gridrl::app::register_train(app, &exit_code);
  gridrl::app::register_export(app, &exit_code);
#endif
  gridrl::app::register_report(app, &exit_code);
  gridrl::app::register_sweep(app, &exit_code);
  gridrl::app::register_shapes(app, &exit_code);
  gridrl::app::register_bench(app, &exit_code);
  app.parse_complete_callback([&] {
    gridrl::log::set_level(verbose
                               ? gridrl::log::Level::kInfo
                               : (quiet ? gridrl::log::Level::kError : gridrl::log::Level::kWarn));
  });
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: %s\n",
                 gridrl::app::explain_parse_error(app, e, argc, argv).c_str());
    return 2;
  } catch (const gridrl::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    gridrl::dist::abort_run_if_distributed(2);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    gridrl::dist::abort_run_if_distributed(3);
    return 3;
  }
  return exit_code;
}
