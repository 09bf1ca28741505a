// gridrl bench env: environment steps per second, one thread and the vector env on all cores.
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "app/cli_support.h"
#include "app/commands.h"
#include "app/problem_options.h"
#include "env/rng.h"
#include "env/vector_env.h"

namespace gridrl::app {
namespace {

struct EnvBench {
  int agents = 0;
  long long single_steps = 0;
  double single_s = 0;
  int threads = 0, envs = 0;
  long long vector_steps = 0;    // in each of the two modes
  double vector_s = 0;           // solves shared (the vector env's default)
  double vector_unshared_s = 0;  // each environment solving alone
  long long failures = 0;
  long long single_iterations = 0;   // power-flow iterations over the single env's timed steps
  double shared_solve_fraction = 0;  // the vector env's (VectorEnv::shared_solve_fraction)
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Random actions in [-1, 1], episodes reset when done (resets are part of the cost).
EnvBench run(const problem::ProblemSettings& o, int steps, int threads) {
  const auto instance = problem::build_instance(o);
  EnvBench b;
  env::Rng rng(12345);
  {
    env::PvEnv e(instance);
    b.agents = e.num_agents();
    std::vector<double> a(static_cast<size_t>(2 * b.agents));
    e.reset(1);
    const auto t0 = std::chrono::steady_clock::now();
    for (int t = 0; t < steps; ++t) {
      for (double& x : a) x = rng.uniform(-1, 1);
      const env::StepResult r = e.step(a.data());
      b.single_iterations += r.iterations;
      if (r.done) e.reset();
    }
    b.single_s = seconds_since(t0);
    b.single_steps = steps;
    b.failures += e.powerflow_failures();
  }
  b.threads = threads;
  b.envs = 2 * threads;  // two envs per thread keeps every core busy between resets
  env::VectorEnv venv(instance, b.envs, threads);
  const int obs = venv.observation_size();
  std::vector<double> ob(static_cast<size_t>(b.envs * obs)), rw(static_cast<size_t>(b.envs));
  std::vector<double> a(static_cast<size_t>(b.envs * 2 * b.agents));
  std::unique_ptr<bool[]> done(new bool[static_cast<size_t>(b.envs)]);
  std::unique_ptr<bool[]> failed(new bool[static_cast<size_t>(b.envs)]);
  venv.reset(1, ob.data());
  // Shared and unshared solves in alternating blocks of the same run, so that a machine whose
  // speed drifts (a shared one) slows both alike: the ratio is what the sharing gains.
  const int rounds = std::max(1, steps / b.envs);
  auto run_rounds = [&](int n, bool shared) {
    venv.set_solve_sharing(shared);
    const auto t0 = std::chrono::steady_clock::now();
    for (int t = 0; t < n; ++t) {
      for (double& x : a) x = rng.uniform(-1, 1);
      venv.step(a.data(), ob.data(), rw.data(), done.get(), failed.get());
      for (int k = 0; k < b.envs; ++k) b.failures += failed[static_cast<size_t>(k)] ? 1 : 0;
    }
    (shared ? b.vector_s : b.vector_unshared_s) += seconds_since(t0);
  };
  for (int done_rounds = 0; done_rounds < rounds;) {
    const int n = std::min(100, rounds - done_rounds);
    run_rounds(n, true);
    run_rounds(n, false);
    done_rounds += n;
  }
  venv.set_solve_sharing(true);
  b.vector_steps = static_cast<long long>(rounds) * b.envs;
  b.shared_solve_fraction = venv.shared_solve_fraction();
  return b;
}

}  // namespace

void register_bench_env(CLI::App& bench, int* exit_code) {
  auto o = std::make_shared<problem::ProblemSettings>();
  auto steps = std::make_shared<int>(20000);
  auto threads =
      std::make_shared<int>(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  auto json = std::make_shared<bool>(false);
  auto* cmd = bench.add_subcommand(
      "env",
      "Environment steps per second with random actions on every agent (episode resets\n"
      "included): one environment on one thread (steps_per_s), then the vector env with two\n"
      "environments per thread on --threads threads (vector_steps_per_s), whose environments\n"
      "with the same regulator and capacitor states solve in lockstep, sharing passes over\n"
      "their factors (vector_shared_solve_fraction: the share of solves that did); timed in\n"
      "alternating blocks against the same vector env with every environment solving alone\n"
      "(vector_steps_per_s_unshared), so the ratio holds on a machine whose speed drifts.");
  add_problem_options(cmd, o.get());
  cmd->add_option("--steps", *steps, "Steps to time")
      ->capture_default_str()
      ->check(whole_at_least(1, "steps to time"));
  cmd->add_option("--threads", *threads, "Threads for the vector env")
      ->capture_default_str()
      ->check(whole_at_least(1, "threads"));
  cmd->add_flag("--json", *json, "Last stdout line: one JSON object with the figures");
  cmd->callback([=] {
    const EnvBench b = run(*o, *steps, *threads);
    const double sps = b.single_steps / b.single_s;
    const double vsps = b.vector_steps / b.vector_s;
    const double unshared_sps = b.vector_steps / b.vector_unshared_s;
    if (*json) {
      nlohmann::json j;
      j["agents"] = b.agents;
      j["steps"] = b.single_steps;
      j["steps_per_s"] = sps;
      j["step_us"] = 1e6 / sps;
      j["iterations_per_step"] = static_cast<double>(b.single_iterations) / b.single_steps;
      j["threads"] = b.threads;
      j["envs"] = b.envs;
      j["vector_steps_per_s"] = vsps;
      j["vector_steps_per_s_per_thread"] = vsps / b.threads;
      j["vector_shared_solve_fraction"] = b.shared_solve_fraction;
      j["vector_steps_per_s_unshared"] = unshared_sps;
      j["powerflow_failures"] = b.failures;
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("agents                 %d\n", b.agents);
      std::printf("one thread             %.0f steps/s (%.1f us per step, %lld steps)\n", sps,
                  1e6 / sps, b.single_steps);
      std::printf("iterations per step    %.3f (power flow, one thread)\n",
                  static_cast<double>(b.single_iterations) / b.single_steps);
      std::printf("vector env             %.0f steps/s on %d threads (%d envs), %.0f per thread\n",
                  vsps, b.threads, b.envs, vsps / b.threads);
      std::printf(
          "shared solves          %.3f of the vector env's triangular solves passed over\n"
          "                       the factors with another environment's\n",
          b.shared_solve_fraction);
      std::printf(
          "unshared               %.0f steps/s, the same vector env with every environment\n"
          "                       solving alone (alternating blocks of the same run)\n",
          unshared_sps);
      std::printf("power-flow failures    %lld\n", b.failures);
    }
    *exit_code = b.failures > 0 ? 1 : 0;
  });
}

}  // namespace gridrl::app
