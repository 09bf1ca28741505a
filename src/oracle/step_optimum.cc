#include "oracle/step_optimum.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/error.h"
#include "env/feeder_probe.h"
#include "oracle/linear_program.h"

namespace gridrl::oracle {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The least excess over the circle (fraction of S) a circle cut is added for.
constexpr double kCutViolation = 1e-12;

// The problem of one episode, fixed while the oracle works: limits and reward weights.
struct Limits {
  int n = 0;
  std::vector<double> s_kva, p_env_kw, solar_per_kw;
  bool q_only = false;
  double delta = 0;
};

Limits limits_of(const env::PvEnv& env) {
  Limits l;
  l.n = env.num_agents();
  l.q_only = env.config().q_only;
  l.delta = env.config().delta;
  for (int i = 0; i < l.n; ++i) {
    l.s_kva.push_back(env.s_kva(i));
    l.p_env_kw.push_back(env.p_env_kw(i));
    l.solar_per_kw.push_back(env.solar_term_per_kw(i));
  }
  return l;
}

// A point of the search: setpoints, and the exact power flow's voltages and reward there.
// The search maximizes `merit`: the reward with the band narrowed by the margin
// (OracleOptions::band_margin_pu); `reward` is the environment's own.
struct Point {
  std::vector<double> p_kw, q_kvar, v_pu;
  double reward = 0, merit = 0;
};

class Search {
 public:
  Search(env::PvEnv* env, const OracleOptions& o) : probe_(env), o_(o), l_(limits_of(*env)) {}

  StepOptimum run();

 private:
  bool evaluate(Point* x) {
    ++power_flows_;
    x->v_pu.resize(static_cast<size_t>(l_.n));
    if (!probe_.probe(x->p_kw.data(), x->q_kvar.data(), o_.probe_tolerance_pu, x->v_pu.data(),
                      &x->reward)) {
      return false;
    }
    const double band = l_.delta - o_.band_margin_pu;
    double sum = 0;
    for (size_t i = 0; i < x->v_pu.size(); ++i) {
      sum += env::voltage_term(x->v_pu[i], band) + l_.solar_per_kw[i] * x->p_kw[i];
    }
    x->merit = sum / l_.n;
    return true;
  }
  // dV_i / d(P_j / S_j) and dV_i / d(Q_j / S_j), by forward differences of the power flow.
  void sensitivities(const Point& x);
  void exact_sensitivities(const Point& x);
  void build_lp(const Point& x);
  void set_radius(const Point& x, double radius);
  // Solves the LP, adding tangent cuts of the circles its answer leaves. False if CLP fails.
  bool solve_lp(const Point& x);
  Point candidate(const Point& x) const;  // the LP's step, projected onto the limits
  double predicted_merit(const Point& x) const;
  double step_length() const;  // max |dx_i| / S_i of the LP's step

  env::FeederProbe probe_;
  OracleOptions o_;
  Limits l_;
  std::vector<double> dv_dp_, dv_dq_;  // [i * n + j]
  LinearProgram lp_;
  // A tangent cut of agent j's circle at angle a: cos a u_j + sin a w_j <= 1 - (cos a P_j + sin a
  // Q_j) / S_j. It holds at every x, so the cuts of one linearization are carried to the next
  // (with the new x's bound) and the last LP's basis fits the new LP: on 8500-Node CLP then
  // needs a few hundred pivots or fewer instead of the ~1,200 from a slack basis. Rows n.. of
  // the LP, in this order.
  struct Cut {
    int agent;
    double cos_a, sin_a;
  };
  std::vector<Cut> cuts_;
  void add_cut_rows(const Point& x, const std::vector<Cut>& cuts);
  long long power_flows_ = 0;
  // LP columns: u_j = dP_j / S_j (0 .. n-1), w_j = dQ_j / S_j (n .. 2n-1), and agent i's
  // voltage change split as dV_i = e_i + a_i - b_i (2n .. 5n-1): e_i within the band (free of
  // cost), a_i >= 0 above it and b_i >= 0 below it, each costing R_V's slope. Row i (0 .. n-1):
  // sum_j dV_i/dx_j x_j - e_i - a_i + b_i = 0. The LP puts as much as it can in e_i, so
  // a_i + b_i is V_i's distance from the band: one dense row per agent, where bounding an
  // excess variable from both sides of the band took two.
  int u(int j) const { return j; }
  int w(int j) const { return l_.n + j; }
  int within(int i) const { return 2 * l_.n + i; }
  int above(int i) const { return 3 * l_.n + i; }
  int columns() const { return 5 * l_.n; }
  int band_rows() const { return l_.n; }
};

void Search::sensitivities(const Point& x) {
  const size_t n = static_cast<size_t>(l_.n);
  if (o_.exact_sensitivities) {
    exact_sensitivities(x);
    return;
  }
  dv_dp_.assign(n * n, 0.0);
  dv_dq_.assign(n * n, 0.0);
  Point probe = x;
  for (size_t j = 0; j < n; ++j) {
    const double h = o_.sensitivity_step;
    for (int axis = 0; axis < 2; ++axis) {
      if (axis == 0 && (l_.q_only || l_.p_env_kw[j] <= 0)) continue;  // P is fixed
      double& value = axis == 0 ? probe.p_kw[j] : probe.q_kvar[j];
      const double saved = value;
      value += h * l_.s_kva[j];
      if (!evaluate(&probe)) throw Error("oracle: a sensitivity power flow did not converge");
      value = saved;
      std::vector<double>& m = axis == 0 ? dv_dp_ : dv_dq_;
      for (size_t i = 0; i < n; ++i) m[i * n + j] = (probe.v_pu[i] - x.v_pu[i]) / h;
    }
  }
}

void Search::exact_sensitivities(const Point& x) {
  const size_t n = static_cast<size_t>(l_.n);
  env::VoltageSensitivities s;
  std::vector<double> v(n);
  double reward = 0;
  ++power_flows_;
  if (!probe_.probe(x.p_kw.data(), x.q_kvar.data(), o_.probe_tolerance_pu, v.data(), &reward, &s)) {
    throw Error("oracle: the power flow of a linearization did not converge");
  }
  dv_dp_ = std::move(s.dv_dp);
  dv_dq_ = std::move(s.dv_dq);
  for (size_t j = 0; j < n; ++j) {
    if (!l_.q_only && l_.p_env_kw[j] > 0) continue;
    for (size_t i = 0; i < n; ++i) dv_dp_[i * n + j] = 0.0;  // P is fixed
  }
}

void Search::build_lp(const Point& x) {
  const int n = l_.n;
  const size_t nn = static_cast<size_t>(n);
  SparseColumns a;
  a.rows = band_rows();
  LpBounds b;
  std::vector<double> objective;
  for (int axis = 0; axis < 2; ++axis) {
    const std::vector<double>& m = axis == 0 ? dv_dp_ : dv_dq_;
    for (size_t j = 0; j < nn; ++j) {
      for (size_t i = 0; i < nn; ++i) {
        const double d = m[i * nn + j];
        if (d != 0) a.add_entry(static_cast<int>(i), d);
      }
      a.end_column();
      objective.push_back(axis == 0 ? l_.solar_per_kw[j] * l_.s_kva[j] / n : 0.0);
    }
  }
  const double band = l_.delta - o_.band_margin_pu;
  const double excess_slope = -1.0 / (env::kVoltageTermScalePu * n);  // R_V per pu outside
  for (const double sign : {-1.0, -1.0, 1.0}) {                       // e, a, b
    for (int i = 0; i < n; ++i) {
      a.add_entry(i, sign);
      a.end_column();
    }
  }
  objective.resize(static_cast<size_t>(columns()), excess_slope);
  std::fill(objective.begin() + within(0), objective.begin() + above(0), 0.0);
  b.col_lo.assign(static_cast<size_t>(columns()), 0.0);
  b.col_hi.assign(static_cast<size_t>(columns()), kInf);
  for (size_t i = 0; i < nn; ++i) {
    b.col_lo[static_cast<size_t>(within(static_cast<int>(i)))] = 1.0 - band - x.v_pu[i];
    b.col_hi[static_cast<size_t>(within(static_cast<int>(i)))] = 1.0 + band - x.v_pu[i];
  }
  b.row_lo.assign(nn, 0.0);
  b.row_hi.assign(nn, 0.0);
  // The last LP's basis, without the cuts it did not hold tight (their slacks basic).
  std::vector<unsigned char> basis = o_.carry_basis ? lp_.basis() : std::vector<unsigned char>{};
  std::vector<Cut> kept;
  if (!basis.empty()) {
    const size_t fixed = static_cast<size_t>(columns() + band_rows());
    size_t next = fixed;
    for (size_t k = 0; k < cuts_.size(); ++k) {
      if (lp_.row_is_basic(band_rows() + static_cast<int>(k))) continue;
      kept.push_back(cuts_[k]);
      basis[next++] = basis[fixed + k];
    }
    basis.resize(next);
  }
  lp_.load(a, b, objective);
  cuts_.clear();
  add_cut_rows(x, kept);
  lp_.set_basis(basis);
}

void Search::add_cut_rows(const Point& x, const std::vector<Cut>& cuts) {
  std::vector<int> starts{0}, column;
  std::vector<double> value, lo, hi;
  for (const Cut& cut : cuts) {
    const size_t k = static_cast<size_t>(cut.agent);
    const double s = l_.s_kva[k];
    column.insert(column.end(), {u(cut.agent), w(cut.agent)});
    value.insert(value.end(), {cut.cos_a, cut.sin_a});
    starts.push_back(static_cast<int>(column.size()));
    lo.push_back(-kInf);
    hi.push_back(1.0 - cut.cos_a * x.p_kw[k] / s - cut.sin_a * x.q_kvar[k] / s);
  }
  lp_.add_rows(starts, column, value, lo, hi);
  cuts_.insert(cuts_.end(), cuts.begin(), cuts.end());
}

// The box |dx_j| <= radius S_j, intersected with 0 <= P <= p_env and |Q| <= S.
void Search::set_radius(const Point& x, double radius) {
  for (size_t j = 0; j < static_cast<size_t>(l_.n); ++j) {
    const int jj = static_cast<int>(j);
    const double s = l_.s_kva[j];
    if (l_.q_only || l_.p_env_kw[j] <= 0) {
      lp_.set_column_bounds(u(jj), 0.0, 0.0);
    } else {
      lp_.set_column_bounds(u(jj), std::max(-radius, -x.p_kw[j] / s),
                            std::min(radius, (l_.p_env_kw[j] - x.p_kw[j]) / s));
    }
    lp_.set_column_bounds(w(jj), std::max(-radius, -1.0 - x.q_kvar[j] / s),
                          std::min(radius, 1.0 - x.q_kvar[j] / s));
  }
}

bool Search::solve_lp(const Point& x) {
  for (int round = 0; round < o_.max_cut_rounds; ++round) {
    if (!lp_.solve()) return false;
    const double* z = lp_.solution();
    std::vector<Cut> cuts;
    for (int j = 0; j < l_.n; ++j) {
      const size_t k = static_cast<size_t>(j);
      const double s = l_.s_kva[k];
      // Where this step puts the inverter, as a fraction of S. The cut is the circle's
      // tangent at the same angle, violated by |(p, q)| - 1.
      const double p = x.p_kw[k] / s + z[u(j)], q = x.q_kvar[k] / s + z[w(j)];
      if (std::hypot(p, q) <= 1.0 + kCutViolation) continue;
      const double angle = std::atan2(q, p);
      cuts.push_back({j, std::cos(angle), std::sin(angle)});
    }
    if (cuts.empty()) return true;
    // Cuts violated by less than CLP's feasibility tolerance leave its answer as it was: then
    // more rounds would only repeat it.
    if (round > 0 && lp_.last_iterations() == 0) return true;
    add_cut_rows(x, cuts);
  }
  return true;  // what is left outside the circle, the projection takes in
}

Point Search::candidate(const Point& x) const {
  const double* z = lp_.solution();
  Point y;
  y.p_kw.resize(static_cast<size_t>(l_.n));
  y.q_kvar.resize(static_cast<size_t>(l_.n));
  for (int j = 0; j < l_.n; ++j) {
    const size_t k = static_cast<size_t>(j);
    const double s = l_.s_kva[k];
    // The environment's projection (pv_env.cc apply_setpoints): P first, then Q.
    const double p = std::clamp(x.p_kw[k] + s * z[u(j)], 0.0, l_.p_env_kw[k]);
    const double q_max = std::sqrt(std::max(0.0, s * s - p * p));
    y.p_kw[k] = l_.q_only ? l_.p_env_kw[k] : p;
    y.q_kvar[k] = std::clamp(x.q_kvar[k] + s * z[w(j)], -q_max, q_max);
  }
  return y;
}

// The merit the linearized problem gives the LP's step: its objective is the change of the
// solar terms and the whole voltage terms, so the solar terms at x are added back.
double Search::predicted_merit(const Point& x) const {
  double solar = 0;
  for (size_t j = 0; j < static_cast<size_t>(l_.n); ++j) solar += l_.solar_per_kw[j] * x.p_kw[j];
  return lp_.objective_value() + solar / l_.n;
}

double Search::step_length() const {
  const double* z = lp_.solution();
  double m = 0;
  for (int c = 0; c < 2 * l_.n; ++c) m = std::max(m, std::fabs(z[c]));
  return m;
}

StepOptimum Search::run() {
  StepOptimum out;
  Point x;  // MPPT at unity power factor: where every episode starts
  x.p_kw = l_.p_env_kw;
  x.q_kvar.assign(static_cast<size_t>(l_.n), 0.0);
  if (!evaluate(&x)) throw Error("oracle: the power flow at MPPT did not converge");
  out.start_reward = x.reward;
  double radius = o_.initial_radius;
  bool fresh = false;  // sensitivities and LP of the present x
  out.stop_reason = "iteration limit";
  while (out.iterations < o_.max_iterations) {
    if (!fresh) {
      sensitivities(x);
      build_lp(x);
      fresh = true;
    }
    set_radius(x, radius);
    ++out.iterations;
    if (!solve_lp(x)) {
      out.stop_reason = "the linear program failed";
      break;
    }
    const double gain = predicted_merit(x) - x.merit;
    if (gain <= o_.stationarity_gain) {
      out.stationary = true;
      out.stop_reason = "stationary";
      break;
    }
    const double length = step_length();
    Point y = candidate(x);
    const bool solved = evaluate(&y);
    const double ratio = solved ? (y.merit - x.merit) / gain : -1.0;
    if (ratio >= 0.1) {
      x = std::move(y);
      fresh = false;
      ++out.accepted;
      if (ratio > 0.75 && length >= 0.9 * radius) radius = std::min(2 * radius, o_.max_radius);
      if (ratio < 0.25) radius = 0.5 * length;
    } else {
      // The LP meets the trust region to its tolerance only: a step longer than the radius
      // says the radius is below what it resolves.
      if (length > radius * (1 + 1e-6)) {
        out.stop_reason = "trust region below the LP's tolerance";
        break;
      }
      radius = 0.25 * length;
      if (radius < o_.min_radius) {
        out.stop_reason = "trust region below its minimum";
        break;
      }
    }
  }
  out.p_kw = x.p_kw;
  out.q_kvar = x.q_kvar;
  out.v_pu = x.v_pu;
  out.reward = x.reward;
  out.power_flows = power_flows_;
  return out;
}

}  // namespace

StepOptimum optimize_step(env::PvEnv* env, const OracleOptions& options) {
  return Search(env, options).run();
}

}  // namespace gridrl::oracle
