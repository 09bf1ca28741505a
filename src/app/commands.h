// The gridrl command-line interface: one function per subcommand.
#pragma once

#include <CLI/CLI.hpp>

namespace gridrl::app {

// Each register_* adds a subcommand to `app`; its callback runs the command and records the
// process exit code in *exit_code.
void register_solve(CLI::App& app, int* exit_code);
void register_bench(CLI::App& app, int* exit_code);
void register_evaluate(CLI::App& app, int* exit_code);
void register_compare(CLI::App& app, int* exit_code);
void register_train(CLI::App& app, int* exit_code);
void register_report(CLI::App& app, int* exit_code);
void register_sweep(CLI::App& app, int* exit_code);
void register_shapes(CLI::App& app, int* exit_code);
void register_simulate(CLI::App& app, int* exit_code);
void register_export(CLI::App& app, int* exit_code);
// Subcommands of `gridrl bench` (each in its own file).
void register_bench_env(CLI::App& bench, int* exit_code);
void register_bench_train(CLI::App& bench, int* exit_code);
void register_bench_qsts(CLI::App& bench, int* exit_code);

}  // namespace gridrl::app
