// gridrl bench: timing of the hot paths, as docs/benchmarks.md records them.
//
//   gridrl bench powerflow --model SCRIPT.dss   the RL step: set every load's P/Q, re-solve
//   gridrl bench env ...                        environment steps per second
//   gridrl bench train ...                      one PPO update and one whole iteration
//
// Each bench subcommand registers itself in register_bench() below. They print a table by
// default; with --json the last stdout line is one JSON object (for scripts and CI).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "app/cli_support.h"
#include "app/commands.h"
#include "common/error.h"
#include "powerflow/solver.h"
#include "session/feeder.h"
#include "session/session.h"

namespace gridrl::app {
namespace {

using Clock = std::chrono::steady_clock;

double elapsed_us(Clock::time_point start, Clock::time_point end) {
  return std::chrono::duration<double, std::micro>(end - start).count();
}

double median(std::vector<double> xs) {
  if (xs.empty()) return 0;
  const size_t mid = xs.size() / 2;
  std::nth_element(xs.begin(), xs.begin() + static_cast<long>(mid), xs.end());
  return xs[mid];
}

// U(lo, hi) from the raw 64-bit draws: the top 53 bits make a double in [0, 1). Our own
// conversion (not std::uniform_real_distribution) so the sequence is the same everywhere.
double uniform(std::mt19937_64& rng, double lo, double hi) {
  const double u = static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
  return lo + (hi - lo) * u;
}

struct LoadBase {
  int injection = 0;
  double p_kw = 0, q_kvar = 0;
};

struct StepStats {
  double step_us = 0;  // median
  double iterations_mean = 0;
  int failures = 0;
};

struct PowerflowBench {
  int nodes = 0, loads = 0, steps = 0;
  double solve_us = 0;
  // One pair of triangular solves with Y's factors, per right-hand side: alone, and carried
  // 2 and 4 at a time (SparseLU::solve_many, what environments sharing Y could use).
  double lu_solve_us = 0, lu_solve_x2_us = 0, lu_solve_x4_us = 0;
  int solve_iterations = 0;
  StepStats loose, tight;
};

std::vector<LoadBase> enabled_loads(powerflow::PowerFlow& pf, size_t num_loads) {
  std::vector<LoadBase> out;
  for (size_t i = 0; i < num_loads; ++i) {
    const int k = pf.load_injection(i);
    if (k < 0) continue;
    out.push_back({k, pf.injection_p_kw(k), pf.injection_q_kvar(k)});
  }
  return out;
}

void restore_base(powerflow::PowerFlow& pf, const std::vector<LoadBase>& loads) {
  for (const LoadBase& l : loads) pf.set_injection_power(l.injection, l.p_kw, l.q_kvar);
}

// Median warm re-solve of the unchanged case: what a solve costs when nothing moved.
double time_resolve_us(powerflow::PowerFlow& pf, const powerflow::SolveOptions& options,
                       int repeats, int* iterations) {
  std::vector<double> us(static_cast<size_t>(repeats));
  for (int r = 0; r < repeats; ++r) {
    const Clock::time_point t0 = Clock::now();
    const powerflow::SolveSummary s = pf.solve(options);
    us[static_cast<size_t>(r)] = elapsed_us(t0, Clock::now());
    *iterations = s.iterations;
  }
  return median(std::move(us));
}

// Median time of solving k right-hand sides (the present voltages) with Y's factors, per side.
// The sides are restored before each timed solve, outside the clock.
double time_lu_solve_us(const powerflow::PowerFlow& pf, int k, int repeats) {
  const std::vector<powerflow::cplx>& v = pf.voltages();
  std::vector<std::vector<powerflow::cplx>> sides(static_cast<size_t>(k), v);
  std::vector<powerflow::cplx*> ptrs;
  for (auto& side : sides) ptrs.push_back(side.data());
  std::vector<double> us(static_cast<size_t>(repeats));
  for (int r = 0; r < repeats; ++r) {
    for (auto& side : sides) std::copy(v.begin(), v.end(), side.begin());
    const Clock::time_point t0 = Clock::now();
    if (k == 1) {
      pf.factors().solve(ptrs[0]);
    } else {
      pf.factors().solve_many(ptrs.data(), k);
    }
    us[static_cast<size_t>(r)] = elapsed_us(t0, Clock::now()) / k;
  }
  return median(std::move(us));
}

// The RL step: every load at base x U(0.8, 1.2) (kW and kvar drawn independently), then a
// warm-started solve. The draws happen before the clock starts: the bench times the engine.
// That the step allocates nothing is a test's to prove (tests/alloc), not a timing's.
StepStats time_steps(powerflow::PowerFlow& pf, const std::vector<LoadBase>& loads,
                     powerflow::SolveOptions options, double tolerance, int steps,
                     std::uint64_t seed) {
  options.tolerance = tolerance;
  std::mt19937_64 rng(seed);
  std::vector<double> factors(2 * loads.size());
  std::vector<double> us(static_cast<size_t>(steps));
  StepStats stats;
  long iterations = 0;
  for (int s = 0; s < steps; ++s) {
    for (double& f : factors) f = uniform(rng, 0.8, 1.2);
    const Clock::time_point t0 = Clock::now();
    for (size_t i = 0; i < loads.size(); ++i) {
      pf.set_injection_power(loads[i].injection, loads[i].p_kw * factors[2 * i],
                             loads[i].q_kvar * factors[2 * i + 1]);
    }
    const powerflow::SolveSummary summary = pf.solve(options);
    us[static_cast<size_t>(s)] = elapsed_us(t0, Clock::now());
    iterations += summary.iterations;
    if (!summary.converged()) ++stats.failures;
  }
  stats.step_us = median(std::move(us));
  stats.iterations_mean = steps > 0 ? static_cast<double>(iterations) / steps : 0;
  return stats;
}

PowerflowBench run_powerflow_bench(const std::string& script, std::uint64_t seed, int steps,
                                   int acceleration_depth) {
  session::Session session;
  session::load_feeder(&session, session::FeederSpec{script, seed});
  session.ensure_solved();  // the script's first solve: RegControl/CapControl act here
  if (!session.last().last.converged()) {
    throw Error("bench: the base case did not converge: " + session.last().last.report());
  }
  // From here on controls are frozen: we call PowerFlow::solve, never the control loop.
  powerflow::PowerFlow& pf = session.powerflow();
  powerflow::SolveOptions options = session.options();
  if (acceleration_depth >= 0) {
    options.acceleration = acceleration_depth > 0;
    options.acceleration_depth = acceleration_depth;
  }
  const std::vector<LoadBase> loads = enabled_loads(pf, session.circuit().loads.size());

  PowerflowBench b;
  b.nodes = pf.network().num_nodes();
  b.loads = static_cast<int>(loads.size());
  b.steps = steps;
  b.solve_us = time_resolve_us(pf, options, std::max(steps, 100), &b.solve_iterations);
  b.lu_solve_us = time_lu_solve_us(pf, 1, std::max(steps, 100));
  b.lu_solve_x2_us = time_lu_solve_us(pf, 2, std::max(steps, 100));
  b.lu_solve_x4_us = time_lu_solve_us(pf, 4, std::max(steps, 100));
  b.loose = time_steps(pf, loads, options, 1e-4, steps, seed);
  restore_base(pf, loads);
  (void)pf.solve(options);
  b.tight = time_steps(pf, loads, options, 1e-8, steps, seed);
  restore_base(pf, loads);
  return b;
}

void print_table(const PowerflowBench& b, const std::string& model) {
  std::printf("model              %s\n", model.c_str());
  std::printf("nodes, loads       %d, %d\n", b.nodes, b.loads);
  std::printf("solve_us           %10.2f   warm re-solve, unchanged case (%d iterations)\n",
              b.solve_us, b.solve_iterations);
  std::printf("lu_solve_us        %10.2f   triangular solves of one right-hand side\n",
              b.lu_solve_us);
  std::printf("lu_solve_x2_us     %10.2f   the same, 2 sides at a time, per side\n",
              b.lu_solve_x2_us);
  std::printf("lu_solve_x4_us     %10.2f   the same, 4 sides at a time, per side\n",
              b.lu_solve_x4_us);
  std::printf("step_us            %10.2f   set all loads' P/Q, solve to 1e-4 (median of %d)\n",
              b.loose.step_us, b.steps);
  std::printf("iterations_mean    %10.2f\n", b.loose.iterations_mean);
  std::printf("failures           %10d\n", b.loose.failures);
  std::printf(
      "step_us_tight      %10.2f   same steps solved to 1e-8 (%.2f iterations, %d "
      "failures)\n",
      b.tight.step_us, b.tight.iterations_mean, b.tight.failures);
}

nlohmann::json to_json(const PowerflowBench& b, const std::string& model, std::uint64_t seed) {
  nlohmann::json j;
  j["bench"] = "powerflow";
  j["model"] = model;
  j["seed"] = seed;
  j["steps"] = b.steps;
  j["nodes"] = b.nodes;
  j["loads"] = b.loads;
  j["solve_us"] = b.solve_us;
  j["solve_iterations"] = b.solve_iterations;
  j["lu_solve_us"] = b.lu_solve_us;
  j["lu_solve_x2_us"] = b.lu_solve_x2_us;
  j["lu_solve_x4_us"] = b.lu_solve_x4_us;
  j["step_us"] = b.loose.step_us;
  j["iterations_mean"] = b.loose.iterations_mean;
  j["failures"] = b.loose.failures;
  j["step_us_tight"] = b.tight.step_us;
  j["iterations_mean_tight"] = b.tight.iterations_mean;
  j["failures_tight"] = b.tight.failures;
  return j;
}

void register_bench_powerflow(CLI::App& bench, int* exit_code) {
  auto* cmd = bench.add_subcommand(
      "powerflow",
      "Time the power flow as an RL step uses it. Runs the script (its first solve lets\n"
      "RegControl/CapControl act), then freezes controls and reports: solve_us (median warm\n"
      "re-solve of the unchanged case), step_us (median of: every load's kW and kvar set to\n"
      "base x U(0.8, 1.2), then solve to 1e-4), iterations_mean, step_us_tight (same at 1e-8).\n"
      "That the step allocates nothing is a test's (gridrl_alloc_tests, docs/benchmarks.md).");
  auto model = std::make_shared<std::string>();
  auto builtin = std::make_shared<bool>(false);
  auto steps = std::make_shared<int>(1000);
  auto seed = std::make_shared<std::uint64_t>(1);
  auto json = std::make_shared<bool>(false);
  auto depth = std::make_shared<int>(-1);
  cmd->add_option("--model", *model, "OpenDSS script (.dss) of the feeder");
  cmd->add_flag("--builtin", *builtin, "Use gridrl's built-in synthetic feeder");
  cmd->add_option("--steps", *steps, "Random load steps to time (>= 1)")
      ->capture_default_str()
      ->check(whole_at_least(1, "load steps to time"));
  cmd->add_option("--seed", *seed, "Seed of the load draws (and of the built-in feeder)")
      ->capture_default_str();
  cmd->add_flag("--json", *json, "Print the figures as one JSON object on the last line");
  cmd->add_option("--acceleration-depth", *depth,
                  "Anderson history length of the timed solves (0: plain fixed point; default: "
                  "SolveOptions' default)")
      ->check(CLI::Range(0, powerflow::AndersonMixer::kMaxDepth));
  cmd->callback([=] {
    if (model->empty() == !*builtin) {
      throw Error("bench powerflow needs exactly one of --model SCRIPT or --builtin");
    }
    const std::string name = *builtin ? "builtin" : *model;
    const PowerflowBench b = run_powerflow_bench(*builtin ? "" : *model, *seed, *steps, *depth);
    if (*json) {
      std::printf("%s\n", to_json(b, name, *seed).dump().c_str());
    } else {
      print_table(b, name);
    }
    // Non-converged RL steps are a defect; at 1e-8 the iteration limit may legitimately bind.
    *exit_code = b.loose.failures > 0 ? 1 : 0;
  });
}

}  // namespace

void register_bench(CLI::App& app, int* exit_code) {
  auto* bench = app.add_subcommand("bench", "Time gridrl's hot paths (see docs/benchmarks.md)");
  bench->require_subcommand(1);
  register_bench_powerflow(*bench, exit_code);
  register_bench_env(*bench, exit_code);   // src/app/cmd_bench_env.cc
  register_bench_qsts(*bench, exit_code);  // src/app/cmd_bench_qsts.cc
#if GRIDRL_WITH_TORCH
  register_bench_train(*bench, exit_code);  // src/app/cmd_bench_train.cc
#endif
}

}  // namespace gridrl::app
