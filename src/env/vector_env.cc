#include "env/vector_env.h"

#include <algorithm>

#include "common/error.h"

namespace gridrl::env {

VectorEnv::VectorEnv(const std::shared_ptr<const Instance>& instance, int num_envs, int num_threads,
                     Autoreset autoreset)
    : autoreset_(autoreset), pool_(std::max(1, std::min(num_threads, num_envs))) {
  if (num_envs < 1) throw Error("need at least one environment");
  envs_.resize(static_cast<size_t>(num_envs));
  needs_reset_.assign(static_cast<size_t>(num_envs), 0);
  // Each environment compiles its own copy of the feeder (they change taps independently).
  pool_.parallel_for(
      num_envs, [&](int k) { envs_[static_cast<size_t>(k)] = std::make_unique<PvEnv>(instance); });
}

void VectorEnv::write_observation(int k, double* observations) const {
  const std::vector<double>& obs = envs_[static_cast<size_t>(k)]->observation();
  std::copy(obs.begin(), obs.end(), observations + static_cast<size_t>(k) * obs.size());
}

void VectorEnv::reset(std::optional<std::uint64_t> seed, double* observations,
                      const Record& record) {
  pool_.parallel_for(num_envs(), [&](int k) {
    PvEnv& e = *envs_[static_cast<size_t>(k)];
    if (seed) {
      e.reset(*seed + static_cast<std::uint64_t>(k));
    } else {
      e.reset();
    }
    needs_reset_[static_cast<size_t>(k)] = 0;
    if (record) record(k, e, EnvStep{});
    write_observation(k, observations);
  });
}

void VectorEnv::advance(const StepFn& step_env, const Record& record, double* observations) {
  pool_.parallel_for(num_envs(), [&](int k) {
    PvEnv& e = *envs_[static_cast<size_t>(k)];
    char& pending = needs_reset_[static_cast<size_t>(k)];
    EnvStep s;
    if (pending) {
      e.reset();  // from its own stream
      pending = 0;
    } else {
      s.stepped = true;
      s.result = step_env(k, e);
    }
    if (record) record(k, e, s);
    if (s.stepped && s.result.done) {
      if (autoreset_ == Autoreset::kSameStep) {
        e.reset();
      } else {
        pending = 1;
      }
    }
    write_observation(k, observations);
  });
}

void VectorEnv::step(const double* actions, double* observations, double* rewards, bool* dones,
                     bool* failed, const StepExtras& extras) {
  const int n = num_agents();
  const int act = 2 * n;
  advance([&](int k, PvEnv& e) { return e.step(actions + k * act); },
          [&](int k, const PvEnv& e, const EnvStep& s) {
            rewards[k] = s.stepped ? s.result.reward : 0.0;
            dones[k] = s.terminated() || s.truncated();
            failed[k] = s.terminated();
            if (extras.agent_rewards != nullptr) {
              std::copy(e.agent_rewards().begin(), e.agent_rewards().end(),
                        extras.agent_rewards + k * n);
            }
            if (extras.agent_voltage_terms != nullptr) {
              std::copy(e.agent_voltage_terms().begin(), e.agent_voltage_terms().end(),
                        extras.agent_voltage_terms + k * n);
            }
            if (extras.tallies != nullptr && s.stepped && !s.result.powerflow_failed) {
              extras.tallies[k].add_step(e);
            }
          },
          observations);
}

}  // namespace gridrl::env
