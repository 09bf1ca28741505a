#include "rl/trainer.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/log.h"
#include "rl/deadband_actor.h"
#include "rl/ppo.h"

namespace gridrl::rl {

const char* const kMetricsHeader =
    "iteration,env_steps,mean_episode_reward,episodes_completed,violation_fraction,"
    "mean_p_over_penv,mean_q_over_s,powerflow_failures,policy_loss,value_loss,entropy,"
    "approx_kl,clip_fraction,steps_per_s,wall_s";

namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kCheckpointFormat = "gridrl-checkpoint-1";
// Mixed into the iteration seed so the shuffling stream differs from the action noise's.
constexpr std::uint64_t kShuffleSalt = 0x9E3779B97F4A7C15ULL;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

at::Generator generator(std::uint64_t seed) {
  return at::make_generator<at::CPUGeneratorImpl>(seed);
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& s : names) out += (out.empty() ? "" : ",") + s;
  return out;
}

std::string format_row(const IterationMetrics& m) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%d,%lld,%.10g,%d,%.10g,%.10g,%.10g,%lld,%.10g,%.10g,%.10g,%.10g,%.10g,%.6g,%.6g\n",
                m.iteration, m.env_steps, m.mean_episode_reward, m.episodes_completed,
                m.violation_fraction, m.mean_p_over_penv, m.mean_q_over_s, m.powerflow_failures,
                m.policy_loss, m.value_loss, m.entropy, m.approx_kl, m.clip_fraction, m.steps_per_s,
                m.wall_s);
  return buf;
}

// The first line of a c10::Error (the rest is a C++ stack trace).
std::string first_line(const char* what) {
  std::string s(what);
  const size_t nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

}  // namespace

Trainer::Trainer(const TrainSettings& settings, std::shared_ptr<const data::LoadData> data,
                 const env::FeederSpec& feeder, int num_threads)
    : settings_(settings), data_(std::move(data)), feeder_(feeder), num_threads_(num_threads) {
  std::string why;
  if (!settings_.ppo.IsValid(&why)) throw Error("PPO options: " + why);
  envs_ = settings_.ppo.num_envs;
  steps_per_env_ = settings_.ppo.steps_per_update / envs_;
  venv_ = std::make_unique<env::VectorEnv>(feeder_, data_, settings_.problem.config, envs_,
                                           num_threads_);
  n_ = venv_->num_agents();
  for (const env::Agent& a : venv_->env(0).agents()) load_names_.push_back(a.load_name);
  // The policy remembers its agents by name, whatever spec selected them.
  settings_.problem.config.agents = join(load_names_);

  torch::manual_seed(settings_.seed);
  const env::EnvConfig& c = settings_.problem.config;
  const DeadbandInit deadband = deadband_init_for(c.dq_max_frac, c.delta);
  actor_ = make_actor(settings_.policy, n_, settings_.ppo.init_log_std, &deadband);
  heads_ = settings_.ppo.reward == RewardMode::kLocal ? n_ : 1;
  critic_ = std::make_unique<Critic>(n_, heads_);
  actor_adam_ =
      std::make_unique<FlatAdam>(&actor_->block(), settings_.ppo.actor_lr, settings_.ppo.adam_eps);
  critic_adam_ = std::make_unique<FlatAdam>(&critic_->block(), settings_.ppo.critic_lr,
                                            settings_.ppo.adam_eps);
  gradient_ = std::make_unique<PpoGradient>(n_, heads_);

  const int64_t t = steps_per_env_, k = envs_, d = 2 * n_, h = heads_;
  obs_ = torch::zeros({t, k, d});
  actions_ = torch::zeros({t, k, d});
  logprobs_ = torch::zeros({t, k, h});
  values_ = torch::zeros({t, k, h});
  rewards_ = torch::zeros({t, k, h});
  dones_ = torch::zeros({t, k});
  next_value_ = torch::zeros({k, h});
  noise_ = torch::zeros({k, d});
  rows_ = torch::zeros({t * k, RowLayout(n_, heads_).width});
  obs_d_.assign(static_cast<size_t>(k * d), 0.0);
  act_d_.assign(static_cast<size_t>(k * d), 0.0);
  rew_d_.assign(static_cast<size_t>(k), 0.0);
  agent_rew_d_.assign(static_cast<size_t>(k * n_), 0.0);
  if (settings_.ppo.neighbor_weight > 0) {
    agent_v_d_.assign(static_cast<size_t>(k * n_), 0.0);
    // The coupling of one reset state (the sensitivity varies little with the operating
    // point); the first rollout's reset leaves nothing of this one (PvEnv::reset).
    env::PvEnv& e = venv_->env(0);
    e.reset(settings_.seed);
    coupling_ = neighbour_coupling(e.voltage_sensitivity(), n_);
  }
  done_b_.reset(new bool[static_cast<size_t>(k)]);
  failed_b_.reset(new bool[static_cast<size_t>(k)]);
}

std::uint64_t Trainer::iteration_seed(int iteration) const {
  return settings_.seed * 1000003ULL + static_cast<std::uint64_t>(iteration) * 7919ULL;
}

PolicyFacts Trainer::facts() const {
  PolicyFacts f;
  f.load_names = load_names_;
  f.architecture = actor_->architecture() + "; critic " + std::to_string(2 * n_) + "-64-64-" +
                   std::to_string(heads_) + " tanh";
  f.actor_parameters = actor_->num_parameters();
  f.critic_parameters = critic_->num_parameters();
  f.iteration = iteration_;
  f.env_steps = env_steps_;
  return f;
}

// The state each action is chosen in: violations, P/p_env and Q/S over all agents.
void Trainer::record_state_metrics() {
  RolloutSummary& s = last_rollout_;
  for (int k = 0; k < envs_; ++k) {
    const env::PvEnv& e = venv_->env(k);
    for (int i = 0; i < n_; ++i) {
      s.violations += e.violates(i) ? 1 : 0;
      const double penv = e.p_env_kw(i);
      if (penv > 0) {
        s.p_over_penv_sum += e.p_kw(i) / penv;
        ++s.penv_steps;
      }
      s.q_over_s_sum += e.q_kvar(i) / e.s_kva(i);
    }
    s.agent_steps += n_;
  }
}

void Trainer::collect_rollout(std::uint64_t seed_iter) {
  torch::NoGradGuard no_grad;
  at::Generator noise_gen = generator(seed_iter);
  last_rollout_ = RolloutSummary{};
  const int64_t d = 2 * n_;
  const torch::Tensor obs_view = torch::from_blob(obs_d_.data(), {envs_, d}, torch::kFloat64);
  torch::Tensor act_view = torch::from_blob(act_d_.data(), {envs_, d}, torch::kFloat64);
  const torch::Tensor log_std = actor_->log_std();
  const torch::Tensor std = log_std.exp();
  auto rewards = rewards_.accessor<float, 3>();
  const bool local = heads_ > 1;
  auto dones = dones_.accessor<float, 2>();
  std::vector<double> ret(static_cast<size_t>(envs_), 0.0);
  std::vector<int> len(static_cast<size_t>(envs_), 0);

  venv_->reset(seed_iter, obs_d_.data());
  for (int t = 0; t < steps_per_env_; ++t) {
    const torch::Tensor obs = obs_[t];
    obs.copy_(obs_view);
    const torch::Tensor mean = actor_->mean(obs);
    noise_.normal_(0, 1, noise_gen);
    // The unclipped sample is stored and scored; the environment clips it to [-1, 1].
    torch::Tensor action = actions_[t];
    torch::addcmul_out(action, mean, noise_, std);
    logprobs_[t].copy_(gaussian_log_prob_per_head(action, mean, log_std, heads_));
    values_[t].copy_(critic_->values(obs));
    act_view.copy_(action);
    record_state_metrics();
    venv_->step(act_d_.data(), obs_d_.data(), rew_d_.data(), done_b_.get(), failed_b_.get(),
                local ? agent_rew_d_.data() : nullptr,
                coupling_.empty() ? nullptr : agent_v_d_.data());
    if (!coupling_.empty()) add_neighbour_terms();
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
      last_rollout_.failures += failed_b_[kk] ? 1 : 0;
      ret[kk] += rew_d_[kk];
      ++len[kk];
      if (done_b_[kk]) {
        last_rollout_.reward_sum += ret[kk];
        ++last_rollout_.completed;
        ret[kk] = 0;
        len[kk] = 0;
      }
    }
  }
  // Bootstrap of the episodes the iteration's end cuts.
  next_value_.copy_(critic_->values(obs_view.to(torch::kFloat32)));
  const double episode_steps = settings_.problem.config.episode_steps;
  for (size_t k = 0; k < ret.size(); ++k) {
    if (len[k] == 0) continue;
    last_rollout_.partial_scaled_sum += ret[k] * episode_steps / len[k];
    ++last_rollout_.partial;
  }
}

void Trainer::add_neighbour_terms() {
  const size_t n = static_cast<size_t>(n_);
  const double w = settings_.ppo.neighbor_weight;
  for (size_t k = 0; k < static_cast<size_t>(envs_); ++k) {
    const double* rv = agent_v_d_.data() + k * n;
    double* r = agent_rew_d_.data() + k * n;
    for (size_t i = 0; i < n; ++i) {
      const double* c = coupling_.data() + i * n;
      double sum = 0;
      for (size_t j = 0; j < n; ++j) sum += c[j] * rv[j];
      r[i] += w * sum;
    }
  }
}

std::vector<double> neighbour_coupling(const std::vector<double>& m, int n) {
  const size_t nn = static_cast<size_t>(n);
  if (m.size() != nn * nn) throw Error("neighbour_coupling: the matrix is not n x n");
  std::vector<double> w(nn * nn, 0.0);
  for (size_t i = 0; i < nn; ++i) {
    const double own = m[i * nn + i];
    if (!(own > 0)) continue;  // an agent whose Q does not move its own voltage: no neighbours
    double sum = 0;
    for (size_t j = 0; j < nn; ++j) {
      if (j == i) continue;
      w[i * nn + j] = std::max(0.0, m[i * nn + j] / own);
      sum += w[i * nn + j];
    }
    if (sum > 0) {
      for (size_t j = 0; j < nn; ++j) w[i * nn + j] /= sum;
    }
  }
  return w;
}

namespace {
// `batch` rows of the update buffer starting at `rows`, as a tensor sharing their storage.
torch::Tensor rows_view(const float* rows, int64_t batch, int64_t width) {
  return torch::from_blob(const_cast<float*>(rows), {batch, width}, torch::kFloat32);
}
}  // namespace

UpdateStats Trainer::minibatch_step(const float* rows, int64_t batch) {
  const PpoOptions& o = settings_.ppo;
  const MinibatchLosses l =
      o.autograd_update
          ? ppo_gradient_autograd(rows_view(rows, batch, RowLayout(n_, heads_).width), *actor_,
                                  *critic_, o)
          : gradient_->compute(rows, batch, *actor_, *critic_, o);
  clip_grad_norm({&actor_->block(), &critic_->block()}, o.max_grad_norm);
  actor_adam_->step();
  critic_adam_->step();
  UpdateStats s;
  s.policy_loss = l.policy_loss;
  s.value_loss = l.value_loss;
  s.approx_kl = l.approx_kl;
  s.clip_fraction = l.clip_fraction;
  return s;
}

UpdateStats Trainer::update(std::uint64_t seed_iter) {
  const PpoOptions& o = settings_.ppo;
  const int64_t d = 2 * n_, h = heads_, samples = static_cast<int64_t>(steps_per_env_) * envs_;
  const RowLayout at(n_, heads_);
  {
    torch::NoGradGuard no_grad;
    // Per head: with per-agent rewards every agent has its own returns and advantages.
    const Gae gae =
        compute_gae(rewards_, values_, dones_.unsqueeze(2), next_value_, o.gamma, o.gae_lambda);
    rows_.narrow(1, at.obs, d).copy_(obs_.view({samples, d}));
    rows_.narrow(1, at.action, d).copy_(actions_.view({samples, d}));
    rows_.narrow(1, at.logprob, h).copy_(logprobs_.view({samples, h}));
    rows_.narrow(1, at.adv, h).copy_(gae.advantages.view({samples, h}));
    rows_.narrow(1, at.ret, h).copy_(gae.returns.view({samples, h}));
    rows_.narrow(1, at.value, h).copy_(values_.view({samples, h}));
  }
  at::Generator shuffle_gen = generator(seed_iter ^ kShuffleSalt);
  const int64_t width = at.width;
  UpdateStats sum;
  int count = 0;
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    torch::Tensor shuffled;
    {
      torch::NoGradGuard no_grad;
      // One gather per epoch; minibatches are then contiguous row ranges.
      const torch::Tensor perm =
          torch::randperm(samples, shuffle_gen, torch::TensorOptions().dtype(torch::kLong));
      shuffled = rows_.index_select(0, perm);
    }
    for (int64_t start = 0; start < samples; start += o.minibatch_size) {
      const int64_t size = std::min<int64_t>(o.minibatch_size, samples - start);
      if (size < 2 && o.norm_adv) continue;  // a 1-sample minibatch has no advantage spread
      const UpdateStats s = minibatch_step(shuffled.data_ptr<float>() + start * width, size);
      sum.policy_loss += s.policy_loss;
      sum.value_loss += s.value_loss;
      sum.approx_kl += s.approx_kl;
      sum.clip_fraction += s.clip_fraction;
      ++count;
    }
  }
  if (count > 0) {
    sum.policy_loss /= count;
    sum.value_loss /= count;
    sum.approx_kl /= count;
    sum.clip_fraction /= count;
  }
  torch::NoGradGuard no_grad;
  sum.entropy = gaussian_entropy(actor_->log_std()).item<double>();
  return sum;
}

IterationMetrics Trainer::run_iteration() {
  const int i = iteration_ + 1;
  const std::uint64_t seed_iter = iteration_seed(i);
  const Clock::time_point t0 = Clock::now();
  collect_rollout(seed_iter);
  const Clock::time_point t1 = Clock::now();
  const UpdateStats u = update(seed_iter);
  const Clock::time_point t2 = Clock::now();

  const RolloutSummary& r = last_rollout_;
  const long long samples = static_cast<long long>(steps_per_env_) * envs_;
  iteration_ = i;
  env_steps_ += samples;
  wall_s_ += seconds(t0, t2);
  IterationMetrics m;
  m.iteration = i;
  m.env_steps = env_steps_;
  m.episodes_completed = r.completed;
  m.mean_episode_reward = r.completed > 0 ? r.reward_sum / r.completed
                                          : (r.partial > 0 ? r.partial_scaled_sum / r.partial : 0);
  m.violation_fraction = r.agent_steps > 0 ? static_cast<double>(r.violations) / r.agent_steps : 0;
  m.mean_p_over_penv = r.penv_steps > 0 ? r.p_over_penv_sum / r.penv_steps : 1.0;
  m.mean_q_over_s = r.agent_steps > 0 ? r.q_over_s_sum / r.agent_steps : 0;
  m.powerflow_failures = r.failures;
  m.policy_loss = u.policy_loss;
  m.value_loss = u.value_loss;
  m.entropy = u.entropy;
  m.approx_kl = u.approx_kl;
  m.clip_fraction = u.clip_fraction;
  m.rollout_s = seconds(t0, t1);
  m.update_s = seconds(t1, t2);
  m.steps_per_s = samples / seconds(t0, t2);
  m.wall_s = wall_s_;
  history_.push_back(m);
  metrics_rows_ += format_row(m);
  return m;
}

std::string Trainer::metrics_csv() const {
  return std::string(kMetricsHeader) + "\n" + metrics_rows_;
}

void Trainer::save_checkpoint(const std::string& path) const {
  torch::serialize::OutputArchive a;
  a.write("format", c10::IValue(std::string(kCheckpointFormat)));
  a.write("policy", c10::IValue(std::string(policy_kind_name(settings_.policy))));
  a.write("agents", c10::IValue(static_cast<int64_t>(n_)));
  a.write("seed", c10::IValue(static_cast<int64_t>(settings_.seed)));
  a.write("iteration", c10::IValue(static_cast<int64_t>(iteration_)));
  a.write("env_steps", c10::IValue(static_cast<int64_t>(env_steps_)));
  a.write("wall_s", c10::IValue(wall_s_));
  a.write("metrics", c10::IValue(metrics_rows_));
  a.write("actor", actor_->block().flat());
  a.write("critic", critic_->block().flat());
  a.write("actor_exp_avg", actor_adam_->exp_avg());
  a.write("actor_exp_avg_sq", actor_adam_->exp_avg_sq());
  a.write("actor_adam_step", c10::IValue(actor_adam_->steps()));
  a.write("critic_exp_avg", critic_adam_->exp_avg());
  a.write("critic_exp_avg_sq", critic_adam_->exp_avg_sq());
  a.write("critic_adam_step", c10::IValue(critic_adam_->steps()));
  std::ostringstream out;
  a.save_to(out);
  write_file_atomic(path, out.str());
}

namespace {

torch::Tensor read_tensor(torch::serialize::InputArchive& a, const std::string& key, int64_t numel,
                          const std::string& path) {
  torch::Tensor t;
  a.read(key, t);
  if (t.numel() != numel || t.scalar_type() != torch::kFloat32) {
    throw Error(path + ": checkpoint tensor '" + key + "' has " + std::to_string(t.numel()) +
                " values, this policy needs " + std::to_string(numel) +
                " (made for another policy or agent set?)");
  }
  return t;
}

}  // namespace

void Trainer::load_checkpoint(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error(path + ": no checkpoint to resume from");
  try {
    torch::serialize::InputArchive a;
    a.load_from(path);
    c10::IValue v;
    a.read("format", v);
    if (!v.isString() || v.toStringRef() != kCheckpointFormat) {
      throw Error(path + ": not a gridrl checkpoint (format)");
    }
    c10::IValue policy, agents;
    a.read("policy", policy);
    a.read("agents", agents);
    if (policy.toStringRef() != policy_kind_name(settings_.policy) || agents.toInt() != n_) {
      throw Error(path + ": checkpoint is of a " + policy.toStringRef() + " policy with " +
                  std::to_string(agents.toInt()) + " agents; the settings ask for a " +
                  policy_kind_name(settings_.policy) + " policy with " + std::to_string(n_));
    }
    const int64_t na = actor_->block().numel(), nc = critic_->block().numel();
    actor_->block().load(read_tensor(a, "actor", na, path));
    critic_->block().load(read_tensor(a, "critic", nc, path));
    a.read("actor_adam_step", v);
    actor_adam_->set_state(read_tensor(a, "actor_exp_avg", na, path),
                           read_tensor(a, "actor_exp_avg_sq", na, path), v.toInt());
    a.read("critic_adam_step", v);
    critic_adam_->set_state(read_tensor(a, "critic_exp_avg", nc, path),
                            read_tensor(a, "critic_exp_avg_sq", nc, path), v.toInt());
    a.read("iteration", v);
    iteration_ = static_cast<int>(v.toInt());
    a.read("env_steps", v);
    env_steps_ = v.toInt();
    a.read("wall_s", v);
    wall_s_ = v.toDouble();
    a.read("metrics", v);
    metrics_rows_ = v.toStringRef();
  } catch (const c10::Error& e) {
    throw Error(path + ": not a readable gridrl checkpoint (" + first_line(e.what()) + ")");
  }
}

void Trainer::write_outputs(const std::string& out_dir) const {
  // The checkpoint first: it is the authority on resume (it carries the metrics rows too).
  save_checkpoint(out_dir + "/checkpoint.pt");
  write_file_atomic(out_dir + "/policy.json", to_json(settings_, facts()).dump(2) + "\n");
  write_file_atomic(out_dir + "/metrics.csv", metrics_csv());
}

void Trainer::train(int iterations, const std::string& out_dir, bool quiet) {
  std::filesystem::create_directories(out_dir);
  if (iteration_ >= iterations) {
    log::warn("already trained " + std::to_string(iteration_) + " iterations (asked for " +
              std::to_string(iterations) + "); nothing to do");
    write_outputs(out_dir);
    return;
  }
  const int first = iteration_;
  const Clock::time_point start = Clock::now();
  while (iteration_ < iterations) {
    const IterationMetrics m = run_iteration();
    write_outputs(out_dir);
    if (quiet) continue;
    const double per_iter = seconds(start, Clock::now()) / (iteration_ - first);
    std::fprintf(stderr,
                 "iter %d/%d  reward %8.3f%s  violations %5.2f%%  P/p_env %.3f  Q/S %+.3f  "
                 "%6.0f steps/s  %.2f s/iter  left %.0f s\n",
                 m.iteration, iterations, m.mean_episode_reward,
                 m.episodes_completed > 0 ? "" : "*", 100 * m.violation_fraction,
                 m.mean_p_over_penv, m.mean_q_over_s, m.steps_per_s, per_iter,
                 per_iter * (iterations - iteration_));
  }
}

}  // namespace gridrl::rl
