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
  const size_t n = static_cast<size_t>(num_envs);
  flows_.assign(n, nullptr);
  solve_options_.assign(n, nullptr);
  solved_.assign(n, powerflow::SolveSummary{});
  solvers_.resize(static_cast<size_t>(pool_.size()));
  for (int c = 0; c < pool_.size(); ++c) {
    solvers_[static_cast<size_t>(c)].reserve(first_env(c + 1) - first_env(c),
                                             envs_.front()->powerflow().network().num_nodes());
  }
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

void VectorEnv::advance_share(int c, const BeginFn& begin_env, const Record& record,
                              double* observations) {
  const int first = first_env(c), end = first_env(c + 1);
  int count = 0;  // environments of the share that step (the others reset)
  for (int k = first; k < end; ++k) {
    if (needs_reset_[static_cast<size_t>(k)]) continue;
    PvEnv& e = *envs_[static_cast<size_t>(k)];
    begin_env(k, e);
    const size_t slot = static_cast<size_t>(first + count++);
    flows_[slot] = &e.powerflow();
    solve_options_[slot] = &e.solve_options();
  }
  const size_t at = static_cast<size_t>(first);
  solvers_[static_cast<size_t>(c)].solve(count, flows_.data() + at, solve_options_.data() + at,
                                         solved_.data() + at);
  int next = 0;
  for (int k = first; k < end; ++k) {
    PvEnv& e = *envs_[static_cast<size_t>(k)];
    char& pending = needs_reset_[static_cast<size_t>(k)];
    EnvStep s;
    if (pending) {
      e.reset();  // from its own stream
      pending = 0;
    } else {
      s.stepped = true;
      s.result = e.end_step(solved_[at + static_cast<size_t>(next++)]);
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
}

// The callbacks of a step capture one pointer each: small enough for std::function's inline
// storage, so that a step allocates nothing (tests/alloc counts it).
void VectorEnv::advance(const BeginFn& begin_env, const Record& record, double* observations) {
  struct Job {
    VectorEnv* self;
    const BeginFn* begin_env;
    const Record* record;
    double* observations;
  };
  const Job job{this, &begin_env, &record, observations};
  pool_.parallel_for(pool_.size(), [j = &job](int c) {
    j->self->advance_share(c, *j->begin_env, *j->record, j->observations);
  });
}

double VectorEnv::shared_solve_fraction() const {
  long long solved = 0, shared = 0;
  for (const powerflow::LockstepSolver& s : solvers_) {
    solved += s.sides_solved();
    shared += s.sides_shared();
  }
  return solved > 0 ? static_cast<double>(shared) / static_cast<double>(solved) : 0.0;
}

void VectorEnv::set_solve_sharing(bool on) {
  for (powerflow::LockstepSolver& s : solvers_) s.set_sharing(on);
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
  advance([o = &out](int k, PvEnv& e) { e.begin_step(o->actions + k * 2 * o->n); },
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
