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
  const int n = env.num_agents();
  const size_t d = static_cast<size_t>(2 * n);
  const env::EnvConfig& c = env.config();
  constexpr double kVLow = 0.85, kVStep = 0.005, kVoltageScale = 0.05;  // s_V = (1 - V) / 0.05
  constexpr int kPoints = 61;
  std::vector<double> obs = env.observation(), prev(d), next(d);
  std::vector<double> steepest(d, 0.0);  // per action, signed, per pu of voltage
  for (int k = 0; k < kPoints; ++k) {
    for (int i = 0; i < n; ++i)
      obs[static_cast<size_t>(2 * i + 1)] = (1.0 - (kVLow + k * kVStep)) / kVoltageScale;
    mean_action(obs.data(), next.data());
    for (size_t a = 0; k > 0 && a < d; ++a) {
      const double slope = (next[a] - prev[a]) / kVStep;
      if (std::fabs(slope) > std::fabs(steepest[a])) steepest[a] = slope;
    }
    prev.swap(next);
  }
  // d(action)/d(s_P) at the present state, central differences.
  constexpr double kH = 1e-3;
  std::vector<double> up = env.observation(), down = env.observation(), a_up(d), a_down(d);
  for (int i = 0; i < n; ++i) {
    up[static_cast<size_t>(2 * i)] += kH;
    down[static_cast<size_t>(2 * i)] -= kH;
  }
  mean_action(up.data(), a_up.data());
  mean_action(down.data(), a_down.data());
  *out = control::LoopSlopes(n);
  for (int i = 0; i < n; ++i) {
    const size_t p = static_cast<size_t>(2 * i), q = p + 1;
    // s_P = P / p_rated - 1: per pu of S it moves by S / p_rated.
    const double dsp = env.s_kva(i) / env.p_rated_kw(i);
    const double dap_dsp = (a_up[p] - a_down[p]) / (2 * kH),
                 daq_dsp = (a_up[q] - a_down[q]) / (2 * kH);
    double* m = &out->memory[static_cast<size_t>(4 * i)];
    if (!c.q_only) {
      m[0] = 1.0 + c.dp_max_frac * dap_dsp * dsp;
      out->per_v[p] = c.dp_max_frac * steepest[p];
    }
    m[2] = c.q_only ? 0.0 : c.dq_max_frac * daq_dsp * dsp;
    m[3] = 1.0;
    out->per_v[q] = c.dq_max_frac * steepest[q];
  }
  return true;
}

}  // namespace gridrl::rl
