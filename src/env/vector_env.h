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
#include "env/step_metrics.h"

namespace gridrl::env {

// What a step can write besides observations, rewards and done flags (each null: not wanted).
struct StepExtras {
  double* agent_rewards = nullptr;        // num_envs x n: PvEnv::agent_rewards
  double* agent_voltage_terms = nullptr;  // num_envs x n: PvEnv::agent_voltage_terms
  AgentStepTally* tallies = nullptr;      // num_envs: each environment's post-step state is
                                          // added (before an autoreset; not after a failure)
};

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
  // actions: num_envs x (2 n); rewards, dones, failed: num_envs each.
  void step(const double* actions, double* observations, double* rewards, bool* dones, bool* failed,
            const StepExtras& extras = {});

 private:
  std::vector<std::unique_ptr<PvEnv>> envs_;
  ThreadPool pool_;
};

}  // namespace gridrl::env
