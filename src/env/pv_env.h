// The control problem (docs/problem.md) on a real feeder: one PV inverter per agent bus,
// local state, incremental (integral-controller) actions, one-step setpoint delay, the
// system-wide reward, 100-step episodes on a randomly drawn row of load data (an hour of the
// hourly data).
//
//   PvEnv env(make_instance(feeder, data, config));  // instance.h: shared by many envs
//   env.reset(seed);                   // draws an hour and p_env, settles regulators
//   StepResult r = env.step(actions);  // actions: [aP_0, aQ_0, aP_1, aQ_1, ...] in [-1, 1]
//   env.observation();                 // [sP_0, sV_0, sP_1, sV_1, ...]
//
// What-if power flows and sensitivities on the same feeder (for whoever sees the whole feeder:
// the oracle, the stability certificate) are env/feeder_probe.h's.
//
// step() allocates nothing (tests/alloc counts it). A failed power flow ends the episode with
// config.failure_penalty as the reward; no NaN ever leaves the environment.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "data/load_data.h"
#include "env/agents.h"
#include "env/cloud_process.h"
#include "env/config.h"
#include "env/feeder_loads.h"
#include "env/hourly_controls.h"
#include "env/instance.h"
#include "env/rng.h"
#include "session/feeder.h"
#include "session/session.h"

namespace gridrl::env {

// An agent's voltage term of the reward, R_V = min(band - |1 - V|, 0) / kVoltageTermScalePu
// (docs/problem.md): the environment's band is delta; the oracle narrows it by its margin.
inline constexpr double kVoltageTermScalePu = 0.05;
double voltage_term(double v_pu, double band_pu);

struct StepResult {
  double reward = 0;
  bool done = false;
  bool powerflow_failed = false;
  int iterations = 0;  // power-flow iterations of this step
};

class PvEnv {
 public:
  explicit PvEnv(std::shared_ptr<const Instance> instance);
  // An environment with an instance of its own (one environment alone: tests, one-offs).
  PvEnv(const FeederSpec& feeder, std::shared_ptr<const data::LoadData> data,
        const EnvConfig& config);

  int num_agents() const { return static_cast<int>(agents_.size()); }
  int observation_size() const { return 2 * num_agents(); }
  const std::vector<Agent>& agents() const { return agents_; }
  const EnvConfig& config() const { return config_; }

  // Starts an episode. With a seed the environment's generator is reseeded first; without
  // one it continues its own stream (what a vector env does between episodes).
  void reset(std::uint64_t seed);
  void reset();
  // Incremental actions, 2 per agent, clipped to [-1, 1].
  StepResult step(const double* actions);
  // Direct setpoints (kW, kvar injected, per agent), for baseline controllers: the same
  // projection onto the inverter limits, delay and reward as step().
  StepResult step_setpoints(const double* p_kw, const double* q_kvar);
  // A step in two halves, for a vector env that solves its environments' power flows together
  // (powerflow/lockstep_solver.h): begin_step (or begin_step_setpoints) sets the new
  // injections and solves nothing; the caller solves powerflow() with solve_options(); end_step
  // takes that solve's summary and measures, scores and observes. step() is the three in a row.
  void begin_step(const double* actions);
  void begin_step_setpoints(const double* p_kw, const double* q_kvar);
  StepResult end_step(const powerflow::SolveSummary& solved);

  const std::vector<double>& observation() const { return observation_; }
  // Per-agent quantities of the present state.
  double v_pu(int i) const { return v_pu_[static_cast<size_t>(i)]; }
  // The voltage agent i's controller sees: v_pu(i) plus the measurement noise, if any.
  double measured_v_pu(int i) const { return v_seen_pu_[static_cast<size_t>(i)]; }
  double p_kw(int i) const { return p_kw_[static_cast<size_t>(i)]; }
  double q_kvar(int i) const { return q_kvar_[static_cast<size_t>(i)]; }
  double p_env_kw(int i) const { return p_env_kw_[static_cast<size_t>(i)]; }
  double s_kva(int i) const { return agents_[static_cast<size_t>(i)].s_kva; }
  double p_rated_kw(int i) const { return agents_[static_cast<size_t>(i)].p_rated_kw; }
  double load_p_kw(int i) const;  // agent i's load at the present conditions
  double load_q_kvar(int i) const;
  int hour() const { return hour_; }  // the episode's row of the load data (an hour if hourly)
  int steps_taken() const { return t_; }
  long long powerflow_failures() const { return failures_; }
  bool last_step_failed() const { return last_failed_; }
  // Reward terms of the present state (the last step's reward is their combination).
  double reward_now() const;
  // Agent i's own terms R_V,i + mu_i R_P,i of the present state; the reward is their mean.
  double agent_reward_now(int i) const;
  // The last step's per-agent rewards (each config.failure_penalty after a failed step) and
  // their voltage terms R_V,i alone (likewise).
  const std::vector<double>& agent_rewards() const { return agent_rewards_; }
  const std::vector<double>& agent_voltage_terms() const { return agent_voltage_terms_; }
  // Agent i's solar term's weight per kW (mu_i R_P,i = weight x P_i), for a controller that
  // optimizes the reward.
  double solar_term_per_kw(int i) const;
  bool violates(int i) const;  // |1 - V_i| > delta

  // Time series (control/simulation.h): the feeder at moments of the data, the inverters'
  // setpoints carried from one moment to the next instead of reset.
  // Starts at `hours` since the data's start: the regulators and capacitors as the pass
  // through the data left them at that row (hourly_controls.h; the script's own state with
  // `settled` false or without the pass), the conditions set, the inverters at MPPT with unity
  // power factor, solved from the sources-only voltages. Throws Error when that fails.
  void begin_series(double hours, const double* p_env_kw, bool settled, double load_scale = 1.0);
  // Every agent's available PV at the moment `sun_hours` under a sky of `cloud`:
  // p_rated x clear-sky irradiance (solar.h) x cloud, into p_env_kw (one per agent).
  void solar_p_env(double sun_hours, double cloud, double* p_env_kw) const;
  // New conditions, nothing solved: every load with data at `hours` (feeder_loads.h's
  // RowBlend) times load_scale, each agent's available PV p_env_kw; the setpoints cut to the
  // new limits.
  void set_conditions(double hours, const double* p_env_kw, double load_scale = 1.0);
  // Agent i's inverter disconnected (P = Q = 0 whatever is asked) or back, restarting at
  // MPPT with unity power factor. Nothing is solved.
  void set_offline(int i, bool offline);
  bool offline(int i) const { return offline_[static_cast<size_t>(i)] != 0; }
  // Gaussian noise of sigma_pu on every voltage a controller sees (measured_v_pu and the
  // observation), drawn anew at each measurement from its own seeded stream; 0: none.
  void set_measurement_noise(double sigma_pu, std::uint64_t seed);
  // Measures and scores the present power-flow solution again (after the time-mode controls
  // re-solved it); false when an agent's voltage is not finite.
  bool remeasure();
  session::Session& session() { return *session_; }

  powerflow::PowerFlow& powerflow() { return session_->powerflow(); }
  // How each step solves (the script's tolerance and iteration limit).
  const powerflow::SolveOptions& solve_options() const { return solve_options_; }
  // The per-hour regulator states resets use (null: the script's own, settle_regulators off).
  const HourlyControls* hourly_controls() const { return hourly_; }
  // Sets every load with data to row `hour` of the data (PV untouched).
  void set_hour_loads(int hour);
  // The middle of the episode's row, hours since midnight, January 1st (the solar clock).
  double row_middle_hours() const;
  const data::LoadData& data() const { return data_; }

 private:
  void build_agents();
  void restore_control_state(int hour);
  bool solve_state();  // power flow of the present injections, then measure; false on failure
  bool measure_solution(const powerflow::SolveSummary& solved);  // false on failure
  void sample_p_env();
  void apply_setpoints(const double* p_kw, const double* q_kvar);
  void update_observation();
  void score_state();  // the per-agent rewards of the measured state
  // begin_series without the throw: false when the start's power flow fails.
  bool start_series(double hours, const double* p_env_kw, bool settled, double load_scale);
  // Episodes that move through time (config.episode_time_step_s > 0): the clock one step on,
  // the loads and the sun with it.
  void advance_clock();
  // Each agent's own load (kW, kvar drawn) at the present conditions, for the integral
  // controller's feed-forward.
  void set_agent_loads(const RowBlend& blend);
  // Agent i's reward terms R_V,i and mu_i R_P,i of the present state.
  double voltage_term(size_t i) const;
  double solar_term(size_t i) const;
  double solar_term(size_t i, double p_kw) const;  // ... had it produced p_kw

  std::shared_ptr<const Instance> instance_;
  const EnvConfig& config_;       // the instance's
  const data::LoadData& data_;    // the instance's
  const HourlyControls* hourly_;  // the instance's (null: the script's own state)
  std::unique_ptr<session::Session> session_;
  std::vector<Agent> agents_;
  FeederLoads loads_;
  Rng rng_;
  powerflow::SolveOptions solve_options_;
  std::vector<int> episode_hours_;  // config.hours among the data's hours
  int hour_ = 0;
  int t_ = 0;
  bool last_failed_ = false;
  int last_iterations_ = 0;  // of the last solve_state()
  long long failures_ = 0;
  std::vector<double> p_kw_, q_kvar_, p_env_kw_, v_pu_, observation_, agent_rewards_;
  std::vector<double> agent_voltage_terms_;
  std::vector<double> p_target_, q_target_;
  std::vector<double> prev_load_p_, prev_load_q_;
  std::vector<double> agent_load_p_, agent_load_q_;  // at the present conditions
  std::vector<double> v_seen_pu_;                    // what the controllers see
  std::vector<char> offline_;
  // Episodes over time: the clock (hours since the data's start) and the sky.
  double clock_hours_ = 0;
  // begin_series: a run over time drives the clock (set_conditions), not the episode's steps.
  bool clock_external_ = false;
  CloudProcess sky_{0.2, 0, 1};
  std::vector<double> moving_p_env_;
  double noise_sigma_pu_ = 0;
  Rng noise_rng_;
  static constexpr double kEpisodeCloudTauS = 900;  // as gridrl simulate's default
  // The elements regulator and capacitor controls move, and their state in the script.
  ControlledElements controlled_;
  ControlState initial_state_;
};

}  // namespace gridrl::env
