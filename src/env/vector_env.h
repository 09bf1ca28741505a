// K environments stepped in parallel on a thread pool. Environment k is seeded seed + k and
// keeps its own random stream, so results do not depend on the number of threads.
//
// When an episode ends (terminated: its power flow failed; truncated: its steps ran out) the
// environment is reset either
//   - at once (Autoreset::kSameStep, what training uses): the observation returned for it is
//     the new episode's first, and the final one is not seen; or
//   - by the next step (Autoreset::kNextStep, Gymnasium 1.x's vector convention): the step
//     returns the final observation, and the following step resets the environment instead of
//     stepping it (its action is ignored), returning the new episode's first observation with
//     reward 0 and neither flag.
// Either way environment k meets the same episodes, in the same order.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "common/thread_pool.h"
#include "env/pv_env.h"
#include "env/step_metrics.h"
#include "powerflow/lockstep_solver.h"

namespace gridrl::env {

enum class Autoreset { kSameStep, kNextStep };

// What a step can write besides observations, rewards and done flags (each null: not wanted).
struct StepExtras {
  double* agent_rewards = nullptr;        // num_envs x n: PvEnv::agent_rewards
  double* agent_voltage_terms = nullptr;  // num_envs x n: PvEnv::agent_voltage_terms
  AgentStepTally* tallies = nullptr;      // num_envs: each environment's post-step state is
                                          // added (before an autoreset; not after a failure)
  // num_envs x obs_size: where an episode was truncated (its steps ran out), the observation
  // it ended with, written before a same-step reset (other rows are left as they are).
  double* final_observations = nullptr;
};

// Environment k's part of one step.
struct EnvStep {
  bool stepped = false;  // false: reset instead (kNextStep after an episode's end, or reset())
  StepResult result;     // when stepped
  bool terminated() const { return stepped && result.powerflow_failed; }
  bool truncated() const { return stepped && result.done && !result.powerflow_failed; }
};

class VectorEnv {
 public:
  VectorEnv(const std::shared_ptr<const Instance>& instance, int num_envs, int num_threads,
            Autoreset autoreset = Autoreset::kSameStep);

  int num_envs() const { return static_cast<int>(envs_.size()); }
  int num_agents() const { return envs_.front()->num_agents(); }
  int observation_size() const { return envs_.front()->observation_size(); }
  Autoreset autoreset() const { return autoreset_; }
  PvEnv& env(int k) { return *envs_[static_cast<size_t>(k)]; }
  const PvEnv& env(int k) const { return *envs_[static_cast<size_t>(k)]; }

  // What a caller reads of environment k right after its part of a step (or reset), on the
  // pool's thread, before a same-step reset: the environment and what it did.
  using Record = std::function<void(int k, const PvEnv& env, const EnvStep& step)>;
  // How environment k begins a step: PvEnv::begin_step with its actions, or
  // begin_step_setpoints as the baselines give. The vector env solves and ends it.
  using BeginFn = std::function<void(int k, PvEnv& env)>;

  // Resets every environment: with a seed env k restarts its stream at seed + k, without one
  // each continues its own; observations: num_envs x obs_size.
  void reset(std::optional<std::uint64_t> seed, double* observations, const Record& record = {});
  // actions: num_envs x (2 n); rewards, dones (terminated or truncated) and failed
  // (terminated): num_envs each. Allocates nothing (tests/alloc counts it).
  void step(const double* actions, double* observations, double* rewards, bool* dones, bool* failed,
            const StepExtras& extras = {});
  // The general step: each environment begins its step by begin_env (or is reset, see above),
  // their power flows are solved (below), then record sees each, then its observation goes to
  // row k of `observations`. Each thread takes a fixed share of the environments and solves
  // theirs in lockstep (powerflow/lockstep_solver.h): environments with the same regulator
  // and capacitor states share passes over their factors; every result is bitwise what
  // PvEnv::step gives alone.
  void advance(const BeginFn& begin_env, const Record& record, double* observations);
  // The share of the steps' triangular solves so far that passed over the factors with
  // another environment's (0 when no two environments' controls agreed, or one environment
  // per thread).
  double shared_solve_fraction() const;
  // Off: each environment solves alone (LockstepSolver::set_sharing; the same results), for
  // timing the two side by side (gridrl bench env).
  void set_solve_sharing(bool on);

 private:
  void write_observation(int k, double* observations) const;
  // Thread share c of advance(): environments [first_env(c), first_env(c + 1)).
  void advance_share(int c, const BeginFn& begin_env, const Record& record, double* observations);
  int first_env(int share) const { return share * num_envs() / pool_.size(); }

  std::vector<std::unique_ptr<PvEnv>> envs_;
  Autoreset autoreset_;
  std::vector<char> needs_reset_;  // kNextStep: env k's last step ended its episode
  ThreadPool pool_;
  // Per environment (each share uses its own range): what its share's solver solves.
  std::vector<powerflow::PowerFlow*> flows_;
  std::vector<const powerflow::SolveOptions*> solve_options_;
  std::vector<powerflow::SolveSummary> solved_;
  std::vector<powerflow::LockstepSolver> solvers_;  // one per share
};

}  // namespace gridrl::env
