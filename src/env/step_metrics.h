// The per-agent figures every command reports (train's metrics.csv, evaluate's summary, the
// report's tables), defined once. docs/metrics.md states them for users.
//
// Each figure is taken over agent-steps: after every step, each agent's state is what its
// action produced (the state the next action is chosen in). A step whose power flow failed
// has no meaningful state and is not counted (the failures are counted on their own).
//   violation_fraction  agent-steps with |1 - V| > delta (PvEnv::violates)
//   mean_p_over_penv    mean of P / p_env over the sunlit agent-steps (p_env > kSunlitKw);
//                       1 when no agent-step was sunlit (nothing could be curtailed)
//   mean_q_over_s       mean of the signed Q / S over all agent-steps
//   curtailment_fraction  1 - sum P / sum p_env (energy-weighted; 0 without sun)
//   v_min_pu, v_max_pu, v_mean_pu  over all agent-steps
#pragma once

#include "env/pv_env.h"

namespace gridrl::env {

// Below this available power (kW) an inverter has no sun: P / p_env is not defined.
inline constexpr double kSunlitKw = 1e-9;

// P / p_env of agent i in the present state (1 without sun).
double p_over_penv(const PvEnv& env, int i);

class AgentStepTally {
 public:
  // Adds agent i's present state.
  void add(const PvEnv& env, int i);
  // Adds every agent's present state (one step of the environment).
  void add_step(const PvEnv& env);
  void merge(const AgentStepTally& other);
  // Its counts and sums as kPackedSize numbers, and back (to gather tallies across the
  // processes of a distributed run; counts stay exact below 2^53).
  static constexpr int kPackedSize = 10;
  void pack(double* out) const;
  static AgentStepTally unpack(const double* in);

  long long agent_steps() const { return agent_steps_; }
  double violation_fraction() const;
  double mean_p_over_penv() const;
  double mean_q_over_s() const;
  double curtailment_fraction() const;
  double v_min_pu() const;  // 0 with no agent-steps
  double v_max_pu() const;
  double v_mean_pu() const;

 private:
  long long agent_steps_ = 0, violations_ = 0, sunlit_steps_ = 0;
  double p_over_penv_sum_ = 0, q_over_s_sum_ = 0, p_kw_sum_ = 0, p_env_kw_sum_ = 0, v_sum_ = 0;
  double v_min_ = 1e9, v_max_ = -1e9;
};

}  // namespace gridrl::env
