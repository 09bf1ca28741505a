// The drift-free decentralized actor: each agent's mean increment is a monotone dead-band
// function of its own voltage, so a deterministic policy settles exactly (no integral drift).
//
// With x = (V - 1) / 0.05 = -s_V (the agent's own voltage; s_P is not used), per agent i:
//
//   a_Q = -g_hi relu(x - b_hi) + g_lo relu(-b_lo - x)     absorb above 1 + 0.05 b_hi,
//                                                          inject below 1 - 0.05 b_lo,
//                                                          exactly 0 in between
//   a_P =  r    relu(b_P - x)  - c    relu(x - b_P)       return toward p_env below
//                                                          1 + 0.05 b_P, curtail above it
//
// Every gain and threshold is exp(theta) of a learned parameter, so the gains stay positive
// (a_Q and a_P are non-increasing in V for every parameter value) and the Q dead band always
// contains V = 1. The P return is a no-op once P = p_env (the environment projects P into
// [0, p_env]), so inside the dead band the setpoints of a deterministic policy do not move.
// Initialized at integral Volt-VAR (control/baselines.h: dead band 0.98..1.02 pu, 5 S of Q
// per pu of voltage error per step) with a gentle curtailment above the band edge 1 + delta:
// the policy starts as the rule utilities run and learning tunes it per agent.
//
// Parameters [n, 7] in the order of the Theta enum, then the log-std [2n].
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "env/feeder_probe.h"
#include "env/pv_env.h"
#include "rl/networks.h"

namespace gridrl::rl {

// The initial curve, in the units above (x = (V - 1) / 0.05; gains: action per unit of x).
struct DeadbandInit {
  double q_gain = 1.25;          // integral Volt-VAR: 5 S/pu x 0.05 / (0.2 S per action)
  double q_high = 0.4;           // 1.02 pu
  double q_low = 0.4;            // 0.98 pu
  double p_curtail_gain = 0.25;  // gentle: Q does the work when it can
  double p_threshold = 0.6;      // 1 + delta at delta = 0.03
  double p_return_gain = 1.0;    // back to p_env quickly once the voltage is low
  bool IsValid(std::string* error) const;
};

// The integral Volt-VAR curve of the baselines expressed in the environment's action units
// (dq_max_frac: Q change per unit action, fraction of S), with the P threshold at 1 + delta and,
// for a band narrower than +-0.03, the dead band narrowed in proportion.
DeadbandInit deadband_init_for(double dq_max_frac, double delta);

class DeadbandActor : public Actor {
 public:
  enum Theta { kGainHigh, kBandHigh, kGainLow, kBandLow, kCurtailGain, kPThreshold, kReturnGain };
  static constexpr int kThetas = 7;
  DeadbandActor(int n, double init_log_std, const DeadbandInit& init = DeadbandInit{});
  PolicyKind kind() const override { return PolicyKind::kDeadband; }
  std::string architecture() const override;
  // Through autograd (torch ops): rollouts and the reference for the hand-written gradient.
  torch::Tensor mean(const torch::Tensor& obs) const override;
  // deadband::forward and backward, with exp(theta) kept in the scratch until theta changes.
  void forward_rows(const float* obs, int64_t stride, int64_t batch, float* mean,
                    KernelScratch* scratch) const override;
  void backward_rows(const float* obs, int64_t stride, int64_t batch, const float* dmean,
                     KernelScratch* scratch) override;
  // Bounds each agent's gains (action units, per unit of x): the two Q gains by q_cap[i], the
  // curtailment and return gains by p_cap[i], and projects the parameters onto the bounds now
  // and after every update (project()). Empty vectors: no bound.
  // Returns how many agents' gains the caps lowered at the start.
  int set_gain_caps(std::vector<double> q_cap, std::vector<double> p_cap);
  void project() override;

 private:
  std::vector<float> log_q_cap_, log_p_cap_;
};

// The caps that keep the closed loop certified (control/stability.h): the actor's starting
// gains (`init`, the integral rule's Q gain and the P curtailment and return gains), weighted
// per agent, then scaled together to `fraction` of the stability edge of the loop they make on
// the feeder of the sensitivities `x` (control::stability_edge; P left out under q_only).
// Uniform: the same weight for every agent. Per-agent: where the uniform caps would lower the
// rule (their scale below 1), agent j's Q gain weighted c_max / c_j, c_j = sum_i |dV_i/dQ_j|
// and c_max the largest, and its P gains the same with X_P, so that the agents whose power
// moves the voltages least keep the most gain; where the rule is inside the margin, as uniform
// (no gain lowered). Per agent, in action units: q caps both Q gains, p both P gains (empty
// under q_only). `scale` is the common factor on the weighted gains (above 1: the rule is
// inside the region and may be exceeded).
struct GainCaps {
  double scale = 1;
  std::vector<double> q, p;
};
GainCaps stable_gain_caps(const env::VoltageSensitivities& x, const DeadbandInit& init,
                          double fraction, double dq_max_frac, double dp_max_frac, bool q_only,
                          GainCapShape shape);

namespace deadband {
// e = exp(theta) for `count` parameters.
void exp_of(const float* theta, int64_t count, float* e);
// e_theta = exp(theta) [n, 7]; x rows of stride x_stride holding (s_P, s_V) per agent;
// out [batch, 2n].
void forward(const float* x, int64_t x_stride, int64_t batch, int64_t n, const float* e_theta,
             float* out);
// Accumulates the gradient of sum(out * g) with respect to theta into dtheta [n, 7].
void backward(const float* x, int64_t x_stride, int64_t batch, int64_t n, const float* e_theta,
              const float* g, float* dtheta);
}  // namespace deadband

}  // namespace gridrl::rl
