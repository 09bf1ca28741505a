#include "rl/rollout_collector.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <cmath>

#include "env/feeder_probe.h"
#include "rl/neighbour_reward.h"
#include "rl/ppo.h"

namespace gridrl::rl {

void EnvRolloutStats::pack(double* out) const {
  out[0] = completed_return_sum;
  out[1] = completed;
  out[2] = cut_return;
  out[3] = cut_length;
  out[4] = static_cast<double>(failures);
  state.pack(out + 5);
}

EnvRolloutStats EnvRolloutStats::unpack(const double* in) {
  EnvRolloutStats s;
  s.completed_return_sum = in[0];
  s.completed = static_cast<int>(in[1]);
  s.cut_return = in[2];
  s.cut_length = static_cast<int>(in[3]);
  s.failures = static_cast<long long>(in[4]);
  s.state = env::AgentStepTally::unpack(in + 5);
  return s;
}

RolloutSummary summarize(const std::vector<EnvRolloutStats>& envs, double episode_steps) {
  RolloutSummary summary;
  for (const EnvRolloutStats& e : envs) {
    summary.reward_sum += e.completed_return_sum;
    summary.completed += e.completed;
    summary.failures += e.failures;
    summary.state.merge(e.state);
    if (e.cut_length == 0) continue;
    summary.partial_scaled_sum += e.cut_return * episode_steps / e.cut_length;
    ++summary.partial;
  }
  return summary;
}

namespace {

EnvShare whole_run_if_unset(EnvShare share, int run_envs) {
  if (share.count == 0) share = {0, run_envs};
  return share;
}

}  // namespace

RolloutCollector::RolloutCollector(const TrainSettings& settings,
                                   const std::shared_ptr<const env::Instance>& instance,
                                   int num_threads, EnvShare share)
    : venv_(std::make_unique<env::VectorEnv>(
          instance, whole_run_if_unset(share, settings.ppo.num_envs).count, num_threads)),
      n_(venv_->num_agents()),
      envs_(venv_->num_envs()),
      run_envs_(settings.ppo.num_envs),
      first_env_(share.first),
      steps_per_env_(settings.ppo.steps_per_update / settings.ppo.num_envs),
      heads_(settings.ppo.reward == RewardMode::kLocal ? n_ : 1),
      neighbor_weight_(settings.ppo.neighbor_weight),
      gamma_(settings.ppo.gamma),
      bootstrap_truncated_(settings.ppo.bootstrap_truncated) {
  const size_t k = static_cast<size_t>(envs_), d = 2 * static_cast<size_t>(n_);
  obs_d_.assign(k * d, 0.0);
  act_d_.assign(k * d, 0.0);
  rew_d_.assign(k, 0.0);
  agent_rew_d_.assign(k * static_cast<size_t>(n_), 0.0);
  done_b_.reset(new bool[k]);
  failed_b_.reset(new bool[k]);
  if (bootstrap_truncated_) {
    final_obs_d_.assign(k * d, 0.0);
    final_values_.assign(static_cast<size_t>(heads_), 0.0f);
  }
  obs_view_ = torch::from_blob(obs_d_.data(), {envs_, 2 * n_}, torch::kFloat64);
  act_view_ = torch::from_blob(act_d_.data(), {envs_, 2 * n_}, torch::kFloat64);
  noise_ = torch::zeros({run_envs_, 2 * n_});
  share_noise_ = noise_.narrow(0, first_env_, envs_);
  if (neighbor_weight_ > 0) {
    agent_v_d_.assign(k * static_cast<size_t>(n_), 0.0);
    // The coupling of one reset state (the sensitivity varies little with the operating
    // point); the first collection's reset leaves nothing of this one (PvEnv::reset).
    env::PvEnv& e = venv_->env(0);
    e.reset(settings.seed);
    coupling_ = neighbour_coupling(env::FeederProbe(&e).voltage_sensitivity(), n_);
  }
}

std::vector<EnvRolloutStats> RolloutCollector::collect(std::uint64_t seed_iter, const Actor& actor,
                                                       const Critic& critic,
                                                       RolloutBuffer* buffer) {
  torch::NoGradGuard no_grad;
  at::Generator noise = at::make_generator<at::CPUGeneratorImpl>(seed_iter);
  prepare_policy_noise(actor);
  episode_return_.assign(static_cast<size_t>(envs_), 0.0);
  episode_length_.assign(static_cast<size_t>(envs_), 0);
  tallies_.assign(static_cast<size_t>(envs_), env::AgentStepTally{});
  stats_.assign(static_cast<size_t>(envs_), EnvRolloutStats{});
  venv_->reset(seed_iter + static_cast<std::uint64_t>(first_env_), obs_d_.data());
  for (int t = 0; t < steps_per_env_; ++t) {
    choose_actions(t, actor, critic, noise, buffer);
    step_environments(t, critic, buffer);
  }
  finish(critic, buffer);
  return stats_;
}

void RolloutCollector::prepare_policy_noise(const Actor& actor) {
  const size_t d = 2 * static_cast<size_t>(n_), per_head = d / static_cast<size_t>(heads_);
  const torch::Tensor log_std = actor.log_std().contiguous();
  const float* ls = log_std.data_ptr<float>();
  std_.resize(d);
  inv_std_.resize(d);
  log_norm_.assign(static_cast<size_t>(heads_), 0.0);
  // As the closed-form update scores the actions (ppo_gradient.cc), so its first ratios are 1.
  for (size_t j = 0; j < d; ++j) {
    std_[j] = std::exp(ls[j]);
    inv_std_[j] = std::exp(-ls[j]);
    log_norm_[j / per_head] += ls[j];
  }
  for (double& v : log_norm_) v += static_cast<double>(per_head) * 0.5 * std::log(2 * M_PI);
  mean_row_.resize(d);
  obs_row_.resize(d);
}

void RolloutCollector::choose_actions(int t, const Actor& actor, const Critic& critic,
                                      at::Generator& noise, RolloutBuffer* buffer) {
  const torch::Tensor obs = buffer->obs[t];
  obs.copy_(obs_view_);
  noise_.normal_(0, 1, noise);
  const int64_t d = 2 * int64_t{n_}, per_head = d / heads_;
  const float* o = obs.data_ptr<float>();
  const float* z = share_noise_.data_ptr<float>();
  float* actions = buffer->actions[t].data_ptr<float>();
  float* logprobs = buffer->logprobs[t].data_ptr<float>();
  float* values = buffer->values[t].data_ptr<float>();
  for (int64_t k = 0; k < envs_; ++k) {
    actor.forward_rows(o + k * d, d, 1, mean_row_.data(), &scratch_);
    float* a = actions + k * d;
    for (int64_t h = 0; h < heads_; ++h) {
      double sumsq = 0;
      for (int64_t j = h * per_head; j < (h + 1) * per_head; ++j) {
        // The unclipped sample is stored and scored; the environment clips it to [-1, 1].
        a[j] = mean_row_[j] + z[k * d + j] * std_[j];
        const float zj = (a[j] - mean_row_[j]) * inv_std_[j];
        sumsq += static_cast<double>(zj) * zj;
      }
      logprobs[k * heads_ + h] = static_cast<float>(-0.5 * sumsq - log_norm_[h]);
    }
    critic.forward_rows(o + k * d, d, 1, values + k * heads_, &scratch_);
  }
  act_view_.copy_(buffer->actions[t]);
}

void RolloutCollector::step_environments(int t, const Critic& critic, RolloutBuffer* buffer) {
  const bool local = heads_ > 1;
  env::StepExtras extras;
  extras.agent_rewards = local ? agent_rew_d_.data() : nullptr;
  extras.agent_voltage_terms = coupling_.empty() ? nullptr : agent_v_d_.data();
  extras.tallies = tallies_.data();  // the states the actions produced, before an autoreset
  extras.final_observations = bootstrap_truncated_ ? final_obs_d_.data() : nullptr;
  venv_->step(act_d_.data(), obs_d_.data(), rew_d_.data(), done_b_.get(), failed_b_.get(), extras);
  if (!coupling_.empty()) {
    add_neighbour_terms(coupling_, n_, envs_, neighbor_weight_, agent_v_d_.data(),
                        agent_rew_d_.data());
  }
  auto rewards = buffer->rewards.accessor<float, 3>();
  auto dones = buffer->dones.accessor<float, 2>();
  for (int k = 0; k < envs_; ++k) {
    const size_t kk = static_cast<size_t>(k);
    if (local) {
      for (int i = 0; i < n_; ++i) {
        rewards[t][k][i] = static_cast<float>(agent_rew_d_[kk * static_cast<size_t>(n_) + i]);
      }
    } else {
      rewards[t][k][0] = static_cast<float>(rew_d_[kk]);
    }
    dones[t][k] = done_b_[kk] ? 1.0f : 0.0f;
    if (bootstrap_truncated_ && done_b_[kk] && !failed_b_[kk]) {
      bootstrap_truncated(t, k, critic, buffer);
    }
    EnvRolloutStats& stats = stats_[kk];
    stats.failures += failed_b_[kk] ? 1 : 0;
    episode_return_[kk] += rew_d_[kk];
    ++episode_length_[kk];
    if (done_b_[kk]) {
      stats.completed_return_sum += episode_return_[kk];
      ++stats.completed;
      episode_return_[kk] = 0;
      episode_length_[kk] = 0;
    }
  }
}

void RolloutCollector::bootstrap_truncated(int t, int64_t k, const Critic& critic,
                                           RolloutBuffer* buffer) {
  const size_t d = 2 * static_cast<size_t>(n_);
  const auto row = final_obs_d_.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(k) * d);
  std::copy(row, row + static_cast<std::ptrdiff_t>(d), obs_row_.begin());
  critic.forward_rows(obs_row_.data(), static_cast<int64_t>(d), 1, final_values_.data(), &scratch_);
  auto rewards = buffer->rewards.accessor<float, 3>();
  for (int h = 0; h < heads_; ++h) {
    rewards[t][k][h] += static_cast<float>(gamma_ * final_values_[static_cast<size_t>(h)]);
  }
}

void RolloutCollector::finish(const Critic& critic, RolloutBuffer* buffer) {
  // Bootstrap of the episodes the iteration's end cuts (row by row, as choose_actions).
  const size_t d = 2 * static_cast<size_t>(n_);
  float* next_value = buffer->next_value.data_ptr<float>();
  for (size_t k = 0; k < static_cast<size_t>(envs_); ++k) {
    std::copy(obs_d_.begin() + static_cast<std::ptrdiff_t>(k * d),
              obs_d_.begin() + static_cast<std::ptrdiff_t>((k + 1) * d), obs_row_.begin());
    critic.forward_rows(obs_row_.data(), static_cast<int64_t>(d), 1, next_value + k * heads_,
                        &scratch_);
  }
  for (size_t k = 0; k < stats_.size(); ++k) {
    stats_[k].state = tallies_[k];
    stats_[k].cut_return = episode_return_[k];
    stats_[k].cut_length = episode_length_[k];
  }
}

}  // namespace gridrl::rl
