#include "rl/policy_controller.h"

#include <cmath>

#include "common/error.h"
#include "rl/checkpoint.h"

namespace gridrl::rl {

PolicyController::PolicyController(const std::string& dir) : dir_(dir) {
  const std::string json_path = dir + "/policy.json";
  const nlohmann::json j = read_policy_json(dir);
  settings_ = settings_from_json(j, json_path);
  load_names_ = load_names_from_json(j, json_path);
  if (load_names_.empty()) throw Error(json_path + ": the policy has no agents");
  actor_ = make_actor(settings_.policy, static_cast<int>(load_names_.size()),
                      settings_.ppo.init_log_std);
  read_checkpoint_actor(dir + "/checkpoint.pt", &actor_->block());
  obs_f_.resize(2 * load_names_.size());
}

void PolicyController::reset(const env::PvEnv& env) {
  const std::vector<env::Agent>& agents = env.agents();
  if (agents.size() != load_names_.size()) {
    throw Error("policy " + dir_ + " was trained for " + std::to_string(load_names_.size()) +
                " agents, the environment has " + std::to_string(agents.size()) +
                " (omit --model, --loads and --agents: the policy's are the defaults)");
  }
  for (size_t i = 0; i < agents.size(); ++i) {
    if (agents[i].load_name != load_names_[i]) {
      throw Error("policy " + dir_ + ": agent " + std::to_string(i) + " is load '" +
                  load_names_[i] + "' in the policy but '" + agents[i].load_name +
                  "' in the environment (omit --model, --loads and --agents: the policy's are the "
                  "defaults)");
    }
  }
}

void PolicyController::act(const env::PvEnv& env, double* p_kw, double* q_kvar) {
  (void)env;
  (void)p_kw;
  (void)q_kvar;
  throw Error("a learned policy acts incrementally (act_incremental)");
}

void PolicyController::mean_action(const double* observation, double* actions) const {
  torch::NoGradGuard no_grad;
  const int64_t d = static_cast<int64_t>(obs_f_.size());
  const torch::Tensor obs =
      torch::from_blob(const_cast<double*>(observation), {1, d}, torch::kFloat64)
          .to(torch::kFloat32);
  torch::Tensor out = torch::from_blob(actions, {1, d}, torch::kFloat64);
  out.copy_(actor_->mean(obs));
}

void PolicyController::act_incremental(const env::PvEnv& env, double* actions) {
  mean_action(env.observation().data(), actions);
}

bool PolicyController::loop_slopes(const env::PvEnv& env, control::LoopSlopes* out) const {
  if (settings_.policy == PolicyKind::kCentralized) return false;
  *out = control::incremental_policy_slopes(
      env, [this](const double* obs, double* actions) { mean_action(obs, actions); });
  return true;
}

}  // namespace gridrl::rl
