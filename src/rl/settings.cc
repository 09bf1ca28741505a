#include "rl/settings.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/error.h"

namespace gridrl::rl {
namespace {}  // namespace

nlohmann::json to_json(const ProblemSettings& p) {
  const env::EnvConfig& c = p.config;
  nlohmann::json j;
  j["model"] = p.model;
  j["loads"] = p.loads;
  j["feeder_seed"] = p.feeder_seed;
  j["agents"] = c.agents;
  j["mu"] = c.mu;
  j["mu_per_load"] = c.mu_per_load;
  j["delta"] = c.delta;
  j["pv_scale"] = c.pv_scale;
  j["scenario"] = env::scenario_name(c.scenario);
  j["q_only"] = c.q_only;
  j["episode_steps"] = c.episode_steps;
  j["dp_max_frac"] = c.dp_max_frac;
  j["dq_max_frac"] = c.dq_max_frac;
  j["failure_penalty"] = c.failure_penalty;
  j["settle_regulators"] = c.settle_regulators;
  j["latitude_deg"] = c.latitude_deg;
  j["cloud_min"] = c.cloud_min;
  j["tolerance_pu"] = c.tolerance_pu;
  j["max_iterations"] = c.max_iterations;
  j["hours"] = env::hour_set_name(c.hours);
  return j;
}

namespace {

ProblemSettings problem_from_json(const nlohmann::json& j) {
  ProblemSettings p;
  env::EnvConfig& c = p.config;
  p.model = j.at("model").get<std::string>();
  p.loads = j.at("loads").get<std::string>();
  p.feeder_seed = j.at("feeder_seed").get<std::uint64_t>();
  c.agents = j.at("agents").get<std::string>();
  c.mu = j.at("mu").get<double>();
  c.mu_per_load = j.at("mu_per_load").get<std::map<std::string, double>>();
  c.delta = j.at("delta").get<double>();
  c.pv_scale = j.at("pv_scale").get<double>();
  c.scenario = env::parse_scenario(j.at("scenario").get<std::string>());
  c.q_only = j.at("q_only").get<bool>();
  c.episode_steps = j.at("episode_steps").get<int>();
  c.dp_max_frac = j.at("dp_max_frac").get<double>();
  c.dq_max_frac = j.at("dq_max_frac").get<double>();
  c.failure_penalty = j.at("failure_penalty").get<double>();
  c.settle_regulators = j.at("settle_regulators").get<bool>();
  c.latitude_deg = j.at("latitude_deg").get<double>();
  c.cloud_min = j.at("cloud_min").get<double>();
  c.tolerance_pu = j.at("tolerance_pu").get<double>();
  c.max_iterations = j.at("max_iterations").get<int>();
  c.hours = env::parse_hour_set(j.value("hours", "all"));  // absent before the split existed
  return p;
}

nlohmann::json ppo_json(const PpoOptions& o) {
  nlohmann::json j;
  j["steps_per_update"] = o.steps_per_update;
  j["num_envs"] = o.num_envs;
  j["minibatch_size"] = o.minibatch_size;
  j["epochs"] = o.epochs;
  j["clip_coef"] = o.clip_coef;
  j["gamma"] = o.gamma;
  j["gae_lambda"] = o.gae_lambda;
  j["actor_lr"] = o.actor_lr;
  j["critic_lr"] = o.critic_lr;
  j["adam_eps"] = o.adam_eps;
  j["vf_coef"] = o.vf_coef;
  j["ent_coef"] = o.ent_coef;
  j["max_grad_norm"] = o.max_grad_norm;
  j["norm_adv"] = o.norm_adv;
  j["clip_vloss"] = o.clip_vloss;
  j["init_log_std"] = o.init_log_std;
  j["autograd_update"] = o.autograd_update;
  j["reward"] = reward_mode_name(o.reward);
  j["neighbor_weight"] = o.neighbor_weight;
  return j;
}

PpoOptions ppo_from_json(const nlohmann::json& j) {
  PpoOptions o;
  o.steps_per_update = j.at("steps_per_update").get<int>();
  o.num_envs = j.at("num_envs").get<int>();
  o.minibatch_size = j.at("minibatch_size").get<int>();
  o.epochs = j.at("epochs").get<int>();
  o.clip_coef = j.at("clip_coef").get<double>();
  o.gamma = j.at("gamma").get<double>();
  o.gae_lambda = j.at("gae_lambda").get<double>();
  o.actor_lr = j.at("actor_lr").get<double>();
  o.critic_lr = j.at("critic_lr").get<double>();
  o.adam_eps = j.at("adam_eps").get<double>();
  o.vf_coef = j.at("vf_coef").get<double>();
  o.ent_coef = j.at("ent_coef").get<double>();
  o.max_grad_norm = j.at("max_grad_norm").get<double>();
  o.norm_adv = j.at("norm_adv").get<bool>();
  o.clip_vloss = j.at("clip_vloss").get<bool>();
  o.init_log_std = j.at("init_log_std").get<double>();
  // Absent from policies saved before these options existed: their values then.
  o.autograd_update = j.value("autograd_update", false);
  o.reward = parse_reward_mode(j.value("reward", "global"));
  o.neighbor_weight = j.value("neighbor_weight", 0.0);
  return o;
}

}  // namespace

nlohmann::json to_json(const TrainSettings& s, const PolicyFacts& facts) {
  nlohmann::json j;
  j["format"] = "gridrl-policy";
  j["version"] = 1;
  j["policy"] = policy_kind_name(s.policy);
  j["agents"] = facts.load_names.size();
  j["load_names"] = facts.load_names;
  j["architecture"] = facts.architecture;
  j["actor_parameters"] = facts.actor_parameters;
  j["critic_parameters"] = facts.critic_parameters;
  j["iteration"] = facts.iteration;
  j["env_steps"] = facts.env_steps;
  j["seed"] = s.seed;
  j["target_iterations"] = s.target_iterations;
  j["problem"] = to_json(s.problem);
  j["ppo"] = ppo_json(s.ppo);
  return j;
}

TrainSettings settings_from_json(const nlohmann::json& j, const std::string& path) {
  try {
    if (j.at("format").get<std::string>() != "gridrl-policy") {
      throw Error("not a gridrl policy file (format is not gridrl-policy)");
    }
    TrainSettings s;
    s.policy = parse_policy_kind(j.at("policy").get<std::string>());
    s.seed = j.at("seed").get<std::uint64_t>();
    s.target_iterations = j.value("target_iterations", 0);  // absent before it was recorded
    s.problem = problem_from_json(j.at("problem"));
    s.ppo = ppo_from_json(j.at("ppo"));
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": bad policy settings: " + e.what());
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
}

std::vector<std::string> load_names_from_json(const nlohmann::json& j, const std::string& path) {
  try {
    return j.at("load_names").get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": bad policy settings: " + e.what());
  }
}

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not valid JSON: " + e.what());
  }
}

nlohmann::json read_policy_json(const std::string& dir) {
  if (dir.empty()) {
    throw Error("policy: needs the directory of a training run, e.g. policy:out/demo/train");
  }
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw Error(dir + ": no such directory (a trained policy is the --out DIR of gridrl train)");
  }
  const std::string path = dir + "/policy.json";
  if (!std::filesystem::exists(path, ec)) {
    throw Error(dir + ": no trained policy here (no policy.json; gridrl train --out " + dir +
                " writes one)");
  }
  return read_json_file(path);
}

}  // namespace gridrl::rl
