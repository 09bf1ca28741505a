#include "rl/deadband_actor.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "common/error.h"
#include "control/stability.h"

namespace gridrl::rl {
namespace {

constexpr double kVoltageScale = 0.05;  // x = (V - 1) / 0.05, as the state's s_V

// The per-agent terms of one sample, shared by the forward and the backward pass.
struct Terms {
  float above_q, below_q, below_p, above_p;  // relu arguments (<= 0: inactive)
};

inline Terms terms(float x, const float* e) {
  return {x - e[DeadbandActor::kBandHigh], -e[DeadbandActor::kBandLow] - x,
          e[DeadbandActor::kPThreshold] - x, x - e[DeadbandActor::kPThreshold]};
}

}  // namespace

bool DeadbandInit::IsValid(std::string* error) const {
  const double values[] = {q_gain, q_high, q_low, p_curtail_gain, p_threshold, p_return_gain};
  for (double v : values) {
    if (!(v > 0) || !std::isfinite(v)) {
      *error = "every dead-band gain and threshold must be positive and finite";
      return false;
    }
  }
  return true;
}

DeadbandInit deadband_init_for(double dq_max_frac, double delta) {
  DeadbandInit init;
  // Integral Volt-VAR moves Q by 5 S per pu of voltage error per step; one unit of action
  // moves it by dq_max_frac S; one unit of x is 0.05 pu.
  init.q_gain = 5.0 * kVoltageScale / dq_max_frac;
  init.p_threshold = delta / kVoltageScale;
  // The rule's dead band (+-0.02 pu) sits at two thirds of the usual band (+-0.03): a band
  // narrower than that narrows the dead band in proportion, so that Q acts before the band is
  // left (with the rule's +-0.02 under delta 0.01, agents between 1.01 and 1.02 pu would sit
  // outside the band with Q idle, and only curtailment, which starts at 1 + delta, would act).
  constexpr double kUsualDelta = 0.03;
  if (delta < kUsualDelta) {
    init.q_high *= delta / kUsualDelta;
    init.q_low *= delta / kUsualDelta;
  }
  return init;
}

DeadbandActor::DeadbandActor(int n, double init_log_std, const DeadbandInit& init)
    : Actor(n, std::make_unique<ParameterBlock>(
                   std::vector<std::vector<int64_t>>{{n, kThetas}, {2 * n}})) {
  std::string why;
  if (!init.IsValid(&why)) throw Error("dead-band actor: " + why);
  torch::NoGradGuard no_grad;
  float values[kThetas];
  values[kGainHigh] = static_cast<float>(std::log(init.q_gain));
  values[kBandHigh] = static_cast<float>(std::log(init.q_high));
  values[kGainLow] = static_cast<float>(std::log(init.q_gain));
  values[kBandLow] = static_cast<float>(std::log(init.q_low));
  values[kCurtailGain] = static_cast<float>(std::log(init.p_curtail_gain));
  values[kPThreshold] = static_cast<float>(std::log(init.p_threshold));
  values[kReturnGain] = static_cast<float>(std::log(init.p_return_gain));
  float* theta = block_->data(0);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < kThetas; ++k) theta[i * kThetas + k] = values[k];
  }
  block_->param(1).fill_(init_log_std);
}

int DeadbandActor::set_gain_caps(std::vector<double> q_cap, std::vector<double> p_cap) {
  auto logs = [this](const std::vector<double>& cap) {
    if (!cap.empty() && cap.size() != static_cast<size_t>(n_)) {
      throw Error("dead-band actor: one gain cap per agent");
    }
    std::vector<float> out;
    for (double c : cap) out.push_back(static_cast<float>(std::log(std::max(c, 1e-30))));
    return out;
  };
  log_q_cap_ = logs(q_cap);
  log_p_cap_ = logs(p_cap);
  const std::vector<float> before(block_->data(0), block_->data(0) + n_ * kThetas);
  project();
  int lowered = 0;
  const float* after = block_->data(0);
  for (size_t i = 0; i < static_cast<size_t>(n_); ++i) {
    bool changed = false;
    for (size_t k = 0; k < static_cast<size_t>(kThetas); ++k) {
      changed = changed || after[i * kThetas + k] != before[i * kThetas + k];
    }
    lowered += changed ? 1 : 0;
  }
  return lowered;
}

void DeadbandActor::project() {
  float* theta = block_->data(0);
  for (size_t i = 0; i < static_cast<size_t>(n_); ++i) {
    float* t = theta + i * kThetas;
    if (!log_q_cap_.empty()) {
      t[kGainHigh] = std::min(t[kGainHigh], log_q_cap_[i]);
      t[kGainLow] = std::min(t[kGainLow], log_q_cap_[i]);
    }
    if (!log_p_cap_.empty()) {
      t[kCurtailGain] = std::min(t[kCurtailGain], log_p_cap_[i]);
      t[kReturnGain] = std::min(t[kReturnGain], log_p_cap_[i]);
    }
  }
}

namespace {

// Per agent, c_max / c_j for the column sums c of one channel's sensitivities: 1 for the agent
// whose power moves the voltages most, more for the others (1 where c_j is 0: its power moves
// no voltage, and the edge does not depend on its gain).
std::vector<double> inverse_coupling(const std::vector<double>& c) {
  const double c_max = c.empty() ? 0.0 : *std::max_element(c.begin(), c.end());
  std::vector<double> w;
  for (double cj : c) w.push_back(cj > 0 ? c_max / cj : 1.0);
  return w;
}

// The starting gains times the weights wq, wp per agent, scaled together to `fraction` of the
// edge of the loop they make. In action units per unit of x, and in the certificate's (pu of S
// per pu of voltage): one unit of x is kVoltageScale pu and one unit of action moves Q by
// dq_max_frac S and P by dp_max_frac S. P's steepest slope is the larger of its two gains.
GainCaps scaled_to_edge(const env::VoltageSensitivities& x, const DeadbandInit& init,
                        double fraction, double dq_max_frac, double dp_max_frac, bool q_only,
                        const std::vector<double>& wq, const std::vector<double>& wp) {
  const double p_gain = std::max(init.p_curtail_gain, init.p_return_gain);
  GainCaps caps;
  std::vector<double> q_pu, p_pu;
  for (size_t j = 0; j < static_cast<size_t>(x.n); ++j) {
    caps.q.push_back(wq[j] * init.q_gain);
    q_pu.push_back(caps.q.back() * dq_max_frac / kVoltageScale);
    if (q_only) continue;
    caps.p.push_back(wp[j] * p_gain);
    p_pu.push_back(caps.p.back() * dp_max_frac / kVoltageScale);
  }
  caps.scale = fraction * control::stability_edge(x, q_pu, p_pu);
  for (double& q : caps.q) q *= caps.scale;
  for (double& p : caps.p) p *= caps.scale;
  return caps;
}

}  // namespace

GainCaps stable_gain_caps(const env::VoltageSensitivities& x, const DeadbandInit& init,
                          double fraction, double dq_max_frac, double dp_max_frac, bool q_only,
                          GainCapShape shape) {
  const std::vector<double> ones(static_cast<size_t>(x.n), 1.0);
  const GainCaps uniform =
      scaled_to_edge(x, init, fraction, dq_max_frac, dp_max_frac, q_only, ones, ones);
  // Where the rule's own gains are inside the margin (scale >= 1) no gain needs lowering, and
  // the uniform caps leave every agent free above the rule.
  if (shape == GainCapShape::kUniform || uniform.scale >= 1) return uniform;
  return scaled_to_edge(x, init, fraction, dq_max_frac, dp_max_frac, q_only,
                        inverse_coupling(control::q_column_sums(x)),
                        inverse_coupling(control::p_column_sums(x)));
}

std::string DeadbandActor::architecture() const {
  return std::to_string(n_) +
         " x dead-band (7 parameters: monotone Q and P increments of the "
         "own voltage), Gaussian, learned log-std";
}

torch::Tensor DeadbandActor::mean(const torch::Tensor& obs) const {
  const int64_t batch = obs.size(0);
  const torch::Tensor x = -obs.view({batch, n_, 2}).select(2, 1);  // [B, n]
  const torch::Tensor e = block_->param(0).exp();                  // [n, 7]
  auto col = [&](int k) { return e.select(1, k); };
  const torch::Tensor a_q = -col(kGainHigh) * torch::relu(x - col(kBandHigh)) +
                            col(kGainLow) * torch::relu(-col(kBandLow) - x);
  const torch::Tensor a_p = col(kReturnGain) * torch::relu(col(kPThreshold) - x) -
                            col(kCurtailGain) * torch::relu(x - col(kPThreshold));
  return torch::stack({a_p, a_q}, 2).reshape({batch, 2 * n_});
}

namespace {

// exp(theta) as kept in `scratch`, computed again only when theta's bytes differ from those it
// was computed from (comparing 7n floats costs far less than 7n exponentials).
const float* exp_theta(const float* theta, int64_t count, KernelScratch* scratch) {
  const size_t size = static_cast<size_t>(count);
  std::vector<float>& seen = scratch->theta_seen;
  if (seen.size() != size || std::memcmp(seen.data(), theta, sizeof(float) * size) != 0) {
    seen.assign(theta, theta + size);
    scratch->exp_theta.resize(size);
    deadband::exp_of(theta, count, scratch->exp_theta.data());
  }
  return scratch->exp_theta.data();
}

}  // namespace

void DeadbandActor::forward_rows(const float* obs, int64_t stride, int64_t batch, float* mean,
                                 KernelScratch* scratch) const {
  const float* e = exp_theta(block_->data(0), int64_t{n_} * kThetas, scratch);
  deadband::forward(obs, stride, batch, n_, e, mean);
}

void DeadbandActor::backward_rows(const float* obs, int64_t stride, int64_t batch,
                                  const float* dmean, KernelScratch* scratch) {
  const float* e = exp_theta(block_->data(0), int64_t{n_} * kThetas, scratch);
  deadband::backward(obs, stride, batch, n_, e, dmean, block_->grad_data(0));
}

namespace deadband {

void exp_of(const float* theta, int64_t count, float* e) {
  for (int64_t k = 0; k < count; ++k) e[k] = std::exp(theta[k]);
}

void forward(const float* x, int64_t x_stride, int64_t batch, int64_t n, const float* e_theta,
             float* out) {
  for (int64_t i = 0; i < n; ++i) {
    const float* e = e_theta + i * DeadbandActor::kThetas;
    for (int64_t b = 0; b < batch; ++b) {
      const Terms t = terms(-x[b * x_stride + 2 * i + 1], e);
      float a_q = 0, a_p = 0;
      if (t.above_q > 0) a_q -= e[DeadbandActor::kGainHigh] * t.above_q;
      if (t.below_q > 0) a_q += e[DeadbandActor::kGainLow] * t.below_q;
      if (t.below_p > 0) a_p += e[DeadbandActor::kReturnGain] * t.below_p;
      if (t.above_p > 0) a_p -= e[DeadbandActor::kCurtailGain] * t.above_p;
      out[b * 2 * n + 2 * i] = a_p;
      out[b * 2 * n + 2 * i + 1] = a_q;
    }
  }
}

void backward(const float* x, int64_t x_stride, int64_t batch, int64_t n, const float* e_theta,
              const float* g, float* dtheta) {
  using A = DeadbandActor;
  for (int64_t i = 0; i < n; ++i) {
    const float* e = e_theta + i * A::kThetas;
    double d[A::kThetas] = {0, 0, 0, 0, 0, 0, 0};
    for (int64_t b = 0; b < batch; ++b) {
      const Terms t = terms(-x[b * x_stride + 2 * i + 1], e);
      const double g_p = g[b * 2 * n + 2 * i], g_q = g[b * 2 * n + 2 * i + 1];
      // d(g e^theta relu(u)) / d theta: the gain's own e^theta, and u's threshold's.
      if (t.above_q > 0) {
        d[A::kGainHigh] -= g_q * e[A::kGainHigh] * t.above_q;
        d[A::kBandHigh] += g_q * e[A::kGainHigh] * e[A::kBandHigh];
      }
      if (t.below_q > 0) {
        d[A::kGainLow] += g_q * e[A::kGainLow] * t.below_q;
        d[A::kBandLow] -= g_q * e[A::kGainLow] * e[A::kBandLow];
      }
      if (t.below_p > 0) {
        d[A::kReturnGain] += g_p * e[A::kReturnGain] * t.below_p;
        d[A::kPThreshold] += g_p * e[A::kReturnGain] * e[A::kPThreshold];
      }
      if (t.above_p > 0) {
        d[A::kCurtailGain] -= g_p * e[A::kCurtailGain] * t.above_p;
        d[A::kPThreshold] += g_p * e[A::kCurtailGain] * e[A::kPThreshold];
      }
    }
    for (int k = 0; k < A::kThetas; ++k) {
      dtheta[i * A::kThetas + k] += static_cast<float>(d[k]);
    }
  }
}

}  // namespace deadband
}  // namespace gridrl::rl
