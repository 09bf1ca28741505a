// K environments stepped in parallel on a thread pool. Environment k is seeded seed + k and
// keeps its own random stream, so results do not depend on the number of threads.
// A finished environment is reset at once (from its own stream); the observation returned
// for it is then the new episode's first one, and `done` tells the caller.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "common/thread_pool.h"
#include "env/pv_env.h"

namespace gridrl::env {

class VectorEnv {
 public:
  VectorEnv(const FeederSpec& feeder, std::shared_ptr<const data::LoadData> data,
            const EnvConfig& config, int num_envs, int num_threads);

  int num_envs() const { return static_cast<int>(envs_.size()); }
  int num_agents() const { return envs_.front()->num_agents(); }
  int observation_size() const { return envs_.front()->observation_size(); }
  PvEnv& env(int k) { return *envs_[static_cast<size_t>(k)]; }

  // Resets every environment (env k with seed + k); observations: num_envs x obs_size.
  void reset(std::uint64_t seed, double* observations);
  // actions: num_envs x (2 n); rewards, dones, failed: num_envs each; agent_rewards (unless  //
  // null): num_envs x n, each environment's per-agent rewards (PvEnv::agent_rewards);
  // agent_voltage_terms likewise (PvEnv::agent_voltage_terms).
  void step(const double* actions, double* observations, double* rewards, bool* dones, bool* failed,
            double* agent_rewards = nullptr, double* agent_voltage_terms = nullptr);

 private:
  std::vector<std::unique_ptr<PvEnv>> envs_;
  ThreadPool pool_;
};

}  // namespace gridrl::env
