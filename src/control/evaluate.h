// Runs a controller for N episodes and summarises what a power engineer asks: reward,
// voltage violations (share of bus-steps outside 1 +- delta), voltage range, curtailment,
// reactive power use, power-flow failures. Optionally writes per-episode and per-bus CSVs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "control/baselines.h"
#include "control/stability.h"
#include "env/pv_env.h"

namespace gridrl::control {

// One step of the environment under a controller: its setpoints, or its incremental actions
// through the environment's integral controller. `actions` holds 2 per agent, `p_kw` and
// `q_kvar` one (scratch the caller allocates once).
env::StepResult controller_step(env::PvEnv* env, Controller* controller,
                                std::vector<double>* actions, std::vector<double>* p_kw,
                                std::vector<double>* q_kvar);

struct EvaluationOptions {
  int episodes = 10;
  std::uint64_t seed = 1;  // episode e starts with env.reset(seed + e)
  // Episodes whose start gets the stability certificate (stability.h; the first ones, -1:
  // all, 0: none). Each costs a linearization and an eigenvalue problem of the agents' size.
  int certificate_episodes = -1;
};

struct EpisodeRecord {
  int episode = 0, hour = 0;
  double reward = 0;              // sum of step rewards
  double violation_fraction = 0;  // over agent-steps
  double final_violation_fraction = 0;
  double v_min_pu = 0, v_max_pu = 0;
  double p_over_penv = 0;  // mean over agent-steps with p_env > 0
  double q_over_s = 0;     // mean signed Q/S over agent-steps
  bool failed = false;
  // The closed loop's spectral radius at the episode's start (stability.h); NaN when not
  // computed (the controller gives no slopes, or beyond certificate_episodes).
  double loop_spectral_radius = 0;
};

struct BusRecord {
  std::string load_name;
  double s_kva = 0;
  double v_mean = 0, v_min = 10, v_max = 0;  // over all steps
  double v_final_mean = 0;                   // mean over episodes of the last step's V
  double p_over_penv = 0, q_over_s = 0;      // means over steps
  double violation_fraction = 0;
};

struct FinalState {  // one bus at the last step of one episode (for distributions)
  int episode;
  int agent;
  double v_pu, p_over_penv, q_over_s;
};

struct EvaluationResult {
  std::string controller;
  int agents = 0;
  double mean_episode_reward = 0;
  double violation_fraction = 0;
  double final_violation_fraction = 0;
  double v_min_pu = 0, v_max_pu = 0;
  double mean_p_over_penv = 0;
  double mean_q_over_s = 0;
  double curtailment_fraction = 0;  // 1 - sum P / sum p_env
  CertificateSummary certificate;   // over the episodes that got one
  long long powerflow_failures = 0;
  double wall_s = 0;
  long long env_steps = 0;
  std::vector<EpisodeRecord> episodes;
  std::vector<BusRecord> buses;
  std::vector<FinalState> finals;
};

EvaluationResult evaluate(env::PvEnv* env, Controller* controller, const EvaluationOptions& o);

// CSV writers (atomic: written to a temporary file, then renamed).
void write_episode_csv(const EvaluationResult& r, const std::string& path);
void write_bus_csv(const EvaluationResult& r, const std::string& path);
void write_final_state_csv(const EvaluationResult& r, const env::PvEnv& env,
                           const std::string& path);

}  // namespace gridrl::control
