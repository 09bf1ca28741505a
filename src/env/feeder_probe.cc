#include "env/feeder_probe.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"
#include "powerflow/linearization.h"

namespace gridrl::env {

bool FeederProbe::probe(const double* p_kw, const double* q_kvar, double tolerance, double* v_pu,
                        double* reward, VoltageSensitivities* sensitivities) {
  const std::vector<Agent>& agents = env_->agents();
  powerflow::PowerFlow& pf = env_->powerflow();
  saved_voltages_ = pf.voltages();  // restored below: the next step starts where it would have
  powerflow::SolveOptions options = env_->solve_options();
  options.tolerance = tolerance;
  options.max_iterations = std::max(options.max_iterations, kProbeMaxIterations);
  for (size_t i = 0; i < agents.size(); ++i) {
    pf.set_injection_power(agents[i].pv_injection, -p_kw[i], -q_kvar[i]);
  }
  bool ok = pf.solve(options).converged();
  double sum = 0;
  for (size_t i = 0; ok && i < agents.size(); ++i) {
    const double v = measure_voltage_pu(pf, agents[i]);
    ok = std::isfinite(v);
    v_pu[i] = v;
    sum += voltage_term(v, env_->config().delta) + agents[i].mu * (p_kw[i] / agents[i].p_rated_kw);
  }
  if (ok && sensitivities != nullptr) linearize(sensitivities);
  for (size_t i = 0; i < agents.size(); ++i) {
    pf.set_injection_power(agents[i].pv_injection, -env_->p_kw(static_cast<int>(i)),
                           -env_->q_kvar(static_cast<int>(i)));
  }
  pf.mutable_voltages() = saved_voltages_;
  if (ok) *reward = sum / static_cast<double>(agents.size());
  return ok;
}

std::vector<double> FeederProbe::voltage_sensitivity() {
  const std::vector<Agent>& agents = env_->agents();
  powerflow::PowerFlow& pf = env_->powerflow();
  const size_t n = agents.size();
  std::vector<double> m(n * n, 0.0);
  constexpr double kProbe = 0.01;  // of S_i: small enough to be linear, large against 1e-4
  powerflow::SolveOptions tight = env_->solve_options();
  tight.tolerance = std::min(tight.tolerance, 1e-9);
  auto solve = [&](const char* what) {
    if (!pf.solve(tight).converged()) throw Error(std::string("voltage sensitivity: ") + what);
  };
  solve("the present state does not solve");
  const std::vector<double> base = [&] {
    std::vector<double> v(n);
    for (size_t j = 0; j < n; ++j) v[j] = measure_voltage_pu(pf, agents[j]);
    return v;
  }();
  for (size_t i = 0; i < n; ++i) {
    const double dq = kProbe * agents[i].s_kva;
    const int a = static_cast<int>(i);
    pf.set_injection_power(agents[i].pv_injection, -env_->p_kw(a), -(env_->q_kvar(a) + dq));
    solve("a probe's power flow failed");
    for (size_t j = 0; j < n; ++j) {
      m[i * n + j] = (measure_voltage_pu(pf, agents[j]) - base[j]) / kProbe;
    }
    pf.set_injection_power(agents[i].pv_injection, -env_->p_kw(a), -env_->q_kvar(a));
  }
  solve("the present state does not solve");
  return m;
}

VoltageSensitivities FeederProbe::sensitivities_now() {
  VoltageSensitivities out;
  const size_t n = env_->agents().size();
  std::vector<double> v(n);
  double reward = 0;
  std::vector<double> p(n), q(n);
  for (size_t i = 0; i < n; ++i) {
    p[i] = env_->p_kw(static_cast<int>(i));
    q[i] = env_->q_kvar(static_cast<int>(i));
  }
  if (!probe(p.data(), q.data(), 1e-10, v.data(), &reward, &out)) {
    throw Error("voltage sensitivities: the present state does not solve to 1e-10 pu");
  }
  return out;
}

void FeederProbe::linearize(VoltageSensitivities* out) const {
  const std::vector<Agent>& agents = env_->agents();
  const powerflow::PowerFlow& pf = env_->powerflow();
  const powerflow::Linearization lin(pf);
  const size_t n = agents.size();
  const size_t dim = static_cast<size_t>(lin.dimension());
  out->n = static_cast<int>(n);
  out->dv_dp.assign(n * n, 0.0);
  out->dv_dq.assign(n * n, 0.0);
  constexpr size_t kBatch = 32;  // adjoints per transpose solve: a few MB on 8500-Node
  std::vector<double> g;
  for (size_t first = 0; first < n; first += kBatch) {
    const size_t count = std::min(kBatch, n - first);
    g.assign(count * dim, 0.0);
    for (size_t r = 0; r < count; ++r) add_measure_gradient(pf, agents[first + r], &g[r * dim]);
    lin.adjoints(g.data(), static_cast<int>(count));
    for (size_t r = 0; r < count; ++r) {
      const size_t i = first + r;
      for (size_t j = 0; j < n; ++j) {
        double per_kw = 0, per_kvar = 0;  // of consumption: the inverter injects -P, -Q
        lin.injection_derivatives(&g[r * dim], agents[j].pv_injection, &per_kw, &per_kvar);
        out->dv_dp[i * n + j] = -per_kw * agents[j].s_kva;
        out->dv_dq[i * n + j] = -per_kvar * agents[j].s_kva;
      }
    }
  }
}

}  // namespace gridrl::env
