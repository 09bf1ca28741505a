#include "rl/rollout_collector.h"

#include <ATen/CPUGeneratorImpl.h>

#include "rl/neighbour_reward.h"
#include "rl/ppo.h"

namespace gridrl::rl {

RolloutCollector::RolloutCollector(const TrainSettings& settings,
                                   std::shared_ptr<const data::LoadData> data,
                                   const env::FeederSpec& feeder, int num_threads)
    : venv_(std::make_unique<env::VectorEnv>(feeder, std::move(data), settings.problem.config,
                                             settings.ppo.num_envs, num_threads)),
      n_(venv_->num_agents()),
      envs_(settings.ppo.num_envs),
      steps_per_env_(settings.ppo.steps_per_update / settings.ppo.num_envs),
      heads_(settings.ppo.reward == RewardMode::kLocal ? n_ : 1),
      episode_steps_(settings.problem.config.episode_steps),
      neighbor_weight_(settings.ppo.neighbor_weight) {
  const size_t k = static_cast<size_t>(envs_), d = 2 * static_cast<size_t>(n_);
  obs_d_.assign(k * d, 0.0);
  act_d_.assign(k * d, 0.0);
  rew_d_.assign(k, 0.0);
  agent_rew_d_.assign(k * static_cast<size_t>(n_), 0.0);
  done_b_.reset(new bool[k]);
  failed_b_.reset(new bool[k]);
  obs_view_ = torch::from_blob(obs_d_.data(), {envs_, 2 * n_}, torch::kFloat64);
  act_view_ = torch::from_blob(act_d_.data(), {envs_, 2 * n_}, torch::kFloat64);
  noise_ = torch::zeros({envs_, 2 * n_});
  if (neighbor_weight_ > 0) {
    agent_v_d_.assign(k * static_cast<size_t>(n_), 0.0);
    // The coupling of one reset state (the sensitivity varies little with the operating
    // point); the first collection's reset leaves nothing of this one (PvEnv::reset).
    env::PvEnv& e = venv_->env(0);
    e.reset(settings.seed);
    coupling_ = neighbour_coupling(e.voltage_sensitivity(), n_);
  }
}

RolloutSummary RolloutCollector::collect(std::uint64_t seed_iter, const Actor& actor,
                                         const Critic& critic, RolloutBuffer* buffer) {
  torch::NoGradGuard no_grad;
  at::Generator noise = at::make_generator<at::CPUGeneratorImpl>(seed_iter);
  const torch::Tensor std = actor.log_std().exp();
  RolloutSummary summary;
  episode_return_.assign(static_cast<size_t>(envs_), 0.0);
  episode_length_.assign(static_cast<size_t>(envs_), 0);
  tallies_.assign(static_cast<size_t>(envs_), env::AgentStepTally{});
  venv_->reset(seed_iter, obs_d_.data());
  for (int t = 0; t < steps_per_env_; ++t) {
    choose_actions(t, actor, critic, std, noise, buffer);
    step_environments(t, buffer, &summary);
  }
  finish(critic, buffer, &summary);
  return summary;
}

void RolloutCollector::choose_actions(int t, const Actor& actor, const Critic& critic,
                                      const torch::Tensor& std, at::Generator& noise,
                                      RolloutBuffer* buffer) {
  const torch::Tensor obs = buffer->obs[t];
  obs.copy_(obs_view_);
  const torch::Tensor mean = actor.mean(obs);
  noise_.normal_(0, 1, noise);
  // The unclipped sample is stored and scored; the environment clips it to [-1, 1].
  torch::Tensor action = buffer->actions[t];
  torch::addcmul_out(action, mean, noise_, std);
  buffer->logprobs[t].copy_(gaussian_log_prob_per_head(action, mean, actor.log_std(), heads_));
  buffer->values[t].copy_(critic.values(obs));
  act_view_.copy_(action);
}

void RolloutCollector::step_environments(int t, RolloutBuffer* buffer, RolloutSummary* summary) {
  const bool local = heads_ > 1;
  env::StepExtras extras;
  extras.agent_rewards = local ? agent_rew_d_.data() : nullptr;
  extras.agent_voltage_terms = coupling_.empty() ? nullptr : agent_v_d_.data();
  extras.tallies = tallies_.data();  // the states the actions produced, before an autoreset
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
    summary->failures += failed_b_[kk] ? 1 : 0;
    episode_return_[kk] += rew_d_[kk];
    ++episode_length_[kk];
    if (done_b_[kk]) {
      summary->reward_sum += episode_return_[kk];
      ++summary->completed;
      episode_return_[kk] = 0;
      episode_length_[kk] = 0;
    }
  }
}

void RolloutCollector::finish(const Critic& critic, RolloutBuffer* buffer,
                              RolloutSummary* summary) {
  for (const env::AgentStepTally& t : tallies_) summary->state.merge(t);
  // Bootstrap of the episodes the iteration's end cuts.
  buffer->next_value.copy_(critic.values(obs_view_.to(torch::kFloat32)));
  for (size_t k = 0; k < episode_return_.size(); ++k) {
    if (episode_length_[k] == 0) continue;
    summary->partial_scaled_sum += episode_return_[k] * episode_steps_ / episode_length_[k];
    ++summary->partial;
  }
}

}  // namespace gridrl::rl
