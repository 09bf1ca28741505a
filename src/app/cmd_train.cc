// gridrl train: decentralized (or centralized) PPO on the PV control problem (docs/learning.md).
#include <ATen/Parallel.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "app/cli_support.h"
#include "app/commands.h"
#include "app/interrupt.h"
#include "app/problem_options.h"
#include "app/saved_settings.h"
#include "app/setting_options.h"
#include "common/error.h"
#include "common/log.h"
#include "data/load_profiles.h"
#include "dist/world.h"
#include "rl/resume.h"
#include "rl/settings.h"
#include "rl/trainer.h"

namespace gridrl::app {
namespace {

struct TrainOptions {
  problem::ProblemSettings problem;
  std::string policy = "deadband";  // the best method found (docs/learning.md)
  int iterations = 10;
  std::uint64_t seed = 1;
  std::string out;
  std::string resume;
  std::string config;  // --config FILE.json, applied before the run (apply_json_config)
  int threads = 1;
  bool quiet = false;
  rl::PpoOptions ppo = [] {
    rl::PpoOptions p;
    p.init_log_std = NAN;               // unset: the policy kind's default (settings_for)
    p.gain_budget = NAN;                // unset: 0.7 for deadband, 0 for the paper's networks
    p.reward = rl::RewardMode::kLocal;  // the best method found; the paper's is global
    return p;
  }();
};

void add_ppo_options(CLI::App* cmd, rl::PpoOptions* p) {
  rl::visit_ppo_options(*p, [cmd](const Setting& s, auto& value) { add_setting(cmd, s, value); });
}

// The settings of a new run: the options, and each policy-dependent default not given.
rl::TrainSettings fresh_settings(const CLI::App* cmd, const TrainOptions& o) {
  rl::TrainSettings s;
  s.problem = o.problem;
  s.policy = rl::parse_policy_kind(o.policy);
  s.ppo = o.ppo;
  rl::GivenPolicySettings g;
  g.init_log_std = !std::isnan(s.ppo.init_log_std);  // NaN while unset (TrainOptions)
  g.gain_budget = !std::isnan(s.ppo.gain_budget);
  g.gain_caps = given(cmd, "--gain-caps");
  g.bootstrap_truncated = given(cmd, "--bootstrap-truncated");
  rl::apply_policy_defaults(s.policy, g, &s.ppo);
  s.seed = o.seed;
  s.target_iterations = o.iterations;
  return s;
}

// The effective settings on one line (the 193 load names of `all` shortened to a count).
std::string settings_text(const rl::TrainSettings& s) {
  const nlohmann::json full = rl::to_json(s, rl::PolicyFacts{});
  nlohmann::json j;
  for (const char* key : {"policy", "seed", "target_iterations", "problem", "ppo"}) {
    j[key] = full[key];
  }
  const std::string agents = j["problem"]["agents"].get<std::string>();
  const size_t commas = static_cast<size_t>(std::count(agents.begin(), agents.end(), ','));
  if (commas >= 3) j["problem"]["agents"] = std::to_string(commas + 1) + " loads";
  return j.dump();
}

void run_train(const CLI::App* cmd, const TrainOptions& o) {
  const std::string out = rl::run_directory(o.out, o.resume);
  // One intra-op thread: the same seed then gives the same numbers (and tiny tensors do not
  // gain from more).
  at::set_num_threads(1);
  // Under mpirun / srun: this process's place in the run (docs/distributed.md). Process 0
  // speaks and writes; the others only report errors.
  const Communicator& comm = dist::world();
  const bool writer = comm.rank() == 0;
  if (!writer) log::set_level(log::Level::kError);
  const bool quiet = o.quiet || !writer;
  // --resume DIR: the run's saved settings (rl/resume.h); --agents is compared by load name
  // once the checkpoint names the run's loads.
  const rl::TrainSettings settings =
      o.resume.empty() ? fresh_settings(cmd, o)
                       : rl::resumed_settings(o.resume, fresh_settings(cmd, o), given_keys(cmd));
  if (o.resume.empty()) rl::check_new_run_directory(out);
  const problem::ProblemSettings& problem = settings.problem;
  std::vector<data::ProfileAssignment> profile_map;
  const auto instance = problem::build_instance(problem, &profile_map);
  if (writer && !profile_map.empty()) {  // a record: policy.json's source and seed rebuild it
    std::filesystem::create_directories(out);
    data::write_profile_map(profile_map, out + "/profile_map.csv");
  }
  rl::Trainer trainer(settings, instance, o.threads, comm);
  if (!o.resume.empty()) {
    if (std::filesystem::exists(out + "/checkpoint.pt")) {
      trainer.load_checkpoint(out + "/checkpoint.pt");
    } else if (!quiet) {  // stopped before its first iteration was saved: run it from the start
      std::fprintf(stderr,
                   "train: %s holds no finished iteration yet; starting at iteration 0 with its "
                   "saved settings\n",
                   out.c_str());
    }
    if (given(cmd, "--agents")) {
      rl::check_resumed_agents(o.resume, *instance, o.problem.config.agents,
                               trainer.facts().load_names);
    }
  }
  const rl::PolicyFacts f = trainer.facts();
  if (!quiet && comm.size() > 1) {
    const int shards = settings.ppo.update_shards;
    const std::string update =
        shards > 1
            ? "each update step split in " + std::to_string(shards) + " parts, " +
                  std::to_string(shards / comm.size()) + " per process"
            : "each process runs the whole update (--update-shards " + std::to_string(comm.size()) +
                  " splits it; it pays with large minibatches: docs/distributed.md)";
    std::fprintf(stderr, "train: %d processes, %d environments each; %s\n", comm.size(),
                 settings.ppo.num_envs / comm.size(), update.c_str());
  }
  if (!quiet) {
    std::fprintf(stderr, "train: settings %s\n", settings_text(settings).c_str());
    std::fprintf(stderr,
                 "train: %s policy, %d agents, %lld actor parameters (%s), critic %lld; "
                 "%d steps/update on %d envs, minibatch %d, %d epochs; from iteration %d to %d\n",
                 rl::policy_kind_name(settings.policy), trainer.num_agents(),
                 static_cast<long long>(f.actor_parameters), f.architecture.c_str(),
                 static_cast<long long>(f.critic_parameters), settings.ppo.steps_per_update,
                 settings.ppo.num_envs, settings.ppo.minibatch_size, settings.ppo.epochs,
                 trainer.iteration(), settings.target_iterations);
    if (!trainer.gain_cap_note().empty()) {
      std::fprintf(stderr, "train: %s\n", trainer.gain_cap_note().c_str());
    }
  }
  // Ctrl-C: DIR holds the last finished iteration (every file is written atomically).
  auto note = [&out, &settings](int done) {
    say_on_interrupt("train: interrupted; " + out + " holds iteration " + std::to_string(done) +
                     " of " + std::to_string(settings.target_iterations) +
                     "; continue with: gridrl train --resume " + out);
  };
  trainer.train(settings.target_iterations, out, quiet, note);
  if (!quiet) {
    std::fprintf(stderr, "train: wrote %s/metrics.csv, %s/policy.json, %s/checkpoint.pt\n",
                 out.c_str(), out.c_str(), out.c_str());
  }
}

}  // namespace

void register_train(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<TrainOptions>();
  auto* cmd = app.add_subcommand(
      "train",
      "Train a PV-inverter policy with PPO and a centralized critic. The default method\n"
      "(--policy deadband --reward local) gives each agent a drift-free dead-band curve of its\n"
      "own voltage that starts at integral Volt-VAR and learns from its own reward; the\n"
      "paper's method is --policy decentralized --reward global (one 2-4-4-2 tanh network per\n"
      "agent on its own (s_P, s_V), the system-wide reward); centralized = one 2n-64-64-2n\n"
      "network. Episodes are drawn from the training hours (--hours train). Writes\n"
      "DIR/metrics.csv (one row per iteration), DIR/policy.json and DIR/checkpoint.pt after\n"
      "every iteration. Same seed, same numbers. Under mpirun -np P or srun (a build with\n"
      "MPI) the --num-envs environments are split over the P processes and every rollout is\n"
      "gathered, so the numbers are bitwise those of one process (docs/distributed.md).");
  o->problem.config.hours = env::HourSet::kTrain;  // judged on hours it never trained on
  add_problem_options(cmd, &o->problem);
  cmd->add_option("--policy", o->policy,
                  "deadband (drift-free: per agent, monotone dead-band increments of its own "
                  "voltage, starting at integral Volt-VAR) | decentralized (the paper's 2-4-4-2 "
                  "MLP per agent) | centralized (the paper's 2n-64-64-2n)")
      ->check(CLI::IsMember({"deadband", "decentralized", "centralized"}))
      ->capture_default_str();
  cmd->add_option("--iterations", o->iterations,
                  "PPO iterations in total (with --resume: default the run's own target)")
      ->capture_default_str()
      ->check(whole_at_least(1, "PPO iterations in total"));
  cmd->add_option("--seed", o->seed, "Seed of the networks, the scenarios and the sampling")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Output directory (created)");
  cmd->add_option("--resume", o->resume,
                  "Continue the run in DIR from its checkpoint with the settings of its "
                  "policy.json (an option that contradicts them is an error), to its saved "
                  "target or --iterations");
  cmd->add_option("--threads", o->threads,
                  "Threads stepping the environments (results do not depend on it)")
      ->capture_default_str()
      ->check(whole_at_least(1, "threads stepping the environments"));
  cmd->add_flag("--quiet", o->quiet, "No progress lines");
  add_ppo_options(cmd, &o->ppo);
  cmd->add_option("--config", o->config,
                  "JSON object of these options, keys the long option names (\"pv_scale\": 4 "
                  "or \"pv-scale\": 4); options on the command line win, unknown keys are "
                  "errors");
  cmd->callback([cmd, o, exit_code] {
    if (!o->config.empty()) {
      const std::vector<std::string> keys =
          apply_json_config(cmd, o->config, {"--config", "--help"});
      std::string list;
      for (const std::string& k : keys) list += (list.empty() ? "" : ", ") + k;
      if (!o->quiet) {
        std::fprintf(
            stderr, "train: from %s: %s\n", o->config.c_str(),
            list.empty() ? "nothing (every key is also on the command line)" : list.c_str());
      }
    }
    run_train(cmd, *o);
    *exit_code = 0;
  });
}

}  // namespace gridrl::app
