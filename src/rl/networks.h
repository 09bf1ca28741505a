// The policy and value networks of the paper's §V, held in flat parameter blocks.
//
//   DecentralizedActor  n agents, each 2 -> 4 -> 4 -> 2 tanh on its own (s_P, s_V): the
//                       weights of all agents live in batched tensors ([n,4,2], [n,4,4],
//                       [n,2,4]) so a forward pass is one batched matmul per layer
//   CentralizedActor    2n -> 64 -> 64 -> 2n tanh (the paper's comparison)
//   DeadbandActor       n agents, 7 parameters each: monotone dead-band increments of the
//                       agent's own voltage (deadband_actor.h)
//   Critic              2n -> 64 -> 64 -> H tanh, one for all agents: H = 1 (global reward)
//                       or n (per-agent rewards)
//
// The actors output the mean of a Gaussian with a learned, state-independent log-std [2n].
// Every network keeps its parameters as views into one contiguous tensor, and their
// gradients as views into another: zeroing, clipping and Adam are then a handful of tensor
// ops per network instead of a handful per parameter tensor, which is what makes a
// minibatch of 16 cheap (docs/benchmarks.md).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rl/ppo_options.h"

namespace gridrl::rl {

// decentralized: the paper's per-agent 2-4-4-2 MLPs; centralized: the paper's comparison;
// deadband: the drift-free per-agent actor of deadband_actor.h.
enum class PolicyKind { kDecentralized, kCentralized, kDeadband };
PolicyKind parse_policy_kind(const std::string& text);  // throws Error
const char* policy_kind_name(PolicyKind kind);

// Parameters as views into one flat float tensor; grads as views into another.
class ParameterBlock {
 public:
  explicit ParameterBlock(const std::vector<std::vector<int64_t>>& shapes);
  ParameterBlock(const ParameterBlock&) = delete;
  ParameterBlock& operator=(const ParameterBlock&) = delete;

  const torch::Tensor& param(size_t i) const { return params_[i]; }
  size_t size() const { return params_.size(); }
  torch::Tensor& flat() { return flat_; }
  const torch::Tensor& flat() const { return flat_; }
  torch::Tensor& flat_grad() { return flat_grad_; }
  int64_t numel() const { return flat_.numel(); }
  void zero_grad() { flat_grad_.zero_(); }
  // Raw storage of parameter i and of its gradient (for the hand-written update).
  float* data(size_t i) { return flat_.data_ptr<float>() + offsets_[i]; }
  const float* data(size_t i) const { return flat_.data_ptr<float>() + offsets_[i]; }
  float* grad_data(size_t i) { return flat_grad_.data_ptr<float>() + offsets_[i]; }
  // Copies values in (shape checked by the caller).
  void load(const torch::Tensor& values);

 private:
  torch::Tensor flat_, flat_grad_;
  std::vector<torch::Tensor> params_;
  std::vector<int64_t> offsets_;
};

// What a network's closed-form forward pass keeps for its backward pass (activations) and
// the backward pass's work memory; grown on demand, so one per network is reused by every
// minibatch.
struct KernelScratch {
  std::vector<float> h1, h2, work;
  // The dead-band actor's exp(theta) and the theta they were computed from: a rollout's
  // thousands of one-row passes, and a minibatch's forward and backward, share them.
  std::vector<float> theta_seen, exp_theta;
};

// A Gaussian policy over the 2n incremental actions. Each kind implements the mean twice:
// through torch ops (rollouts, autograd) and in closed form on raw float rows (the PPO
// update's hand-written gradient, ppo_gradient.h); the tests hold the two to each other.
class Actor {
 public:
  virtual ~Actor() = default;
  virtual PolicyKind kind() const = 0;
  virtual std::string architecture() const = 0;
  // obs [B, 2n] -> mean [B, 2n].
  virtual torch::Tensor mean(const torch::Tensor& obs) const = 0;
  // The same without autograd: `batch` observation rows of 2n floats, `stride` floats apart,
  // -> mean [batch, 2n]. Keeps in `scratch` what backward_rows needs.
  virtual void forward_rows(const float* obs, int64_t stride, int64_t batch, float* mean,
                            KernelScratch* scratch) const = 0;
  // Accumulates the parameter gradients of sum(mean * dmean) (dmean [batch, 2n]) into
  // block()'s gradient, for the rows and the scratch of the last forward_rows. The log-std's
  // gradient is the caller's (it does not enter the mean).
  virtual void backward_rows(const float* obs, int64_t stride, int64_t batch, const float* dmean,
                             KernelScratch* scratch) = 0;
  // Called after every optimizer step: an actor whose parameters must stay in a set (the
  // dead-band actor's certified gains) projects them back onto it.
  virtual void project() {}
  // Learned log-std [2n] (the last parameter of the block).
  const torch::Tensor& log_std() const { return block_->param(block_->size() - 1); }
  // Weights and biases, excluding the log-std (the paper's counts: 672 / 8352 at n = 16).
  int64_t num_parameters() const { return block_->numel() - log_std().numel(); }
  int num_agents() const { return n_; }
  ParameterBlock& block() { return *block_; }
  const ParameterBlock& block() const { return *block_; }

 protected:
  Actor(int n, std::unique_ptr<ParameterBlock> block) : n_(n), block_(std::move(block)) {}
  int n_;
  std::unique_ptr<ParameterBlock> block_;
};

class DecentralizedActor : public Actor {
 public:
  static constexpr int kHidden = 4;
  DecentralizedActor(int n, double init_log_std);
  PolicyKind kind() const override { return PolicyKind::kDecentralized; }
  std::string architecture() const override;
  // One autograd node, hand-written backward (see networks.cc).
  torch::Tensor mean(const torch::Tensor& obs) const override;
  // The same with three baddbmm (autograd's own backward): the tests' reference.
  torch::Tensor mean_reference(const torch::Tensor& obs) const;
  void forward_rows(const float* obs, int64_t stride, int64_t batch, float* mean,
                    KernelScratch* scratch) const override;
  void backward_rows(const float* obs, int64_t stride, int64_t batch, const float* dmean,
                     KernelScratch* scratch) override;
};

class CentralizedActor : public Actor {
 public:
  static constexpr int kHidden = 64;
  CentralizedActor(int n, double init_log_std);
  PolicyKind kind() const override { return PolicyKind::kCentralized; }
  std::string architecture() const override;
  torch::Tensor mean(const torch::Tensor& obs) const override;
  void forward_rows(const float* obs, int64_t stride, int64_t batch, float* mean,
                    KernelScratch* scratch) const override;
  void backward_rows(const float* obs, int64_t stride, int64_t batch, const float* dmean,
                     KernelScratch* scratch) override;
};

// One value head for the global reward; with per-agent rewards one head per agent (head i
// estimates agent i's own return), all on the same 2n -> 64 -> 64 trunk.
class Critic {
 public:
  static constexpr int kHidden = 64;
  explicit Critic(int n, int heads = 1);
  // obs [B, 2n] -> V [B, heads].
  torch::Tensor values(const torch::Tensor& obs) const;
  // The same in closed form on `batch` rows `stride` floats apart -> values [batch, heads],
  // and the backward pass: accumulates the parameter gradients of sum(values * dvalues)
  // (as Actor::forward_rows and backward_rows).
  void forward_rows(const float* obs, int64_t stride, int64_t batch, float* values,
                    KernelScratch* scratch) const;
  void backward_rows(const float* obs, int64_t stride, int64_t batch, const float* dvalues,
                     KernelScratch* scratch);
  int heads() const { return heads_; }
  int64_t num_parameters() const { return block_->numel(); }
  ParameterBlock& block() { return *block_; }
  const ParameterBlock& block() const { return *block_; }

 private:
  int n_, heads_;
  std::unique_ptr<ParameterBlock> block_;
};

struct DeadbandInit;
// `deadband` (may be null: the defaults) sets the dead-band actor's initial curve.
std::unique_ptr<Actor> make_actor(PolicyKind kind, int n, double init_log_std,
                                  const DeadbandInit* deadband = nullptr);
// The initial log-std a policy kind trains from unless the user sets one: 0 (std 1, the
// paper's networks) or -2.5 (std 0.08) for the dead-band actor, which starts at a sensible
// rule: its exploration noise is integrated into the setpoints, and larger noise made the
// learned curve worse than the rule it started from (docs/learning.md).
double default_init_log_std(PolicyKind kind);
// train's --gain-budget when not given: 0.7 for the dead-band actor, 0 (no bound) otherwise.
// The dead-band actor's gains may reach this fraction of the stability edge (docs/stability.md):
// 0.7 measured best of 0.5, 0.7 and 0.9 (0.9 left the European LV case uncertified on its
// test episodes, whose operating points differ from the design state; 0.5 gave up reward on
// Iowa at k 6).
inline constexpr double kDefaultGainBudget = 0.7;
double default_gain_budget(PolicyKind kind);
// train's --gain-caps when not given: per-agent for the dead-band actor (measured better than
// uniform caps where the caps bind: faster first steps on the European LV case and IEEE
// 8500-Node, docs/learning.md), uniform otherwise (the paper's networks have no caps).
GainCapShape default_gain_caps(PolicyKind kind);
// train's --bootstrap-truncated when not given: true for the dead-band actor (measured better on
// every case and seed tried, docs/learning.md "Why this default"), false for the paper's
// networks, whose PPO treats an episode's last step as terminal.
bool default_bootstrap_truncated(PolicyKind kind);
// Which of the four policy-dependent settings above a user gave; the others take `kind`'s
// default in apply_policy_defaults (train's fresh runs and `bench train` alike).
struct GivenPolicySettings {
  bool init_log_std = false, gain_budget = false, gain_caps = false, bootstrap_truncated = false;
};
void apply_policy_defaults(PolicyKind kind, const GivenPolicySettings& given, PpoOptions* ppo);

// Adam (the same update as torch::optim::Adam, no weight decay) on a whole parameter block:
// six tensor ops per step however many parameter tensors the block holds.
class FlatAdam {
 public:
  FlatAdam(ParameterBlock* block, double lr, double eps, double beta1 = 0.9, double beta2 = 0.999);
  // count_step(), then update() of the whole block with its gradient times `scale`.
  void step(float scale = 1.0f);
  // For an update split over processes (sharded_step.h): the step counted once, then any
  // ranges [begin, end) of the block updated with gradients g[0 .. end - begin) times `scale`
  // (the clip's), each element with the arithmetic of step().
  void count_step() { ++step_; }
  void update(const float* g, int64_t begin, int64_t end, float scale = 1.0f);
  int64_t steps() const { return step_; }
  // State for checkpoints.
  const torch::Tensor& exp_avg() const { return exp_avg_; }
  const torch::Tensor& exp_avg_sq() const { return exp_avg_sq_; }
  void set_state(const torch::Tensor& exp_avg, const torch::Tensor& exp_avg_sq, int64_t step);

 private:
  ParameterBlock* block_;
  double lr_, eps_, beta1_, beta2_;
  int64_t step_ = 0;
  torch::Tensor exp_avg_, exp_avg_sq_;
};

// The joint L2 norm of the blocks' gradients.
double grad_norm(const std::vector<ParameterBlock*>& blocks);
// torch.nn.utils.clip_grad_norm_'s factor for gradients of joint norm `norm`: max_norm /
// (norm + 1e-6) when that is below 1, else 1. The optimizer applies it (FlatAdam::step(scale)):
// the same floats as scaling the gradients first, one pass over them fewer.
float clip_scale(double norm, double max_norm);
// The sum of the squares of n floats, in double (the norm's terms).
double sum_of_squares(const float* g, int64_t n);

}  // namespace gridrl::rl
