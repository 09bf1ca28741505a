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

void VectorEnv::advance_env(int k, const StepFn& step_env, const Record& record,
                            double* observations) {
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
}

// The callbacks of a step capture one pointer each: small enough for std::function's inline
// storage, so that a step allocates nothing (tests/alloc counts it).
void VectorEnv::advance(const StepFn& step_env, const Record& record, double* observations) {
  struct Job {
    VectorEnv* self;
    const StepFn* step_env;
    const Record* record;
    double* observations;
  };
  const Job job{this, &step_env, &record, observations};
  pool_.parallel_for(num_envs(), [j = &job](int k) {
    j->self->advance_env(k, *j->step_env, *j->record, j->observations);
  });
}

void VectorEnv::step(const double* actions, double* observations, double* rewards, bool* dones,
                     bool* failed, const StepExtras& extras) {
  struct Out {
    const double* actions;
    double* rewards;
    bool* dones;
    bool* failed;
    const StepExtras* extras;
    int n;
  };
  const Out out{actions, rewards, dones, failed, &extras, num_agents()};
  advance([o = &out](int k, PvEnv& e) { return e.step(o->actions + k * 2 * o->n); },
          [o = &out](int k, const PvEnv& e, const EnvStep& s) {
            const int n = o->n;
            o->rewards[k] = s.stepped ? s.result.reward : 0.0;
            o->dones[k] = s.terminated() || s.truncated();
            o->failed[k] = s.terminated();
            if (o->extras->agent_rewards != nullptr) {
              std::copy(e.agent_rewards().begin(), e.agent_rewards().end(),
                        o->extras->agent_rewards + k * n);
            }
            if (o->extras->agent_voltage_terms != nullptr) {
              std::copy(e.agent_voltage_terms().begin(), e.agent_voltage_terms().end(),
                        o->extras->agent_voltage_terms + k * n);
            }
            if (o->extras->tallies != nullptr && s.stepped && !s.result.powerflow_failed) {
              o->extras->tallies[k].add_step(e);
            }
            if (o->extras->final_observations != nullptr && s.truncated()) {
              const std::vector<double>& obs = e.observation();
              std::copy(obs.begin(), obs.end(),
                        o->extras->final_observations + static_cast<size_t>(k) * obs.size());
            }
          },
          observations);
}

}  // namespace gridrl::env
