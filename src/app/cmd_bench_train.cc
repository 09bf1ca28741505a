// gridrl bench train: one PPO update (update_s) and one whole iteration (iteration_s).
#include <ATen/Parallel.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

#include "app/cli_support.h"
#include "app/commands.h"
#include "app/problem_options.h"
#include "rl/trainer.h"

namespace gridrl::app {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double median(std::vector<double> xs) {
  std::sort(xs.begin(), xs.end());
  return xs[xs.size() / 2];
}

struct TrainBench {
  int agents = 0;
  long long actor_parameters = 0, critic_parameters = 0;
  double update_s = 0, rollout_s = 0, iteration_s = 0;
};

TrainBench run(const rl::TrainSettings& s, int repeats, int threads) {
  rl::Trainer trainer(s, problem::build_instance(s.problem), threads);
  TrainBench b;
  b.agents = trainer.num_agents();
  b.actor_parameters = trainer.actor().num_parameters();
  b.critic_parameters = trainer.critic().num_parameters();
  std::vector<double> update, rollout, iteration;
  for (int r = 0; r < repeats; ++r) {
    const std::uint64_t seed = 1000 + static_cast<std::uint64_t>(r);
    Clock::time_point t0 = Clock::now();
    trainer.collect_rollout(seed);
    rollout.push_back(since(t0));
    t0 = Clock::now();
    (void)trainer.update(seed);  // the buffer is full: this is one PPO update
    update.push_back(since(t0));
    t0 = Clock::now();
    (void)trainer.run_iteration();
    iteration.push_back(since(t0));
  }
  b.update_s = median(update);
  b.rollout_s = median(rollout);
  b.iteration_s = median(iteration);
  return b;
}

}  // namespace

void register_bench_train(CLI::App& bench, int* exit_code) {
  auto settings = std::make_shared<rl::TrainSettings>();
  // The defaults are train's (the default method), so that `bench train` times what `train` runs.
  auto policy = std::make_shared<std::string>("deadband");
  auto repeats = std::make_shared<int>(3);
  auto threads = std::make_shared<int>(1);
  auto json = std::make_shared<bool>(false);
  auto* cmd = bench.add_subcommand(
      "train",
      "Time PPO on one intra-op thread: update_s (one update: GAE, epochs x minibatches of\n"
      "Adam on a filled steps-per-update buffer), rollout_s (collecting that buffer) and\n"
      "iteration_s (rollout + update). Medians of --repeats.");
  add_problem_options(cmd, &settings->problem);
  cmd->add_option("--policy", *policy, "deadband | decentralized | centralized")
      ->check(CLI::IsMember({"deadband", "decentralized", "centralized"}))
      ->capture_default_str();
  cmd->add_option("--steps-per-update", settings->ppo.steps_per_update, "Buffer size")
      ->capture_default_str();
  cmd->add_option("--minibatch-size", settings->ppo.minibatch_size, "Minibatch")
      ->capture_default_str();
  cmd->add_option("--epochs", settings->ppo.epochs, "Epochs")->capture_default_str();
  cmd->add_option("--num-envs", settings->ppo.num_envs, "Environments")->capture_default_str();
  cmd->add_flag("--autograd-update", settings->ppo.autograd_update,
                "Time the autograd gradient instead of the closed form");
  auto reward = std::make_shared<std::string>("local");
  cmd->add_option("--reward", *reward, "global (one critic head) | local (one head per agent)")
      ->check(CLI::IsMember({"global", "local"}))
      ->capture_default_str();
  cmd->add_option("--repeats", *repeats, "Repeats (median)")
      ->capture_default_str()
      ->check(whole_at_least(1, "repeats"));
  cmd->add_option("--threads", *threads, "Threads stepping the environments")
      ->capture_default_str()
      ->check(whole_at_least(1, "threads"));
  cmd->add_flag("--json", *json, "Last stdout line: one JSON object with the figures");
  cmd->callback([=] {
    at::set_num_threads(1);
    settings->policy = rl::parse_policy_kind(*policy);
    settings->ppo.reward = rl::parse_reward_mode(*reward);
    rl::apply_policy_defaults(settings->policy, {}, &settings->ppo);  // as train's new runs
    const TrainBench b = run(*settings, *repeats, *threads);
    if (*json) {
      nlohmann::json j;
      j["bench"] = "train";
      j["policy"] = *policy;
      j["reward"] = *reward;
      j["agents"] = b.agents;
      j["actor_parameters"] = b.actor_parameters;
      j["critic_parameters"] = b.critic_parameters;
      j["steps_per_update"] = settings->ppo.steps_per_update;
      j["minibatch_size"] = settings->ppo.minibatch_size;
      j["epochs"] = settings->ppo.epochs;
      j["gradient"] = settings->ppo.autograd_update ? "autograd" : "closed-form";
      j["update_s"] = b.update_s;
      j["rollout_s"] = b.rollout_s;
      j["iteration_s"] = b.iteration_s;
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("policy        %s, %s reward, %d agents (%lld actor / %lld critic parameters)\n",
                  policy->c_str(), reward->c_str(), b.agents, b.actor_parameters,
                  b.critic_parameters);
      std::printf("update_s      %8.4f   %d samples, minibatch %d, %d epochs, one thread\n",
                  b.update_s, settings->ppo.steps_per_update, settings->ppo.minibatch_size,
                  settings->ppo.epochs);
      std::printf("rollout_s     %8.4f   %d env steps on %d envs, %d env thread(s)\n", b.rollout_s,
                  settings->ppo.steps_per_update, settings->ppo.num_envs, *threads);
      std::printf("iteration_s   %8.4f   rollout + update\n", b.iteration_s);
    }
    *exit_code = 0;
  });
}

}  // namespace gridrl::app
