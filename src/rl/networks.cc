#include "rl/networks.h"

#include <cmath>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "common/error.h"
#include "rl/deadband_actor.h"
#include "rl/mlp_kernels.h"

namespace gridrl::rl {
namespace {

int64_t product(const std::vector<int64_t>& shape) {
  int64_t p = 1;
  for (int64_t d : shape) p *= d;
  return p;
}

// CleanRL's layer_init: orthogonal weights (gain sqrt(2) in hidden layers, small in the
// last so the initial policy is near-zero mean and the initial value near zero), zero bias.
// Drawn into a fresh tensor (the global torch generator, seeded by the trainer), then copied
// into the parameter view without autograd seeing it.
void orthogonal(const torch::Tensor& w, double gain) {
  torch::NoGradGuard no_grad;
  torch::Tensor q = torch::empty(w.sizes(), torch::kFloat32);
  torch::nn::init::orthogonal_(q, gain);
  w.copy_(q);
}

const double kHiddenGain = std::sqrt(2.0);
constexpr double kPolicyOutGain = 0.01;
constexpr double kValueOutGain = 1.0;

// Raw pointers to an MLP block's parameters (w1, b1, w2, b2, w3, b3: the first six) and to
// their gradients, for the closed-form passes of mlp_kernels.h.
MlpParams params_of(const ParameterBlock& b) {
  return {b.data(0), b.data(1), b.data(2), b.data(3), b.data(4), b.data(5)};
}
MlpGrads grads_of(ParameterBlock& b) {
  return {b.grad_data(0), b.grad_data(1), b.grad_data(2),
          b.grad_data(3), b.grad_data(4), b.grad_data(5)};
}

void grow(std::vector<float>& v, int64_t size) {
  if (static_cast<int64_t>(v.size()) < size) v.resize(static_cast<size_t>(size));
}

// x W^T + b in one op (W stored [out, in] as in torch.nn.Linear).
torch::Tensor linear(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b) {
  return torch::addmm(b, x, w.t());
}

// The two-hidden-layer tanh MLP (w1, b1, w2, b2, w3, b3) of the centralized actor and the
// critic: through torch ops, and in closed form on float rows (mlp_kernels.h) keeping the
// activations in the scratch for the backward pass.
torch::Tensor dense_mlp(const ParameterBlock& p, const torch::Tensor& obs) {
  torch::Tensor x = torch::tanh(linear(obs, p.param(0), p.param(1)));
  x = torch::tanh(linear(x, p.param(2), p.param(3)));
  return linear(x, p.param(4), p.param(5));
}

void dense_forward_rows(const ParameterBlock& b, const dense::Shape& shape, const float* obs,
                        int64_t stride, int64_t batch, float* out, KernelScratch* scratch) {
  grow(scratch->h1, batch * shape.hidden);
  grow(scratch->h2, batch * shape.hidden);
  dense::forward(obs, stride, batch, shape, params_of(b), scratch->h1.data(), scratch->h2.data(),
                 out);
}

void dense_backward_rows(ParameterBlock& b, const dense::Shape& shape, const float* obs,
                         int64_t stride, int64_t batch, const float* dout, KernelScratch* scratch) {
  grow(scratch->work, 2 * batch * shape.hidden);
  dense::backward(obs, stride, batch, shape, params_of(b), scratch->h1.data(), scratch->h2.data(),
                  dout, grads_of(b), scratch->work.data());
}

// All agents' 2-4-4-2 tanh networks as one autograd node with a hand-written backward
// (mlp_kernels.h): no per-agent kernel launches (a batched matmul of n 4x4 matrices costs n
// BLAS calls) and no autograd bookkeeping per op. The reference forward
// (DecentralizedActor::mean_reference, baddbmm) checks it in the tests.
class DecentralizedMlp : public torch::autograd::Function<DecentralizedMlp> {
 public:
  static constexpr int H = DecentralizedActor::kHidden;

  static MlpParams params(const torch::Tensor& w1, const torch::Tensor& b1, const torch::Tensor& w2,
                          const torch::Tensor& b2, const torch::Tensor& w3,
                          const torch::Tensor& b3) {
    return {w1.data_ptr<float>(), b1.data_ptr<float>(), w2.data_ptr<float>(),
            b2.data_ptr<float>(), w3.data_ptr<float>(), b3.data_ptr<float>()};
  }

  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& obs,
                               const torch::Tensor& w1, const torch::Tensor& b1,
                               const torch::Tensor& w2, const torch::Tensor& b2,
                               const torch::Tensor& w3, const torch::Tensor& b3) {
    const torch::Tensor x = obs.contiguous();
    const int64_t batch = x.size(0), n = w1.size(0);
    torch::Tensor h1 = torch::empty({batch, n, H});
    torch::Tensor h2 = torch::empty({batch, n, H});
    torch::Tensor out = torch::empty({batch, 2 * n});
    decentralized::forward(x.data_ptr<float>(), 2 * n, batch, n, params(w1, b1, w2, b2, w3, b3),
                           h1.data_ptr<float>(), h2.data_ptr<float>(), out.data_ptr<float>());
    ctx->save_for_backward({x, w1, b1, w2, b2, w3, b3, h1, h2});
    return out;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_out) {
    const auto v = ctx->get_saved_variables();
    const torch::Tensor& x = v[0];
    const torch::Tensor g = grad_out[0].contiguous();
    const int64_t batch = x.size(0), n = v[1].size(0);
    torch::Tensor dx = torch::zeros_like(x), dw1 = torch::zeros_like(v[1]),
                  db1 = torch::zeros_like(v[2]), dw2 = torch::zeros_like(v[3]),
                  db2 = torch::zeros_like(v[4]), dw3 = torch::zeros_like(v[5]),
                  db3 = torch::zeros_like(v[6]);
    const MlpGrads d{dw1.data_ptr<float>(), db1.data_ptr<float>(), dw2.data_ptr<float>(),
                     db2.data_ptr<float>(), dw3.data_ptr<float>(), db3.data_ptr<float>()};
    decentralized::backward(x.data_ptr<float>(), 2 * n, batch, n,
                            params(v[1], v[2], v[3], v[4], v[5], v[6]), v[7].data_ptr<float>(),
                            v[8].data_ptr<float>(), g.data_ptr<float>(), d, dx.data_ptr<float>());
    return {dx, dw1, db1, dw2, db2, dw3, db3};
  }
};

}  // namespace

PolicyKind parse_policy_kind(const std::string& text) {
  if (text == "decentralized") return PolicyKind::kDecentralized;
  if (text == "centralized") return PolicyKind::kCentralized;
  if (text == "deadband") return PolicyKind::kDeadband;
  throw Error("unknown policy '" + text + "' (known: deadband, decentralized, centralized)");
}

const char* policy_kind_name(PolicyKind kind) {
  switch (kind) {
    case PolicyKind::kDecentralized:
      return "decentralized";
    case PolicyKind::kCentralized:
      return "centralized";
    case PolicyKind::kDeadband:
      return "deadband";
  }
  return "?";
}

double default_init_log_std(PolicyKind kind) { return kind == PolicyKind::kDeadband ? -2.5 : 0.0; }
double default_gain_budget(PolicyKind kind) {
  return kind == PolicyKind::kDeadband ? kDefaultGainBudget : 0.0;
}
GainCapShape default_gain_caps(PolicyKind kind) {
  return kind == PolicyKind::kDeadband ? GainCapShape::kPerAgent : GainCapShape::kUniform;
}
bool default_bootstrap_truncated(PolicyKind kind) { return kind == PolicyKind::kDeadband; }

void apply_policy_defaults(PolicyKind kind, const GivenPolicySettings& given, PpoOptions* ppo) {
  if (!given.init_log_std) ppo->init_log_std = default_init_log_std(kind);
  if (!given.gain_budget) ppo->gain_budget = default_gain_budget(kind);
  if (!given.gain_caps) ppo->gain_caps = default_gain_caps(kind);
  if (!given.bootstrap_truncated) ppo->bootstrap_truncated = default_bootstrap_truncated(kind);
}

ParameterBlock::ParameterBlock(const std::vector<std::vector<int64_t>>& shapes) {
  int64_t total = 0;
  for (const auto& s : shapes) total += product(s);
  flat_ = torch::zeros({total}, torch::kFloat32);
  flat_grad_ = torch::zeros({total}, torch::kFloat32);
  int64_t offset = 0;
  for (const auto& s : shapes) {
    const int64_t count = product(s);
    // detach() shares storage: an in-place update of flat_ is an update of the parameter.
    torch::Tensor p = flat_.narrow(0, offset, count).view(s).detach().requires_grad_(true);
    // A defined grad is accumulated into in place by backward(), so this view receives it.
    p.mutable_grad() = flat_grad_.narrow(0, offset, count).view(s);
    params_.push_back(p);
    offsets_.push_back(offset);
    offset += count;
  }
}

void ParameterBlock::load(const torch::Tensor& values) {
  torch::NoGradGuard no_grad;
  flat_.copy_(values);
}

DecentralizedActor::DecentralizedActor(int n, double init_log_std)
    : Actor(n, std::make_unique<ParameterBlock>(
                   std::vector<std::vector<int64_t>>{{n, kHidden, 2},
                                                     {n, kHidden},
                                                     {n, kHidden, kHidden},
                                                     {n, kHidden},
                                                     {n, 2, kHidden},
                                                     {n, 2},
                                                     {2 * n}})) {
  // Each agent's small network is initialized as CleanRL initializes a whole network.
  torch::NoGradGuard no_grad;
  for (int i = 0; i < n; ++i) {
    orthogonal(block_->param(0)[i], kHiddenGain);
    orthogonal(block_->param(2)[i], kHiddenGain);
    orthogonal(block_->param(4)[i], kPolicyOutGain);
  }
  block_->param(6).fill_(init_log_std);
}

std::string DecentralizedActor::architecture() const {
  return std::to_string(n_) + " x (2-4-4-2 tanh), Gaussian, learned log-std";
}

torch::Tensor DecentralizedActor::mean(const torch::Tensor& obs) const {
  const auto& p = *block_;
  return DecentralizedMlp::apply(obs, p.param(0), p.param(1), p.param(2), p.param(3), p.param(4),
                                 p.param(5));
}

torch::Tensor DecentralizedActor::mean_reference(const torch::Tensor& obs) const {
  const int64_t batch = obs.size(0);
  const auto& p = *block_;
  // [B, 2n] -> [n, B, 2]: agent i's batch is a matrix, all agents in one baddbmm per layer.
  torch::Tensor x = obs.view({batch, n_, 2}).transpose(0, 1);
  x = torch::tanh(torch::baddbmm(p.param(1).unsqueeze(1), x, p.param(0).transpose(1, 2)));
  x = torch::tanh(torch::baddbmm(p.param(3).unsqueeze(1), x, p.param(2).transpose(1, 2)));
  x = torch::baddbmm(p.param(5).unsqueeze(1), x, p.param(4).transpose(1, 2));
  return x.transpose(0, 1).reshape({batch, 2 * n_});
}

void DecentralizedActor::forward_rows(const float* obs, int64_t stride, int64_t batch, float* mean,
                                      KernelScratch* scratch) const {
  grow(scratch->h1, batch * n_ * kHidden);
  grow(scratch->h2, batch * n_ * kHidden);
  decentralized::forward(obs, stride, batch, n_, params_of(*block_), scratch->h1.data(),
                         scratch->h2.data(), mean);
}

void DecentralizedActor::backward_rows(const float* obs, int64_t stride, int64_t batch,
                                       const float* dmean, KernelScratch* scratch) {
  decentralized::backward(obs, stride, batch, n_, params_of(*block_), scratch->h1.data(),
                          scratch->h2.data(), dmean, grads_of(*block_), nullptr);
}

CentralizedActor::CentralizedActor(int n, double init_log_std)
    : Actor(n,
            std::make_unique<ParameterBlock>(std::vector<std::vector<int64_t>>{{kHidden, 2 * n},
                                                                               {kHidden},
                                                                               {kHidden, kHidden},
                                                                               {kHidden},
                                                                               {2 * n, kHidden},
                                                                               {2 * n},
                                                                               {2 * n}})) {
  orthogonal(block_->param(0), kHiddenGain);
  orthogonal(block_->param(2), kHiddenGain);
  orthogonal(block_->param(4), kPolicyOutGain);
  torch::NoGradGuard no_grad;
  block_->param(6).fill_(init_log_std);
}

std::string CentralizedActor::architecture() const {
  const std::string in = std::to_string(2 * n_);
  return in + "-64-64-" + in + " tanh, Gaussian, learned log-std";
}

torch::Tensor CentralizedActor::mean(const torch::Tensor& obs) const {
  return dense_mlp(*block_, obs);
}

void CentralizedActor::forward_rows(const float* obs, int64_t stride, int64_t batch, float* mean,
                                    KernelScratch* scratch) const {
  dense_forward_rows(*block_, {2 * int64_t{n_}, kHidden, 2 * int64_t{n_}}, obs, stride, batch, mean,
                     scratch);
}

void CentralizedActor::backward_rows(const float* obs, int64_t stride, int64_t batch,
                                     const float* dmean, KernelScratch* scratch) {
  dense_backward_rows(*block_, {2 * int64_t{n_}, kHidden, 2 * int64_t{n_}}, obs, stride, batch,
                      dmean, scratch);
}

Critic::Critic(int n, int heads)
    : n_(n),
      heads_(heads),
      block_(std::make_unique<ParameterBlock>(std::vector<std::vector<int64_t>>{
          {kHidden, 2 * n}, {kHidden}, {kHidden, kHidden}, {kHidden}, {heads, kHidden}, {heads}})) {
  if (heads < 1) throw Error("a critic needs at least one head");
  orthogonal(block_->param(0), kHiddenGain);
  orthogonal(block_->param(2), kHiddenGain);
  orthogonal(block_->param(4), kValueOutGain);
}

torch::Tensor Critic::values(const torch::Tensor& obs) const { return dense_mlp(*block_, obs); }

void Critic::forward_rows(const float* obs, int64_t stride, int64_t batch, float* values,
                          KernelScratch* scratch) const {
  dense_forward_rows(*block_, {2 * int64_t{n_}, kHidden, heads_}, obs, stride, batch, values,
                     scratch);
}

void Critic::backward_rows(const float* obs, int64_t stride, int64_t batch, const float* dvalues,
                           KernelScratch* scratch) {
  dense_backward_rows(*block_, {2 * int64_t{n_}, kHidden, heads_}, obs, stride, batch, dvalues,
                      scratch);
}

std::unique_ptr<Actor> make_actor(PolicyKind kind, int n, double init_log_std,
                                  const DeadbandInit* deadband) {
  if (n < 1) throw Error("a policy needs at least one agent");
  if (kind == PolicyKind::kDeadband) {
    return std::make_unique<DeadbandActor>(n, init_log_std, deadband ? *deadband : DeadbandInit{});
  }
  if (kind == PolicyKind::kDecentralized) {
    return std::make_unique<DecentralizedActor>(n, init_log_std);
  }
  return std::make_unique<CentralizedActor>(n, init_log_std);
}

FlatAdam::FlatAdam(ParameterBlock* block, double lr, double eps, double beta1, double beta2)
    : block_(block), lr_(lr), eps_(eps), beta1_(beta1), beta2_(beta2) {
  exp_avg_ = torch::zeros_like(block->flat());
  exp_avg_sq_ = torch::zeros_like(block->flat());
}

void FlatAdam::step(float scale) {
  count_step();
  update(block_->flat_grad().data_ptr<float>(), 0, block_->numel(), scale);
}

void FlatAdam::update(const float* g, int64_t begin, int64_t end, float scale) {
  float* p = block_->flat().data_ptr<float>() + begin;
  float* m = exp_avg_.data_ptr<float>() + begin;
  float* v = exp_avg_sq_.data_ptr<float>() + begin;
  const double bias_correction1 = 1 - std::pow(beta1_, static_cast<double>(step_));
  const double bias_correction2 = 1 - std::pow(beta2_, static_cast<double>(step_));
  const float b1 = static_cast<float>(beta1_), b2 = static_cast<float>(beta2_);
  const float one_minus_b1 = static_cast<float>(1 - beta1_);
  const float one_minus_b2 = static_cast<float>(1 - beta2_);
  const float sqrt_bc2 = static_cast<float>(std::sqrt(bias_correction2));
  const float eps = static_cast<float>(eps_);
  const float step_size = static_cast<float>(lr_ / bias_correction1);
  // torch::optim::Adam's arithmetic, one pass over the block. Four floats per instruction with
  // SSE: GCC does not vectorize std::sqrt under -fmath-errno, and the scalar loop was 30% of an
  // 8500-Node update (231k critic parameters, 1,280 steps an iteration). The same operations in
  // the same order on each element (sqrtps and divps round as sqrtss and divss do), so the
  // parameters are bitwise those of the scalar loop, which finishes the tail. The gradient is
  // g * scale (x * 1 is x exactly).
  const int64_t count = end - begin;
  int64_t i = 0;
#ifdef __SSE2__
  const __m128 vb1 = _mm_set1_ps(b1), vb2 = _mm_set1_ps(b2);
  const __m128 v1mb1 = _mm_set1_ps(one_minus_b1), v1mb2 = _mm_set1_ps(one_minus_b2);
  const __m128 vsqrt_bc2 = _mm_set1_ps(sqrt_bc2), veps = _mm_set1_ps(eps);
  const __m128 vstep = _mm_set1_ps(step_size), vscale = _mm_set1_ps(scale);
  for (; i + 4 <= count; i += 4) {
    const __m128 gi = _mm_mul_ps(_mm_loadu_ps(g + i), vscale);
    const __m128 mi = _mm_add_ps(_mm_mul_ps(vb1, _mm_loadu_ps(m + i)), _mm_mul_ps(v1mb1, gi));
    const __m128 vi =
        _mm_add_ps(_mm_mul_ps(vb2, _mm_loadu_ps(v + i)), _mm_mul_ps(_mm_mul_ps(v1mb2, gi), gi));
    const __m128 denom = _mm_add_ps(_mm_div_ps(_mm_sqrt_ps(vi), vsqrt_bc2), veps);
    _mm_storeu_ps(m + i, mi);
    _mm_storeu_ps(v + i, vi);
    _mm_storeu_ps(p + i, _mm_sub_ps(_mm_loadu_ps(p + i), _mm_div_ps(_mm_mul_ps(vstep, mi), denom)));
  }
#endif
  for (; i < count; ++i) {
    const float gi = g[i] * scale;
    m[i] = b1 * m[i] + one_minus_b1 * gi;
    v[i] = b2 * v[i] + one_minus_b2 * gi * gi;
    p[i] -= step_size * m[i] / (std::sqrt(v[i]) / sqrt_bc2 + eps);
  }
}

void FlatAdam::set_state(const torch::Tensor& exp_avg, const torch::Tensor& exp_avg_sq,
                         int64_t step) {
  exp_avg_.copy_(exp_avg);
  exp_avg_sq_.copy_(exp_avg_sq);
  step_ = step;
}

// Four interleaved partial sums (element i into sum i % 4, added pairwise at the end): one
// sequential sum is a chain of dependent additions, 4% of an 8500-Node update. Each square is
// exact in double; only the order of the additions differs from one sequential sum, by a few
// units in the last place of the norm.
double sum_of_squares(const float* g, int64_t n) {
  double s[4] = {0, 0, 0, 0};
  int64_t i = 0;
  for (; i + 4 <= n; i += 4) {
    for (int k = 0; k < 4; ++k) s[k] += static_cast<double>(g[i + k]) * g[i + k];
  }
  for (; i < n; ++i) s[i % 4] += static_cast<double>(g[i]) * g[i];
  return (s[0] + s[1]) + (s[2] + s[3]);
}

double grad_norm(const std::vector<ParameterBlock*>& blocks) {
  double sum_sq = 0;
  for (ParameterBlock* b : blocks)
    sum_sq += sum_of_squares(b->flat_grad().data_ptr<float>(), b->numel());
  return std::sqrt(sum_sq);
}

float clip_scale(double norm, double max_norm) {
  const double coef = max_norm / (norm + 1e-6);
  return coef < 1 ? static_cast<float>(coef) : 1.0f;
}

}  // namespace gridrl::rl
