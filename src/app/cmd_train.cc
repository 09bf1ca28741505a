// gridrl train: decentralized (or centralized) PPO on the PV control problem (docs/learning.md).
#include <ATen/Parallel.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "app/commands.h"
#include "app/problem_options.h"
#include "common/error.h"
#include "common/log.h"
#include "rl/settings.h"
#include "rl/trainer.h"

namespace gridrl::app {
namespace {

// --config FILE.json: a flat JSON object whose keys are the command's long options
// ("pv_scale" or "pv-scale"); command-line options given as well win.
class JsonConfig : public CLI::Config {
 public:
  std::string to_config(const CLI::App* app, bool, bool, std::string) const override {
    nlohmann::json j;
    for (const CLI::Option* opt : app->get_options()) {
      if (opt->get_lnames().empty() || !opt->get_configurable()) continue;
      const std::vector<std::string> r = opt->reduced_results();
      if (r.size() == 1) j[opt->get_lnames()[0]] = r[0];
    }
    return j.dump(2);
  }
  std::vector<CLI::ConfigItem> from_config(std::istream& in) const override {
    nlohmann::json j;
    try {
      in >> j;
    } catch (const nlohmann::json::exception& e) {
      throw CLI::ConversionError("--config: not valid JSON: " + std::string(e.what()));
    }
    if (!j.is_object()) throw CLI::ConversionError("--config: the JSON must be an object");
    std::vector<CLI::ConfigItem> result;
    for (const auto& [key, value] : j.items()) {
      CLI::ConfigItem item;
      item.name = key;
      for (char& c : item.name) c = c == '_' ? '-' : c;
      if (value.is_string()) {
        item.inputs = {value.get<std::string>()};
      } else if (value.is_array()) {
        for (const auto& v : value) {
          item.inputs.push_back(v.is_string() ? v.get<std::string>() : v.dump());
        }
      } else {
        item.inputs = {value.dump()};
      }
      result.push_back(item);
    }
    return result;
  }
};

struct TrainOptions {
  ProblemOptions problem;
  std::string policy = "deadband";  // the best method found (docs/learning.md)
  int iterations = 10;
  std::uint64_t seed = 1;
  std::string out;
  std::string resume;
  int threads = 1;
  bool quiet = false;
  rl::PpoOptions ppo = [] {
    rl::PpoOptions p;
    p.init_log_std = NAN;               // unset: the policy kind's default (settings_for)
    p.reward = rl::RewardMode::kLocal;  // the best method found; the paper's is global
    return p;
  }();
};

void add_ppo_options(CLI::App* cmd, rl::PpoOptions* p) {
  cmd->add_option("--steps-per-update", p->steps_per_update,
                  "Environment steps per PPO update (paper: 512-2048)")
      ->capture_default_str();
  cmd->add_option("--num-envs", p->num_envs,
                  "Parallel environments sharing those steps (must divide them)")
      ->capture_default_str();
  cmd->add_option("--minibatch-size", p->minibatch_size, "Samples per minibatch (paper: 16)")
      ->capture_default_str();
  cmd->add_option("--epochs", p->epochs, "Passes over the buffer per update (paper: 10)")
      ->capture_default_str();
  cmd->add_option("--clip-coef", p->clip_coef, "PPO ratio clip epsilon")->capture_default_str();
  cmd->add_option("--gamma", p->gamma, "Discount factor")->capture_default_str();
  cmd->add_option("--gae-lambda", p->gae_lambda, "GAE lambda")->capture_default_str();
  cmd->add_option("--actor-lr", p->actor_lr, "Adam learning rate of the policy")
      ->capture_default_str();
  cmd->add_option("--critic-lr", p->critic_lr, "Adam learning rate of the critic")
      ->capture_default_str();
  cmd->add_option("--adam-eps", p->adam_eps, "Adam epsilon")->capture_default_str();
  cmd->add_option("--vf-coef", p->vf_coef, "Weight of the value loss")->capture_default_str();
  cmd->add_option("--ent-coef", p->ent_coef, "Weight of the entropy bonus")->capture_default_str();
  cmd->add_option("--max-grad-norm", p->max_grad_norm,
                  "Clip of the joint gradient norm (actor and critic)")
      ->capture_default_str();
  cmd->add_option("--norm-adv", p->norm_adv, "Normalize advantages per minibatch (true/false)")
      ->capture_default_str();
  cmd->add_option("--clip-vloss", p->clip_vloss, "Clip the value update too (true/false)")
      ->capture_default_str();
  cmd->add_option("--init-log-std", p->init_log_std,
                  "Initial log-std of every action (default: 0 for the paper's networks, -2.5 "
                  "for deadband)");
  cmd->add_option("--reward", p->reward,
                  "Credit assignment: global (the paper: every agent learns from the system-wide "
                  "reward) or local (each agent from its own R_V,i + mu R_P,i, with its own critic "
                  "head and advantage)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, rl::RewardMode>{{"global", rl::RewardMode::kGlobal},
                                                {"local", rl::RewardMode::kLocal}},
          CLI::ignore_case))
      ->default_str("local");
  cmd->add_option("--neighbor-weight", p->neighbor_weight,
                  "With --reward local: agent i's reward also counts this weight times the mean "
                  "of the other agents' voltage penalties, weighted by how much i's reactive "
                  "power moves their voltage (0: its own terms only)")
      ->capture_default_str();
  cmd->add_flag("--autograd-update", p->autograd_update,
                "Minibatch gradients through LibTorch autograd instead of the closed form "
                "(same numbers to float rounding, slower)");
}

// --resume DIR: the settings come from DIR/policy.json; only --iterations, --threads and
// --quiet still apply.
rl::TrainSettings settings_for(const TrainOptions& o, ProblemOptions* problem) {
  if (!o.resume.empty()) {
    const std::string path = o.resume + "/policy.json";
    const rl::TrainSettings s = rl::settings_from_json(rl::read_json_file(path), path);
    problem->model = s.problem.model;
    problem->loads = s.problem.loads;
    problem->feeder_seed = s.problem.feeder_seed;
    problem->config = s.problem.config;
    problem->scenario = env::scenario_name(s.problem.config.scenario);
    problem->hours = env::hour_set_name(s.problem.config.hours);
    return s;
  }
  rl::TrainSettings s;
  *problem = o.problem;
  s.problem.model = o.problem.model;
  s.problem.loads = o.problem.loads;
  s.problem.feeder_seed = o.problem.feeder_seed;
  s.problem.config = problem_config(o.problem);
  s.policy = rl::parse_policy_kind(o.policy);
  s.ppo = o.ppo;
  if (std::isnan(s.ppo.init_log_std)) s.ppo.init_log_std = rl::default_init_log_std(s.policy);
  s.seed = o.seed;
  return s;
}

void run_train(const TrainOptions& o) {
  if (o.out.empty() && o.resume.empty()) throw Error("train needs --out DIR (or --resume DIR)");
  const std::string out = o.resume.empty() ? o.out : o.resume;
  if (!o.resume.empty() && !o.out.empty() && o.out != o.resume) {
    throw Error("--resume DIR continues in DIR; --out must be omitted or the same");
  }
  // One intra-op thread: the same seed then gives the same numbers (and tiny tensors do not
  // gain from more).
  at::set_num_threads(1);
  ProblemOptions problem;
  const rl::TrainSettings settings = settings_for(o, &problem);
  if (o.resume.empty() && std::filesystem::exists(out + "/checkpoint.pt")) {
    throw Error(out + " already holds a training run; use --resume " + out +
                " to continue it or choose another --out");
  }
  auto data = load_problem_data(problem);
  rl::Trainer trainer(settings, data, feeder_spec(problem), o.threads);
  if (!o.resume.empty()) trainer.load_checkpoint(out + "/checkpoint.pt");
  const rl::PolicyFacts f = trainer.facts();
  if (!o.quiet) {
    std::fprintf(stderr,
                 "train: %s policy, %d agents, %lld actor parameters (%s), critic %lld; "
                 "%d steps/update on %d envs, minibatch %d, %d epochs; from iteration %d to %d\n",
                 rl::policy_kind_name(settings.policy), trainer.num_agents(),
                 static_cast<long long>(f.actor_parameters), f.architecture.c_str(),
                 static_cast<long long>(f.critic_parameters), settings.ppo.steps_per_update,
                 settings.ppo.num_envs, settings.ppo.minibatch_size, settings.ppo.epochs,
                 trainer.iteration(), o.iterations);
  }
  trainer.train(o.iterations, out, o.quiet);
  if (!o.quiet) {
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
      "every iteration. Same seed, same numbers.");
  o->problem.hours = "train";  // a policy is judged on hours it never trained on
  add_problem_options(cmd, &o->problem);
  cmd->add_option("--policy", o->policy,
                  "deadband (drift-free: per agent, monotone dead-band increments of its own "
                  "voltage, starting at integral Volt-VAR) | decentralized (the paper's 2-4-4-2 "
                  "MLP per agent) | centralized (the paper's 2n-64-64-2n)")
      ->check(CLI::IsMember({"deadband", "decentralized", "centralized"}))
      ->capture_default_str();
  cmd->add_option("--iterations", o->iterations, "PPO iterations in total (with --resume too)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", o->seed, "Seed of the networks, the scenarios and the sampling")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Output directory (created)");
  cmd->add_option("--resume", o->resume,
                  "Continue the run in DIR from its checkpoint, with the settings of its "
                  "policy.json, up to --iterations");
  cmd->add_option("--threads", o->threads,
                  "Threads stepping the environments (results do not depend on it)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--quiet", o->quiet, "No progress lines");
  add_ppo_options(cmd, &o->ppo);
  cmd->set_config("--config", "", "JSON object of these options (keys: long option names)");
  cmd->config_formatter(std::make_shared<JsonConfig>());
  cmd->callback([o, exit_code] {
    run_train(*o);
    *exit_code = 0;
  });
}

}  // namespace gridrl::app
