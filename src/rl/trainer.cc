#include "rl/trainer.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/log.h"
#include "control/baselines.h"
#include "control/stability.h"
#include "rl/deadband_actor.h"
#include "rl/rollout_gather.h"

namespace gridrl::rl {
namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// The options are checked before anything is built from them.
const TrainSettings& checked(const TrainSettings& settings) {
  std::string why;
  if (!settings.ppo.IsValid(&why)) throw Error("PPO options: " + why);
  if (settings.ppo.gain_budget > 0 && settings.policy != PolicyKind::kDeadband) {
    throw Error("--gain-budget caps the dead-band actor's gains: it needs --policy deadband");
  }
  if (settings.ppo.gain_caps == GainCapShape::kPerAgent &&
      settings.policy != PolicyKind::kDeadband) {
    throw Error(
        "--gain-caps per-agent weights the dead-band actor's gain caps: it needs --policy "
        "deadband");
  }
  return settings;
}

}  // namespace

Trainer::Trainer(const TrainSettings& settings,
                 const std::shared_ptr<const env::Instance>& instance, int num_threads,
                 const Communicator& comm)
    : settings_(checked(settings)),
      comm_(comm),
      collector_(std::make_unique<RolloutCollector>(settings_, instance, num_threads,
                                                    env_share(comm, settings_.ppo.num_envs))),
      n_(collector_->num_agents()),
      heads_(collector_->heads()) {
  for (const env::Agent& a : collector_->agents()) load_names_.push_back(a.load_name);
  // The policy remembers its agents by name, whatever spec selected them.
  settings_.problem.config.agents = env::AgentChoice::loads(load_names_);

  torch::manual_seed(settings_.seed);
  const env::EnvConfig& c = settings_.problem.config;
  const DeadbandInit deadband = deadband_init_for(c.dq_max_frac, c.delta);
  actor_ = make_actor(settings_.policy, n_, settings_.ppo.init_log_std, &deadband);
  if (settings_.policy == PolicyKind::kDeadband && settings_.ppo.gain_budget > 0) {
    cap_gains(static_cast<DeadbandActor*>(actor_.get()));
  }
  critic_ = std::make_unique<Critic>(n_, heads_);
  update_ = std::make_unique<PpoUpdate>(settings_.ppo, actor_.get(), critic_.get(), comm_);
  const int steps = collector_->steps_per_env();
  buffer_ = std::make_unique<RolloutBuffer>(steps, settings_.ppo.num_envs, n_, heads_);
  if (comm_.size() > 1) {
    part_buffer_ = std::make_unique<RolloutBuffer>(steps, collector_->num_envs(), n_, heads_);
  }
}

// The caps come from the sensitivities voltvar-stable designs at (control::design_sensitivities
// on the first training environment; every collection resets it afterwards): the same in every
// process and on resume.
void Trainer::cap_gains(DeadbandActor* actor) {
  const env::VoltageSensitivities x = control::design_sensitivities(&collector_->design_env());
  const env::EnvConfig& c = settings_.problem.config;
  const DeadbandInit init = deadband_init_for(c.dq_max_frac, c.delta);
  const GainCaps caps = stable_gain_caps(x, init, settings_.ppo.gain_budget, c.dq_max_frac,
                                         c.dp_max_frac, c.q_only, settings_.ppo.gain_caps);
  const int lowered = actor->set_gain_caps(caps.q, caps.p);
  std::vector<double> q_over_rule;
  for (double q : caps.q) q_over_rule.push_back(q / init.q_gain);
  std::sort(q_over_rule.begin(), q_over_rule.end());
  char line[240];
  if (q_over_rule.empty() || q_over_rule.front() == q_over_rule.back()) {
    std::snprintf(line, sizeof line,
                  "gains capped at %.3g of the stability edge: %.3g x the rule's; %d of %d "
                  "agents start below the rule's gains",
                  settings_.ppo.gain_budget, caps.scale, lowered, n_);
  } else {
    std::snprintf(line, sizeof line,
                  "gains capped at %.3g of the stability edge, per agent: Q %.3g to %.3g x the "
                  "rule's (median %.3g); %d of %d agents start below the rule's gains",
                  settings_.ppo.gain_budget, q_over_rule.front(), q_over_rule.back(),
                  q_over_rule[q_over_rule.size() / 2], lowered, n_);
  }
  gain_cap_note_ = line;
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
  f.iteration = progress_.iteration;
  f.env_steps = progress_.env_steps;
  return f;
}

void Trainer::collect_rollout(std::uint64_t seed_iter) {
  RolloutBuffer* part = part_buffer_ ? part_buffer_.get() : buffer_.get();
  std::vector<EnvRolloutStats> stats = collector_->collect(seed_iter, *actor_, *critic_, part);
  if (part_buffer_) {
    gather_rollout(comm_, *part, buffer_.get());
    stats = gather_stats(comm_, stats);
  }
  last_rollout_ = summarize(stats, settings_.problem.config.episode_steps);
}

UpdateStats Trainer::update(std::uint64_t seed_iter) {
  const UpdateStats stats = update_->run(buffer_.get(), seed_iter);
  check_networks_agree(comm_, *actor_, *critic_);
  return stats;
}

IterationMetrics Trainer::run_iteration() {
  const int i = progress_.iteration + 1;
  const std::uint64_t seed_iter = iteration_seed(i);
  const Clock::time_point t0 = Clock::now();
  collect_rollout(seed_iter);
  const Clock::time_point t1 = Clock::now();
  const UpdateStats u = update(seed_iter);
  const Clock::time_point t2 = Clock::now();

  IterationTiming timing;
  timing.samples = static_cast<long long>(collector_->steps_per_env()) * settings_.ppo.num_envs;
  progress_.iteration = i;
  progress_.env_steps += timing.samples;
  progress_.wall_s += seconds(t0, t2);
  timing.iteration = i;
  timing.env_steps = progress_.env_steps;
  timing.rollout_s = seconds(t0, t1);
  timing.update_s = seconds(t1, t2);
  timing.wall_s = progress_.wall_s;
  const IterationMetrics m = iteration_metrics(timing, last_rollout_, u);
  history_.push_back(m);
  progress_.metrics_rows += metrics_csv_row(m);
  return m;
}

std::string Trainer::metrics_csv() const {
  return std::string(kMetricsHeader) + "\n" + progress_.metrics_rows;
}

CheckpointIdentity Trainer::checkpoint_identity() const {
  return {settings_.policy, n_, settings_.seed};
}

LearnerState Trainer::learner() const {
  return {&actor_->block(), &critic_->block(), &update_->actor_adam(), &update_->critic_adam()};
}

void Trainer::save_checkpoint(const std::string& path) const {
  write_checkpoint(path, checkpoint_identity(), progress_, learner());
}

void Trainer::load_checkpoint(const std::string& path) {
  progress_ = read_checkpoint(path, checkpoint_identity(), learner());
}

void Trainer::write_settings(const std::string& out_dir) const {
  write_file_atomic(out_dir + "/policy.json", to_json(settings_, facts()).dump(2) + "\n");
}

void Trainer::write_outputs(const std::string& out_dir) const {
  // The checkpoint first: it is the authority on resume (it carries the metrics rows too).
  save_checkpoint(out_dir + "/checkpoint.pt");
  write_settings(out_dir);
  write_file_atomic(out_dir + "/metrics.csv", metrics_csv());
}

void Trainer::train(int iterations, const std::string& out_dir, bool quiet,
                    const std::function<void(int)>& saved) {
  const bool writer = comm_.rank() == 0;  // one process writes the run's files and progress
  if (writer) std::filesystem::create_directories(out_dir);
  if (progress_.iteration >= iterations) {
    log::warn("already trained " + std::to_string(progress_.iteration) + " iterations (asked for " +
              std::to_string(iterations) + "); nothing to do");
    if (writer) write_outputs(out_dir);
    return;
  }
  // The settings before the first checkpoint: a run stopped at any moment leaves a directory
  // --resume can continue (it reads policy.json's settings; without checkpoint.pt it starts
  // at iteration 0).
  if (writer) write_settings(out_dir);
  if (writer && saved) saved(progress_.iteration);
  const int first = progress_.iteration;
  const Clock::time_point start = Clock::now();
  while (progress_.iteration < iterations) {
    const IterationMetrics m = run_iteration();
    if (writer) write_outputs(out_dir);
    if (writer && saved) saved(progress_.iteration);
    if (quiet || !writer) continue;
    print_progress(m, iterations, seconds(start, Clock::now()) / (progress_.iteration - first));
  }
}

}  // namespace gridrl::rl
