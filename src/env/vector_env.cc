#include "env/vector_env.h"

#include <algorithm>

#include "common/error.h"

namespace gridrl::env {

VectorEnv::VectorEnv(const FeederSpec& feeder, std::shared_ptr<const data::LoadData> data,
                     const EnvConfig& config, int num_envs, int num_threads)
    : pool_(std::max(1, std::min(num_threads, num_envs))) {
  if (num_envs < 1) throw Error("need at least one environment");
  envs_.resize(static_cast<size_t>(num_envs));
  // Each environment compiles its own copy of the feeder (they change taps independently).
  pool_.parallel_for(num_envs, [&](int k) {
    envs_[static_cast<size_t>(k)] = std::make_unique<PvEnv>(feeder, data, config);
  });
}

void VectorEnv::reset(std::uint64_t seed, double* observations) {
  const int obs = observation_size();
  pool_.parallel_for(num_envs(), [&](int k) {
    PvEnv& e = *envs_[static_cast<size_t>(k)];
    e.reset(seed + static_cast<std::uint64_t>(k));
    std::copy(e.observation().begin(), e.observation().end(), observations + k * obs);
  });
}

void VectorEnv::step(const double* actions, double* observations, double* rewards, bool* dones,
                     bool* failed, const StepExtras& extras) {
  const int n = num_agents();
  const int obs = observation_size();
  const int act = 2 * num_agents();
  pool_.parallel_for(num_envs(), [&](int k) {
    PvEnv& e = *envs_[static_cast<size_t>(k)];
    const StepResult r = e.step(actions + k * act);
    rewards[k] = r.reward;
    dones[k] = r.done;
    failed[k] = r.powerflow_failed;
    if (extras.agent_rewards != nullptr) {
      std::copy(e.agent_rewards().begin(), e.agent_rewards().end(), extras.agent_rewards + k * n);
    }
    if (extras.agent_voltage_terms != nullptr) {
      std::copy(e.agent_voltage_terms().begin(), e.agent_voltage_terms().end(),
                extras.agent_voltage_terms + k * n);
    }
    if (extras.tallies != nullptr && !r.powerflow_failed) extras.tallies[k].add_step(e);
    if (r.done) e.reset();
    std::copy(e.observation().begin(), e.observation().end(), observations + k * obs);
  });
}

}  // namespace gridrl::env
