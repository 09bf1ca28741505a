#include "control/stability.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>

#include "common/error.h"
#include "control/spectral_radius.h"

namespace gridrl::control {
namespace {

// Channel c (0 P, 1 Q) of agent i is constant: no memory and no voltage slope.
bool constant_channel(const LoopSlopes& s, int i, int c) {
  const size_t k = static_cast<size_t>(4 * i + 2 * c);
  return s.memory[k] == 0 && s.memory[k + 1] == 0 && s.per_v[static_cast<size_t>(2 * i + c)] == 0;
}

const std::vector<double>& x_of(const env::VoltageSensitivities& x, int c) {
  return c == 0 ? x.dv_dp : x.dv_dq;
}

// The memory value every non-constant channel shares with no cross terms (0 or 1), or -1.
double shared_memory(const LoopSlopes& s, int n) {
  double shared = -1;
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < 2; ++c) {
      if (constant_channel(s, i, c)) continue;
      const double own = s.memory[static_cast<size_t>(4 * i + 3 * c)];
      const double cross = s.memory[static_cast<size_t>(4 * i + 1 + c)];
      if (cross != 0 || (own != 0 && own != 1) || (shared >= 0 && own != shared)) return -1;
      shared = own;
    }
  }
  return shared < 0 ? 0 : shared;
}

}  // namespace

void LoopSlopes::set_integral_q(int i, double gain_pu) {
  memory[static_cast<size_t>(4 * i + 3)] = 1.0;
  per_v[static_cast<size_t>(2 * i + 1)] = -gain_pu;
}

bool LoopSlopes::reads_voltage() const {
  for (double b : per_v) {
    if (b != 0) return true;
  }
  return false;
}

double loop_spectral_radius(const LoopSlopes& s, const env::VoltageSensitivities& x) {
  const int n = s.agents();
  const bool x_unused = x.n == 0 && !s.reads_voltage();
  if (!x_unused && (x.n != n || x.dv_dq.size() != static_cast<size_t>(n) * n)) {
    throw Error("stability certificate: slopes and sensitivities are of different sizes");
  }
  const size_t nn = static_cast<size_t>(n);
  const double shared = shared_memory(s, n);
  if (shared >= 0) {  // rho = max |shared + eig(X B)|, X B = X_P diag(b_P) + X_Q diag(b_Q)
    Eigen::MatrixXd xb = Eigen::MatrixXd::Zero(n, n);
    for (int c = 0; c < 2; ++c) {
      const std::vector<double>& xc = x_of(x, c);
      for (size_t j = 0; j < nn; ++j) {
        const double b = s.per_v[2 * j + static_cast<size_t>(c)];
        if (b == 0) continue;
        for (size_t i = 0; i < nn; ++i)
          xb(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) += xc[i * nn + j] * b;
      }
    }
    return max_abs_eigenvalue(xb, shared, shared == 1);
  }
  std::vector<int> rows;  // active channels, 2 i + c
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < 2; ++c) {
      if (!constant_channel(s, i, c)) rows.push_back(2 * i + c);
    }
  }
  const Eigen::Index m = static_cast<Eigen::Index>(rows.size());
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index r = 0; r < m; ++r) {
    const int i = rows[static_cast<size_t>(r)] / 2, ci = rows[static_cast<size_t>(r)] % 2;
    const double b = s.per_v[static_cast<size_t>(2 * i + ci)];
    for (Eigen::Index k = 0; k < m; ++k) {
      const int j = rows[static_cast<size_t>(k)] / 2, cj = rows[static_cast<size_t>(k)] % 2;
      double v =
          b == 0 ? 0.0 : b * x_of(x, cj)[static_cast<size_t>(i) * nn + static_cast<size_t>(j)];
      if (i == j) v += s.memory[static_cast<size_t>(4 * i + 2 * ci + cj)];
      jac(r, k) = v;
    }
  }
  bool integrators = false;
  for (double a : s.memory) integrators = integrators || a != 0;
  return max_abs_eigenvalue(jac, 0.0, integrators);
}

double stable_gain_scale(const env::VoltageSensitivities& x, const std::vector<double>& q_gains,
                         const std::vector<double>& p_gains, double margin) {
  return std::min(1.0, margin * stability_edge(x, q_gains, p_gains));
}

double stability_edge(const env::VoltageSensitivities& x, const std::vector<double>& q_gains,
                      const std::vector<double>& p_gains) {
  const int n = x.n;
  const size_t nn = static_cast<size_t>(n);
  if (q_gains.size() != nn || x.dv_dq.size() != nn * nn ||
      (!p_gains.empty() && (p_gains.size() != nn || x.dv_dp.size() != nn * nn))) {
    throw Error("stable gains: gains and sensitivities are of different sizes");
  }
  Eigen::MatrixXd xg(n, n);
  for (size_t i = 0; i < nn; ++i) {
    for (size_t j = 0; j < nn; ++j) {
      double v = x.dv_dq[i * nn + j] * q_gains[j];
      if (!p_gains.empty()) v += x.dv_dp[i * nn + j] * p_gains[j];
      xg(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = v;
    }
  }
  if (n == 0) return std::numeric_limits<double>::infinity();
  const Eigen::VectorXcd mu = dense_eigenvalues(xg);
  double scale = 0;
  for (Eigen::Index k = 0; k < mu.size(); ++k) scale = std::max(scale, std::abs(mu[k]));
  double edge = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < mu.size(); ++k) {
    const double m2 = std::norm(mu[k]);
    if (std::sqrt(m2) <= kNeutralTolerance * scale || mu[k].real() <= 0) continue;
    edge = std::min(edge, 2 * mu[k].real() / m2);
  }
  return edge;
}

LoopSlopes incremental_policy_slopes(const env::PvEnv& env, const MeanAction& mean_action) {
  const int n = env.num_agents();
  const size_t d = static_cast<size_t>(2 * n);
  const env::EnvConfig& c = env.config();
  constexpr double kVLow = 0.85, kVStep = 0.005, kVoltageScale = 0.05;  // s_V = (1 - V) / 0.05
  constexpr int kPoints = 61;
  // A learned policy computes in float32: a change of the action below kActionResolution is its
  // rounding, not a slope; read as one it turns an integrator's neutral eigenvalue 1 into
  // 1 + 1e-7, "unstable".
  constexpr double kActionResolution = 1e-5;
  std::vector<double> obs = env.observation(), prev(d), next(d);
  std::vector<double> steepest(d, 0.0);  // per action, signed, per pu of voltage
  for (int k = 0; k < kPoints; ++k) {
    for (int i = 0; i < n; ++i)
      obs[static_cast<size_t>(2 * i + 1)] = (1.0 - (kVLow + k * kVStep)) / kVoltageScale;
    mean_action(obs.data(), next.data());
    for (size_t a = 0; k > 0 && a < d; ++a) {
      const double change = next[a] - prev[a];
      const double slope = std::fabs(change) < kActionResolution ? 0.0 : change / kVStep;
      if (std::fabs(slope) > std::fabs(steepest[a])) steepest[a] = slope;
    }
    prev.swap(next);
  }
  // d(action)/d(s_P) at the present state, central differences.
  constexpr double kH = 1e-2;
  auto slope_of = [&](double up, double down) {
    return std::fabs(up - down) < kActionResolution ? 0.0 : (up - down) / (2 * kH);
  };
  std::vector<double> up = env.observation(), down = env.observation(), a_up(d), a_down(d);
  for (int i = 0; i < n; ++i) {
    up[static_cast<size_t>(2 * i)] += kH;
    down[static_cast<size_t>(2 * i)] -= kH;
  }
  mean_action(up.data(), a_up.data());
  mean_action(down.data(), a_down.data());
  LoopSlopes out(n);
  for (int i = 0; i < n; ++i) {
    const size_t p = static_cast<size_t>(2 * i), q = p + 1;
    // s_P = P / p_rated - 1: per pu of S it moves by S / p_rated.
    const double dsp = env.s_kva(i) / env.p_rated_kw(i);
    const double dap_dsp = slope_of(a_up[p], a_down[p]), daq_dsp = slope_of(a_up[q], a_down[q]);
    double* m = &out.memory[static_cast<size_t>(4 * i)];
    if (!c.q_only) {
      m[0] = 1.0 + c.dp_max_frac * dap_dsp * dsp;
      out.per_v[p] = c.dp_max_frac * steepest[p];
    }
    m[2] = c.q_only ? 0.0 : c.dq_max_frac * daq_dsp * dsp;
    m[3] = 1.0;
    out.per_v[q] = c.dq_max_frac * steepest[q];
  }
  return out;
}

namespace {
std::vector<double> column_sums(const std::vector<double>& m, int n) {
  std::vector<double> out(static_cast<size_t>(n), 0.0);
  const size_t nn = static_cast<size_t>(n);
  for (size_t i = 0; i < nn; ++i) {
    for (size_t j = 0; j < nn; ++j) out[j] += std::fabs(m[i * nn + j]);
  }
  return out;
}
}  // namespace

std::vector<double> q_column_sums(const env::VoltageSensitivities& x) {
  return column_sums(x.dv_dq, x.n);
}

std::vector<double> p_column_sums(const env::VoltageSensitivities& x) {
  return column_sums(x.dv_dp, x.n);
}

CertificateSummary summarize_certificate(std::vector<double> radii) {
  CertificateSummary out;
  out.episodes = static_cast<int>(radii.size());
  if (radii.empty()) {
    out.worst = out.median = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  std::sort(radii.begin(), radii.end());
  out.worst = radii.back();
  const size_t m = radii.size() / 2;
  out.median = radii.size() % 2 ? radii[m] : 0.5 * (radii[m - 1] + radii[m]);
  return out;
}

std::string describe(const CertificateSummary& c) {
  if (c.episodes == 0) return "not available (the controller is not a local feedback law)";
  char line[160];
  std::snprintf(line, sizeof line, "%s: rho worst %.3g, median %.3g over %d episode%s",
                c.stable() ? "stable" : "UNSTABLE", c.worst, c.median, c.episodes,
                c.episodes == 1 ? "" : "s");
  std::string out = line;
  if (!c.stable()) out += " (rho >= 1: the loop oscillates where its limits do not stop it)";
  return out;
}

}  // namespace gridrl::control
