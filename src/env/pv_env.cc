#include "env/pv_env.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/error.h"
#include "env/hourly_controls.h"
#include "env/instance.h"
#include "env/solar.h"
#include "powerflow/controls.h"

namespace gridrl::env {
namespace {

std::unique_ptr<session::Session> load_session(const FeederSpec& feeder) {
  auto session = std::make_unique<session::Session>();
  session::load_feeder(session.get(), feeder);
  session->ensure_solved();
  return session;
}

// The PV's rated power p_rated = k Pmax and the inverter's S = R p_rated. The default R keeps
// the arithmetic from before R was an option (S = k Pmax / 0.9, rated P = 0.9 S): R x k Pmax
// and k Pmax round differently from those in the last bit for many loads, and default runs
// must reproduce earlier results bit for bit.
void size_inverter(const EnvConfig& config, Agent* agent) {
  const double largest_p_env_kw = config.pv_scale * agent->peak_load_kw;
  if (config.inverter_ratio == kDefaultInverterRatio) {
    agent->s_kva = largest_p_env_kw / 0.9;
    agent->p_rated_kw = 0.9 * agent->s_kva;
  } else {
    agent->p_rated_kw = largest_p_env_kw;
    agent->s_kva = config.inverter_ratio * agent->p_rated_kw;
  }
}

}  // namespace

double voltage_term(double v_pu, double band_pu) {
  return std::min(band_pu - std::fabs(1.0 - v_pu), 0.0) / kVoltageTermScalePu;
}

PvEnv::PvEnv(std::shared_ptr<const Instance> instance)
    : instance_(std::move(instance)),
      config_(instance_->config),
      data_(*instance_->data),
      hourly_(instance_->hourly.get()) {
  episode_hours_ = hours_in_set(config_.hours, data_.rows, data_.minutes_per_row);
  session_ = load_session(instance_->feeder);
  solve_options_ = solve_options_for(config_);
  build_agents();
  controlled_ = controlled_elements(session_->circuit());
  initial_state_ = capture_control_state(session_->circuit(), controlled_);
}

PvEnv::PvEnv(const FeederSpec& feeder, std::shared_ptr<const data::LoadData> data,
             const EnvConfig& config)
    : PvEnv(make_instance(feeder, std::move(data), config)) {}

void PvEnv::restore_control_state(int hour) {
  model::Circuit& circuit = session_->circuit();
  powerflow::PowerFlow& pf = session_->powerflow();
  apply_control_state(hourly_ ? hourly_->states[static_cast<size_t>(hour)] : initial_state_,
                      controlled_, &circuit, &pf);
  // Start the solve from the sources-only voltages, as the first one did, so that nothing of
  // the previous episode carries over.
  pf.reinitialize();
}

void PvEnv::build_agents() {
  model::Circuit& circuit = session_->circuit();
  powerflow::PowerFlow& pf = session_->powerflow();
  loads_ = bind_feeder_loads(circuit, pf, data_);
  for (size_t k : select_agent_loads(config_.agents, circuit, data_)) {
    Agent a;
    a.load_name = circuit.loads.items()[k].name;
    a.load_index = k;
    a.load_injection = loads_.injection[k];
    a.peak_load_kw = loads_.series[k]->peak_p_kw();
    size_inverter(config_, &a);
    a.mu = config_.mu_for(a.load_name);
    a.pv_injection = pf.add_injection_like_load(k);
    setup_measure(pf, &a);
    agents_.push_back(a);
  }
  const size_t n = agents_.size();
  p_kw_.assign(n, 0);
  q_kvar_.assign(n, 0);
  p_env_kw_.assign(n, 0);
  v_pu_.assign(n, 1.0);
  p_target_.assign(n, 0);
  q_target_.assign(n, 0);
  prev_load_p_.assign(n, 0);
  prev_load_q_.assign(n, 0);
  agent_load_p_.assign(n, 0);
  agent_load_q_.assign(n, 0);
  v_seen_pu_.assign(n, 1.0);
  moving_p_env_.assign(n, 0.0);
  offline_.assign(n, 0);
  observation_.assign(2 * n, 0.0);
  agent_rewards_.assign(n, 0.0);
  agent_voltage_terms_.assign(n, 0.0);
}

double PvEnv::load_p_kw(int i) const { return agent_load_p_[static_cast<size_t>(i)]; }
double PvEnv::load_q_kvar(int i) const { return agent_load_q_[static_cast<size_t>(i)]; }

void PvEnv::set_agent_loads(const RowBlend& blend) {
  for (size_t i = 0; i < agents_.size(); ++i) {
    const data::LoadSeries& series = *loads_.series[agents_[i].load_index];
    agent_load_p_[i] = blend.value(series.p_kw);
    agent_load_q_[i] = blend.value(series.q_kvar);
  }
}

void PvEnv::set_hour_loads(int hour) {
  loads_.set_row(&session_->powerflow(), hour);
  RowBlend row;
  row.row0 = row.row1 = hour;
  set_agent_loads(row);
}

double PvEnv::row_middle_hours() const {
  return (hour_ + 0.5) * data_.minutes_per_row / 60.0;  // exactly hour_ + 0.5 for hourly data
}

void PvEnv::sample_p_env() {
  const double irradiance =
      config_.scenario == ScenarioMode::kSolar
          ? clear_sky_irradiance_at(row_middle_hours(), config_.latitude_deg) *
                rng_.uniform(config_.cloud_min, 1.0)
          : 0.0;
  for (size_t i = 0; i < agents_.size(); ++i) {
    if (config_.scenario == ScenarioMode::kPaper) {
      const double x = std::max(0.0, load_p_kw(static_cast<int>(i)));
      p_env_kw_[i] = rng_.uniform(0.0, config_.pv_scale * x);
    } else {
      p_env_kw_[i] = agents_[i].p_rated_kw * irradiance;
    }
  }
}

bool PvEnv::solve_state() { return measure_solution(session_->powerflow().solve(solve_options_)); }

bool PvEnv::measure_solution(const powerflow::SolveSummary& solved) {
  const powerflow::PowerFlow& pf = session_->powerflow();
  last_iterations_ = solved.iterations;
  if (!solved.converged()) return false;
  for (size_t i = 0; i < agents_.size(); ++i) {
    const double v = measure_voltage_pu(pf, agents_[i]);
    if (!std::isfinite(v)) return false;
    v_pu_[i] = v;
  }
  return true;
}

void PvEnv::update_observation() {
  for (size_t i = 0; i < agents_.size(); ++i) {
    v_seen_pu_[i] = v_pu_[i];
    if (noise_sigma_pu_ > 0) v_seen_pu_[i] += noise_sigma_pu_ * noise_rng_.normal();
    observation_[2 * i] = p_kw_[i] / agents_[i].p_rated_kw - 1.0;
    observation_[2 * i + 1] = (1.0 - v_seen_pu_[i]) / 0.05;
  }
}

void PvEnv::set_measurement_noise(double sigma_pu, std::uint64_t seed) {
  noise_sigma_pu_ = sigma_pu;
  noise_rng_.seed(seed);
}

void PvEnv::set_offline(int i, bool offline) {
  const size_t k = static_cast<size_t>(i);
  if ((offline_[k] != 0) == offline) return;
  offline_[k] = offline ? 1 : 0;
  if (!offline) {  // reconnects at MPPT, unity power factor
    p_kw_[k] = p_env_kw_[k];
    q_kvar_[k] = 0;
  }
  apply_setpoints(p_kw_.data(), q_kvar_.data());
}

void PvEnv::reset(std::uint64_t seed) {
  rng_.seed(seed);
  reset();
}

void PvEnv::reset() {
  clock_external_ = false;
  powerflow::PowerFlow& pf = session_->powerflow();
  constexpr int kHourTries = 20;
  for (int attempt = 0; attempt < kHourTries; ++attempt) {
    hour_ = episode_hours_[rng_.below(static_cast<std::uint64_t>(episode_hours_.size()))];
    if (hourly_ && hourly_->failed[static_cast<size_t>(hour_)]) {
      ++failures_;  // this hour's load alone does not solve
      continue;
    }
    if (config_.episode_time_step_s > 0) {
      // From the row's start, the sky drawn for the episode; the regulators as the pass
      // left them at that row, held through the episode.
      clock_hours_ = hour_ * data_.minutes_per_row / 60.0;
      sky_ = CloudProcess(config_.cloud_min, kEpisodeCloudTauS, rng_.next());
      solar_p_env(clock_hours_, sky_.factor(), moving_p_env_.data());
      if (!start_series(clock_hours_, moving_p_env_.data(), true, 1.0)) {
        ++failures_;
        continue;
      }
      return;
    }
    // Regulators as the year's pass left them for this hour (settled on its load without
    // PV, hourly_controls.h); they stay frozen for the episode.
    restore_control_state(hour_);
    set_hour_loads(hour_);
    sample_p_env();
    for (size_t i = 0; i < agents_.size(); ++i) {
      p_kw_[i] = p_env_kw_[i];  // inverters start at MPPT, unity power factor
      q_kvar_[i] = 0;
      pf.set_injection_power(agents_[i].pv_injection, -p_kw_[i], -q_kvar_[i]);
      prev_load_p_[i] = agent_load_p_[i];
      prev_load_q_[i] = agent_load_q_[i];
    }
    if (!solve_state()) {
      ++failures_;
      continue;
    }
    t_ = 0;
    last_failed_ = false;
    update_observation();
    return;
  }
  throw Error("reset: the power flow failed for " + std::to_string(kHourTries) +
              " randomly drawn hours in a row; the feeder or its data cannot be solved");
}

void PvEnv::apply_setpoints(const double* p_kw, const double* q_kvar) {
  powerflow::PowerFlow& pf = session_->powerflow();
  for (size_t i = 0; i < agents_.size(); ++i) {
    const double s = agents_[i].s_kva;
    // Project onto the inverter limits: P into [0, p_env] first, then Q into the circle.
    const double p_max = offline_[i] ? 0.0 : p_env_kw_[i];
    const double p = std::clamp(std::isfinite(p_kw[i]) ? p_kw[i] : 0.0, 0.0, p_max);
    const double q_max = offline_[i] ? 0.0 : std::sqrt(std::max(0.0, s * s - p * p));
    const double q = std::clamp(std::isfinite(q_kvar[i]) ? q_kvar[i] : 0.0, -q_max, q_max);
    p_kw_[i] = p;
    q_kvar_[i] = q;
    pf.set_injection_power(agents_[i].pv_injection, -p, -q);
  }
}

StepResult PvEnv::end_step(const powerflow::SolveSummary& solved_flow) {
  StepResult r;
  ++t_;
  const bool solved = measure_solution(solved_flow);
  r.iterations = last_iterations_;
  if (!solved) {
    ++failures_;
    last_failed_ = true;
    r.powerflow_failed = true;
    r.reward = config_.failure_penalty;
    std::fill(agent_rewards_.begin(), agent_rewards_.end(), config_.failure_penalty);
    std::fill(agent_voltage_terms_.begin(), agent_voltage_terms_.end(), config_.failure_penalty);
    r.done = true;
    return r;  // the observation keeps the last valid state
  }
  update_observation();
  score_state();
  double sum = 0;  // the mean of the terms score_state just computed, not computed again
  for (double a : agent_rewards_) sum += a;
  r.reward = sum / static_cast<double>(agents_.size());
  r.done = t_ >= config_.episode_steps;
  return r;
}

void PvEnv::score_state() {
  for (size_t i = 0; i < agents_.size(); ++i) {
    agent_voltage_terms_[i] = voltage_term(i);
    agent_rewards_[i] = agent_voltage_terms_[i] + solar_term(i);
  }
}

void PvEnv::solar_p_env(double sun_hours, double cloud, double* p_env_kw) const {
  const double irradiance = clear_sky_irradiance_at(sun_hours, config_.latitude_deg) * cloud;
  for (size_t i = 0; i < agents_.size(); ++i) p_env_kw[i] = agents_[i].p_rated_kw * irradiance;
}

void PvEnv::begin_series(double hours, const double* p_env_kw, bool settled, double load_scale) {
  clock_external_ = true;
  if (!start_series(hours, p_env_kw, settled, load_scale)) {
    throw Error("the power flow of the feeder at hour " + std::to_string(hours) +
                " of the data (inverters at MPPT) does not converge");
  }
}

bool PvEnv::start_series(double hours, const double* p_env_kw, bool settled, double load_scale) {
  powerflow::PowerFlow& pf = session_->powerflow();
  hour_ = row_at(hours, data_.rows, data_.minutes_per_row);
  apply_control_state(
      settled && hourly_ ? hourly_->states[static_cast<size_t>(hour_)] : initial_state_,
      controlled_, &session_->circuit(), &pf);
  pf.reinitialize();
  for (size_t i = 0; i < agents_.size(); ++i) {
    p_kw_[i] = std::max(0.0, p_env_kw[i]);  // MPPT, unity power factor (set_conditions limits)
    q_kvar_[i] = 0;
  }
  set_conditions(hours, p_env_kw, load_scale);
  for (size_t i = 0; i < agents_.size(); ++i) {
    prev_load_p_[i] = agent_load_p_[i];
    prev_load_q_[i] = agent_load_q_[i];
  }
  if (!solve_state()) return false;
  t_ = 0;
  last_failed_ = false;
  update_observation();
  score_state();
  return true;
}

void PvEnv::advance_clock() {
  const double dt_s = config_.episode_time_step_s;
  clock_hours_ += dt_s / 3600.0;
  const double cloud = sky_.advance(dt_s);
  solar_p_env(clock_hours_ - dt_s / 7200.0, cloud, moving_p_env_.data());
  set_conditions(clock_hours_, moving_p_env_.data());
}

void PvEnv::set_conditions(double hours, const double* p_env_kw, double load_scale) {
  const RowBlend blend = row_blend(hours, data_.rows, data_.minutes_per_row);
  hour_ = row_at(hours, data_.rows, data_.minutes_per_row);
  loads_.set_blend(&session_->powerflow(), blend, load_scale);
  set_agent_loads(blend);
  for (size_t i = 0; i < agents_.size(); ++i) {
    agent_load_p_[i] *= load_scale;
    agent_load_q_[i] *= load_scale;
  }
  for (size_t i = 0; i < agents_.size(); ++i) {
    p_env_kw_[i] = std::max(0.0, p_env_kw[i]);
  }
  // An inverter cannot deliver more than the sun gives: the present setpoints, cut to the
  // new limits, hold until the controller moves them.
  apply_setpoints(p_kw_.data(), q_kvar_.data());
}

bool PvEnv::remeasure() {
  const powerflow::PowerFlow& pf = session_->powerflow();
  for (size_t i = 0; i < agents_.size(); ++i) {
    const double v = measure_voltage_pu(pf, agents_[i]);
    if (!std::isfinite(v)) return false;
    v_pu_[i] = v;
  }
  update_observation();
  score_state();
  return true;
}

StepResult PvEnv::step(const double* actions) {
  begin_step(actions);
  return end_step(powerflow().solve(solve_options_));
}

StepResult PvEnv::step_setpoints(const double* p_kw, const double* q_kvar) {
  begin_step_setpoints(p_kw, q_kvar);
  return end_step(powerflow().solve(solve_options_));
}

void PvEnv::begin_step(const double* actions) {
  if (config_.episode_time_step_s > 0 && !clock_external_) advance_clock();
  for (size_t i = 0; i < agents_.size(); ++i) {
    const double a_p = std::clamp(std::isfinite(actions[2 * i]) ? actions[2 * i] : 0.0, -1.0, 1.0);
    const double a_q =
        std::clamp(std::isfinite(actions[2 * i + 1]) ? actions[2 * i + 1] : 0.0, -1.0, 1.0);
    // Integral controller (paper eq. 9): increments plus the observed change in load.
    const double load_p = agent_load_p_[i];
    const double load_q = agent_load_q_[i];
    const double s = agents_[i].s_kva;
    p_target_[i] = config_.q_only
                       ? p_env_kw_[i]
                       : p_kw_[i] + config_.dp_max_frac * s * a_p + (load_p - prev_load_p_[i]);
    q_target_[i] = q_kvar_[i] + config_.dq_max_frac * s * a_q + (load_q - prev_load_q_[i]);
    prev_load_p_[i] = load_p;
    prev_load_q_[i] = load_q;
  }
  apply_setpoints(p_target_.data(), q_target_.data());
}

void PvEnv::begin_step_setpoints(const double* p_kw, const double* q_kvar) {
  if (config_.episode_time_step_s > 0 && !clock_external_) advance_clock();
  apply_setpoints(p_kw, q_kvar);
}

bool PvEnv::violates(int i) const {
  return std::fabs(1.0 - v_pu_[static_cast<size_t>(i)]) > config_.delta;
}

double PvEnv::solar_term_per_kw(int i) const {
  const Agent& a = agents_[static_cast<size_t>(i)];
  return a.mu / a.p_rated_kw;
}

double PvEnv::voltage_term(size_t i) const { return env::voltage_term(v_pu_[i], config_.delta); }

double PvEnv::solar_term(size_t i) const { return solar_term(i, p_kw_[i]); }

double PvEnv::solar_term(size_t i, double p_kw) const {
  return agents_[i].mu * (p_kw / agents_[i].p_rated_kw);
}

double PvEnv::agent_reward_now(int i) const {
  const size_t k = static_cast<size_t>(i);
  return voltage_term(k) + solar_term(k);
}

double PvEnv::reward_now() const {
  double sum = 0;
  for (int i = 0; i < num_agents(); ++i) sum += agent_reward_now(i);
  return sum / static_cast<double>(agents_.size());
}

}  // namespace gridrl::env
