#include "powerflow/solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "common/error.h"
#include "model/pv_output.h"

namespace gridrl::powerflow {
namespace {

// The conductor a shunt device's phase branch `b` returns by (OpenDSS's
// StickCurrInTerminalArray): the neutral, after the phases, for wye; the next phase for delta.
int return_conductor(const model::ShuntDevice& d, int conductors, int b) {
  return d.conn == model::Connection::kWye ? d.phases : (b + 1) % conductors;
}

// One branch per phase, from the phase's node to its return conductor's.
void connect_branches(const model::ShuntDevice& d, const std::vector<int>& nodes, Injection* inj) {
  const int nc = static_cast<int>(nodes.size());
  inj->branches = d.phases;
  for (int b = 0; b < d.phases; ++b) {
    inj->from[static_cast<size_t>(b)] = nodes[static_cast<size_t>(b)];
    inj->to[static_cast<size_t>(b)] = nodes[static_cast<size_t>(return_conductor(d, nc, b))];
  }
}

}  // namespace

bool SolveOptions::IsValid(std::string* error) const {
  if (!(tolerance > 0)) {
    *error = "tolerance must be positive";
    return false;
  }
  if (max_iterations < 1 || min_iterations < 1) {
    *error = "iteration limits must be >= 1";
    return false;
  }
  if (acceleration_depth < 0 || acceleration_depth > AndersonMixer::kMaxDepth) {
    *error = "acceleration_depth must be in [0, " + std::to_string(AndersonMixer::kMaxDepth) + "]";
    return false;
  }
  return true;
}

void AndersonMixer::reset(size_t dim, int depth) {
  if (dim != dim_ || depth > depth_) {
    dim_ = dim;
    df_.assign(dim * static_cast<size_t>(depth), 0.0);
    dg_.assign(dim * static_cast<size_t>(depth), 0.0);
    f_prev_.assign(dim, 0.0);
    g_prev_.assign(dim, 0.0);
  }
  depth_ = depth;
  count_ = head_ = 0;
  have_prev_ = false;
}

// Records dF = f - f_prev, dG = g - g_prev in the oldest slot and updates the Gram matrix
// row/column of that slot.
void AndersonMixer::push(const double* x, const double* g) {
  double* fp = f_prev_.data();
  double* gp = g_prev_.data();
  if (have_prev_) {
    double* df = df_.data() + static_cast<size_t>(head_) * dim_;
    double* dg = dg_.data() + static_cast<size_t>(head_) * dim_;
    for (size_t i = 0; i < dim_; ++i) {
      const double f = g[i] - x[i];
      df[i] = f - fp[i];
      dg[i] = g[i] - gp[i];
      fp[i] = f;
      gp[i] = g[i];
    }
    count_ = std::min(count_ + 1, depth_);
    // One pass per slot gives both its Gram entry with the new column and dF_s . f.
    for (int s = 0; s < count_; ++s) {
      const double* other = df_.data() + static_cast<size_t>(s) * dim_;
      double dot = 0, rhs = 0;
      for (size_t i = 0; i < dim_; ++i) {
        dot += df[i] * other[i];
        rhs += other[i] * fp[i];
      }
      gram_[head_][s] = gram_[s][head_] = dot;
      rhs_dot_[s] = rhs;
    }
    head_ = (head_ + 1) % depth_;
  } else {
    for (size_t i = 0; i < dim_; ++i) {
      fp[i] = g[i] - x[i];
      gp[i] = g[i];
    }
    have_prev_ = true;
  }
}

// gamma = (dF^T dF)^-1 dF^T f by Gaussian elimination with partial pivoting on a copy of the
// Gram matrix, with a tiny ridge against exactly dependent columns. False if it breaks down.
bool AndersonMixer::solve_gamma() {
  const int m = count_;
  double a[kMaxDepth][kMaxDepth + 1];
  double trace = 0;
  for (int r = 0; r < m; ++r) trace += gram_[r][r];
  for (int r = 0; r < m; ++r) {
    for (int c = 0; c < m; ++c) a[r][c] = gram_[r][c];
    a[r][r] += 1e-12 * trace;
    a[r][m] = rhs_dot_[r];
  }
  for (int c = 0; c < m; ++c) {
    int piv = c;
    for (int r = c + 1; r < m; ++r) {
      if (std::fabs(a[r][c]) > std::fabs(a[piv][c])) piv = r;
    }
    if (!(std::fabs(a[piv][c]) > 0)) return false;
    if (piv != c) std::swap(a[piv], a[c]);
    for (int r = c + 1; r < m; ++r) {
      const double q = a[r][c] / a[c][c];
      for (int k = c; k <= m; ++k) a[r][k] -= q * a[c][k];
    }
  }
  for (int r = m - 1; r >= 0; --r) {
    double v = a[r][m];
    for (int k = r + 1; k < m; ++k) v -= a[r][k] * gamma_[k];
    gamma_[r] = v / a[r][r];
    if (!std::isfinite(gamma_[r])) return false;
  }
  return true;
}

bool AndersonMixer::mix(double* x, const double* g) {
  if (depth_ == 0) return false;
  push(x, g);
  if (count_ == 0 || !solve_gamma()) return false;
  const double* dg0 = dg_.data();
  for (size_t i = 0; i < dim_; ++i) x[i] = g[i] - gamma_[0] * dg0[i];
  for (int s = 1; s < count_; ++s) {
    const double* dg = dg_.data() + static_cast<size_t>(s) * dim_;
    const double gs = gamma_[s];
    for (size_t i = 0; i < dim_; ++i) x[i] -= gs * dg[i];
  }
  return true;
}

std::string SolveSummary::report() const {
  std::ostringstream out;
  switch (status) {
    case SolveStatus::kConverged:
      out << "converged";
      break;
    case SolveStatus::kMaxIterations:
      out << "NOT converged (iteration limit)";
      break;
    case SolveStatus::kSingular:
      out << "FAILED (singular admittance matrix)";
      break;
    case SolveStatus::kDiverged:
      out << "FAILED (diverged)";
      break;
  }
  out << " after " << iterations << " iterations, max |dV| " << max_change_pu << " pu";
  return out.str();
}

PowerFlow::PowerFlow(model::Circuit& circuit) : circuit_(circuit), network_(circuit) {
  const int n = network_.num_nodes();
  vbase_.assign(static_cast<size_t>(n), 0.0);
  for (const BusInfo& bus : network_.buses()) {
    for (int node : bus.nodes) vbase_[static_cast<size_t>(node)] = bus.kv_base_ln * 1000.0;
  }
  load_to_injection_.assign(circuit.loads.size(), -1);
  for (size_t k = 0; k < circuit.loads.size(); ++k) {
    const model::Load& load = circuit.loads.items()[k];
    if (!load.enabled) continue;
    load_to_injection_[k] = static_cast<int>(injections_.size());
    injections_.push_back(
        make_load_injection(load, network_.element_nodes(model::ElementClass::kLoad, k)));
  }
  pv_to_injection_.assign(circuit.pvsystems.size(), -1);
  for (size_t k = 0; k < circuit.pvsystems.size(); ++k) {
    const model::PVSystem& pv = circuit.pvsystems.items()[k];
    if (!pv.enabled) continue;
    const std::vector<int> nodes = network_.element_nodes(model::ElementClass::kPVSystem, k);
    Injection inj;
    inj.interpolate_low = false;
    inj.model = pv.model == 2 ? 2 : 1;
    inj.vminpu = pv.vminpu;
    inj.vmaxpu = pv.vmaxpu;
    const bool delta = pv.conn == model::Connection::kDelta;
    connect_branches(pv, nodes, &inj);
    const double vb_ln =
        (pv.phases == 2 || pv.phases == 3) ? pv.kv * 1000.0 / std::sqrt(3.0) : pv.kv * 1000.0;
    inj.vbase_v = delta && (pv.phases == 2 || pv.phases == 3) ? vb_ln * std::sqrt(3.0) : vb_ln;
    // The snapshot output from the present inverter state (model/pv_output.h); a time-mode
    // run replaces it at every step, a snapshot Solve re-evaluates it (apply_pv_snapshot).
    model::check_pv_inputs(pv, circuit, model::SolveMode::kSnapshot);
    const model::PvOutput out = model::pv_output(
        pv, circuit, model::pv_conditions(pv, circuit, model::SolveMode::kSnapshot, 0));
    inj.set_power(-out.p_kw, -out.q_kvar);
    pv_to_injection_[k] = static_cast<int>(injections_.size());
    injections_.push_back(inj);
  }
  inv_vbase_.resize(vbase_.size());
  for (size_t i = 0; i < vbase_.size(); ++i) {
    inv_vbase_[i] = vbase_[i] > 0 ? 1.0 / vbase_[i] : 0.0;
    if (!(vbase_[i] > 0)) no_base_nodes_.push_back(static_cast<int>(i));
  }
  rebuild_branch_kernels();
  v_.assign(static_cast<size_t>(n), cplx(0, 0));
  rhs_.assign(static_cast<size_t>(n), cplx(0, 0));
  vmag_prev_.assign(static_cast<size_t>(n), 0.0);
  lu_.analyze(n, network_.col_ptr(), network_.row_idx());
  reinitialize();
}

void PowerFlow::reinitialize() {
  refactor_if_needed();
  // Initial voltages: one direct solve with the sources only (OpenDSS SolveYDirect).
  std::copy(network_.source_currents().begin(), network_.source_currents().end(), v_.begin());
  lu_.solve(v_.data());
  for (size_t i = 0; i < v_.size(); ++i) vmag_prev_[i] = std::abs(v_[i]);
}

Injection PowerFlow::make_load_injection(const model::Load& load,
                                         const std::vector<int>& nodes) const {
  Injection inj;
  inj.model = load.model;
  inj.vbase_v = Network::load_vbase_v(load);
  inj.vminpu = load.vminpu;
  inj.vmaxpu = load.vmaxpu;
  inj.vlowpu = load.vlowpu;
  inj.cvr_watts = load.cvr_watts;
  inj.cvr_vars = load.cvr_vars;
  connect_branches(load, nodes, &inj);
  const double factor = model::load_nominal_factor(circuit_, load);
  inj.y_in_matrix = Network::load_branch_admittance(load, factor);
  double kw = 0, kvar = 0;
  model::load_kw_kvar(load, &kw, &kvar);
  inj.set_power(kw * factor, kvar * factor);
  return inj;
}

int PowerFlow::add_injection_like_load(size_t load_index) {
  const model::Load& load = circuit_.loads.items().at(load_index);
  Injection inj =
      make_load_injection(load, network_.element_nodes(model::ElementClass::kLoad, load_index));
  inj.model = 1;
  inj.y_in_matrix = cplx(0, 0);
  inj.set_power(0, 0);
  injections_.push_back(inj);
  // Only the new injection's kernels and nodes: a full rebuild per added injection made
  // adding one PV per load quadratic (1,177 of them on 8500-Node).
  const int k = static_cast<int>(injections_.size()) - 1;
  append_branch_kernels(k);
  index_injection_nodes(static_cast<size_t>(first_kernel_.back()));
  return k;
}

int PowerFlow::load_injection(size_t load_index) const { return load_to_injection_.at(load_index); }
int PowerFlow::pv_injection(size_t pv_index) const { return pv_to_injection_.at(pv_index); }

void PowerFlow::set_injection_power(int k, double p_kw, double q_kvar) {
  injections_[static_cast<size_t>(k)].set_power(p_kw, q_kvar);
  update_branch_kernels(k);
}

void PowerFlow::rebuild_branch_kernels() {
  kernels_.clear();
  first_kernel_.clear();
  for (size_t k = 0; k < injections_.size(); ++k) append_branch_kernels(static_cast<int>(k));
  injection_nodes_.clear();
  index_injection_nodes(0);
}

// Adds the nodes of kernels_[first...] to the sorted set of nodes the injections touch (what
// Anderson mixing iterates on) and sizes the mixer's vectors to it.
void PowerFlow::index_injection_nodes(size_t first) {
  for (size_t b = first; b < kernels_.size(); ++b) {
    for (int node : {kernels_[b].from, kernels_[b].to}) {
      const auto at = std::lower_bound(injection_nodes_.begin(), injection_nodes_.end(), node);
      if (node >= 0 && (at == injection_nodes_.end() || *at != node)) {
        injection_nodes_.insert(at, node);
      }
    }
  }
  mix_x_.assign(2 * injection_nodes_.size(), 0.0);
  mix_g_.assign(2 * injection_nodes_.size(), 0.0);
}

void PowerFlow::append_branch_kernels(int k) {
  const Injection& inj = injections_[static_cast<size_t>(k)];
  first_kernel_.push_back(static_cast<int>(kernels_.size()));
  for (int b = 0; b < inj.branches; ++b) {
    BranchKernel kb;
    kb.from = inj.from[static_cast<size_t>(b)];
    kb.to = inj.to[static_cast<size_t>(b)];
    kb.injection = k;
    kernels_.push_back(kb);
  }
  update_branch_kernels(k);
}

void PowerFlow::update_branch_kernels(int k) {
  const Injection& inj = injections_[static_cast<size_t>(k)];
  // The band where Injection::current() returns conj(S / V): loads need |V| above both
  // vlowpu and vminpu, PV systems only above vminpu; both at most vmaxpu.
  const double v95 = inj.vminpu * inj.vbase_v;
  const double lo = inj.interpolate_low ? std::max(v95, inj.vlowpu * inj.vbase_v) : v95;
  const double hi = inj.vmaxpu * inj.vbase_v;
  const bool has_pq_band = inj.model == 1;
  for (int b = 0; b < inj.branches; ++b) {
    BranchKernel& kb = kernels_[static_cast<size_t>(first_kernel_[static_cast<size_t>(k)] + b)];
    kb.y_re = inj.y_in_matrix.real();
    kb.y_im = inj.y_in_matrix.imag();
    kb.p_w = inj.p_w;
    kb.q_var = inj.q_var;
    kb.lo2 = has_pq_band ? lo * lo : std::numeric_limits<double>::infinity();
    kb.hi2 = hi * hi;
  }
}

double PowerFlow::injection_p_kw(int k) const {
  const Injection& inj = injections_[static_cast<size_t>(k)];
  return inj.p_w * inj.branches / 1000.0;
}

double PowerFlow::injection_q_kvar(int k) const {
  const Injection& inj = injections_[static_cast<size_t>(k)];
  return inj.q_var * inj.branches / 1000.0;
}

double PowerFlow::vmag_pu(int node) const {
  const double vb = vbase_[static_cast<size_t>(node)];
  return vb > 0 ? std::abs(v_[static_cast<size_t>(node)]) / vb : 0.0;
}

void PowerFlow::refactor_if_needed() {
  if (!needs_factor_) return;
  // Only the columns reassemble() recomputes can differ from the values factored last.
  bool only_changed_columns = false;
  if (factor_reuse_) {  // the first time: all of Y
    only_changed_columns = network_.reassemble(changed_primitives_, &y_values_, &changed_columns_);
  } else {
    network_.assemble(&y_values_);
  }
  changed_primitives_.clear();
  ++factorizations_;
  if (!lu_.factor(y_values_, only_changed_columns ? &changed_columns_ : nullptr)) {
    throw Error(
        "the admittance matrix is singular: some node is isolated or floating (check "
        "for buses connected to nothing but open or delta windings)");
  }
  factored_columns_ += lu_.columns_refactored();
  needs_factor_ = false;
}

void PowerFlow::refresh_primitive(model::ElementClass cls, size_t index) {
  const int p = network_.primitive_of(cls, index);
  if (p < 0) return;
  switch (cls) {
    case model::ElementClass::kTransformer:
      network_.update_primitive(static_cast<size_t>(p),
                                transformer_yprim(circuit_.transformers.items()[index], true));
      break;
    case model::ElementClass::kCapacitor:
      network_.update_primitive(
          static_cast<size_t>(p),
          capacitor_yprim(circuit_.capacitors.items()[index], circuit_.base_frequency_hz));
      break;
    default:
      throw Error("internal: refresh_primitive supports transformers and capacitors");
  }
  changed_primitives_.push_back(static_cast<size_t>(p));
  needs_factor_ = true;
}

void PowerFlow::set_factor_reuse(bool on) {
  factor_reuse_ = on;
  lu_.set_reuse_structure(on);
}

// Adds every branch's compensation current  y_in_Y * V - I(V)  to `current`.
// Fast path (constant PQ in its band): I = conj(S / V) = conj(S) V / |V|^2, so
// comp = (y_in - conj(S) / |V|^2) V: one real division, no hypot and no complex division
// (__divdc3). The band test compares |V|^2 with the squared limits, which decides exactly as
// Injection::current's |V| comparisons except within an ulp of a band edge.
// With the hypot-free convergence test this took the Iowa 240 step from ~47 to ~30 us (perf
// showed hypot 15%, __divdc3 3%, Injection::current 4% before); see docs/benchmarks.md.
void PowerFlow::add_compensation(std::vector<cplx>* current) const {
  cplx* rhs = current->data();
  const cplx* v = v_.data();
  for (const BranchKernel& kb : kernels_) {
    const cplx vb = (kb.from >= 0 ? v[kb.from] : cplx(0, 0)) - (kb.to >= 0 ? v[kb.to] : cplx(0, 0));
    const double vr = vb.real(), vi = vb.imag();
    const double x2 = vr * vr + vi * vi;
    cplx comp;
    if (x2 > kb.lo2 && x2 <= kb.hi2) {
      const double inv = 1.0 / x2;
      const double gr = kb.y_re - kb.p_w * inv, gi = kb.y_im + kb.q_var * inv;
      comp = cplx(gr * vr - gi * vi, gr * vi + gi * vr);
    } else {
      const Injection& inj = injections_[static_cast<size_t>(kb.injection)];
      comp = inj.y_in_matrix * vb - inj.current(vb);
    }
    if (kb.from >= 0) rhs[kb.from] += comp;
    if (kb.to >= 0) rhs[kb.to] -= comp;
  }
}

// OpenDSS's convergence measure, max_i | |V_i| - |V_i,prev| | / Vbase_i (relative change
// where a node has no base), and records |V_new| for the next iteration. |V| as
// sqrt(re^2 + im^2) rather than std::abs (a hypot call, 15% of a step before); and a
// multiplication by 1/Vbase instead of a division. The few nodes without a base are done first
// (their 1/Vbase is 0, so the main loop adds nothing for them), which leaves the main loop
// branch-free: with SSE2 it does two nodes per instruction (GCC does not vectorize std::sqrt
// under -fmath-errno). Bitwise the same measure; 8500-Node: 11% of a step before.
double PowerFlow::convergence_measure(const std::vector<cplx>& v_new, bool* finite) {
  const size_t n = v_new.size();
  const double* vn = reinterpret_cast<const double*>(v_new.data());
  double* prev = vmag_prev_.data();
  const double* inv_vb = inv_vbase_.data();
  double max_change = 0;
  for (int node : no_base_nodes_) {
    const size_t i = static_cast<size_t>(node);
    const double mag = std::sqrt(vn[2 * i] * vn[2 * i] + vn[2 * i + 1] * vn[2 * i + 1]);
    max_change = std::max(max_change, mag != 0 ? std::fabs(1.0 - prev[i] / mag) : 0.0);
  }
  bool ok = true;
  size_t i = 0;
#ifdef __SSE2__
  const __m128d abs_mask = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffff));
  const __m128d huge = _mm_set1_pd(std::numeric_limits<double>::max());
  __m128d vmax = _mm_setzero_pd(), vok = _mm_castsi128_pd(_mm_set1_epi64x(-1));
  for (; i + 2 <= n; i += 2) {
    const __m128d a = _mm_loadu_pd(vn + 2 * i), b = _mm_loadu_pd(vn + 2 * i + 2);
    const __m128d re = _mm_unpacklo_pd(a, b), im = _mm_unpackhi_pd(a, b);
    const __m128d mag = _mm_sqrt_pd(_mm_add_pd(_mm_mul_pd(re, re), _mm_mul_pd(im, im)));
    vok = _mm_and_pd(vok, _mm_cmple_pd(mag, huge));  // false for inf and NaN
    const __m128d diff = _mm_and_pd(_mm_sub_pd(mag, _mm_loadu_pd(prev + i)), abs_mask);
    vmax = _mm_max_pd(vmax, _mm_mul_pd(diff, _mm_loadu_pd(inv_vb + i)));
    _mm_storeu_pd(prev + i, mag);
  }
  double lanes[2];
  _mm_storeu_pd(lanes, vmax);
  max_change = std::max(max_change, std::max(lanes[0], lanes[1]));
  ok = _mm_movemask_pd(vok) == 3;
#endif
  for (; i < n; ++i) {
    const double re = vn[2 * i], im = vn[2 * i + 1];
    const double mag = std::sqrt(re * re + im * im);
    ok &= mag <= std::numeric_limits<double>::max();
    max_change = std::max(max_change, std::fabs(mag - prev[i]) * inv_vb[i]);
    prev[i] = mag;
  }
  *finite = ok;
  return max_change;
}

// Anderson step on the injection nodes S. The map G(V) = Y^-1 (I_src + comp(V)) reads V only
// at S, so the mix is done there; every other node takes G's output as in the plain iteration.
// The next convergence test then compares |G(x)| with |x|: at S the residual of the mixed
// iterate, elsewhere the change between successive solves, exactly OpenDSS's test when no mix
// happens. Called with v_ = x and rhs_ = G(x); leaves v_ = the next iterate. False: no mix
// (no history yet), v_ and rhs_ untouched.
bool PowerFlow::accelerate() {
  const size_t m = injection_nodes_.size();
  for (size_t s = 0; s < m; ++s) {
    const size_t i = static_cast<size_t>(injection_nodes_[s]);
    mix_x_[2 * s] = v_[i].real();
    mix_x_[2 * s + 1] = v_[i].imag();
    mix_g_[2 * s] = rhs_[i].real();
    mix_g_[2 * s + 1] = rhs_[i].imag();
  }
  if (!mixer_.mix(mix_x_.data(), mix_g_.data())) return false;
  v_.swap(rhs_);  // vmag_prev_ = |G(x)| already (convergence_measure)
  for (size_t s = 0; s < m; ++s) {
    const size_t i = static_cast<size_t>(injection_nodes_[s]);
    const double re = mix_x_[2 * s], im = mix_x_[2 * s + 1];
    v_[i] = cplx(re, im);
    vmag_prev_[i] = std::sqrt(re * re + im * im);
  }
  return true;
}

void PowerFlow::begin_solve(const SolveOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw Error("power-flow options: " + why);
  refactor_if_needed();
  run_ =
      SolveRun{options, SolveSummary{}, 0, options.acceleration && options.acceleration_depth > 0};
  if (run_.mix) mixer_.reset(2 * injection_nodes_.size(), options.acceleration_depth);
}

cplx* PowerFlow::next_rhs() {
  const std::vector<cplx>& source = network_.source_currents();
  std::copy(source.begin(), source.end(), rhs_.begin());
  add_compensation(&rhs_);
  ++run_.iteration;
  return rhs_.data();
}

bool PowerFlow::end_iteration() {
  const SolveOptions& options = run_.options;
  const int it = run_.iteration;
  SolveSummary& summary = run_.summary;
  bool finite = true;
  const double max_change = convergence_measure(rhs_, &finite);
  summary.iterations = it;
  summary.max_change_pu = max_change;
  if (!finite || max_change > 1e6) {
    summary.status = SolveStatus::kDiverged;
    return true;  // voltages keep the last finite iterate
  }
  const bool done = max_change <= options.tolerance && it >= options.min_iterations;
  if (!done && run_.mix && it < options.max_iterations && it >= options.acceleration_from - 1 &&
      accelerate()) {
    return false;
  }
  v_.swap(rhs_);
  if (done) {
    summary.status = SolveStatus::kConverged;
    return true;
  }
  summary.status = SolveStatus::kMaxIterations;
  return it >= options.max_iterations;
}

SolveSummary PowerFlow::solve(const SolveOptions& options) {
  begin_solve(options);
  do {
    lu_.solve(next_rhs());
  } while (!end_iteration());
  return run_.summary;
}

std::vector<cplx> PowerFlow::terminal_currents(model::ElementClass cls, size_t index) const {
  const int p = network_.primitive_of(cls, index);
  if (p < 0) return {};
  const Primitive& prim = network_.primitives()[static_cast<size_t>(p)];
  const size_t m = prim.nodes.size();
  CVector vt(static_cast<long>(m));
  for (size_t k = 0; k < m; ++k) {
    vt(static_cast<long>(k)) =
        prim.nodes[k] >= 0 ? v_[static_cast<size_t>(prim.nodes[k])] : cplx(0, 0);
  }
  const CVector i = prim.y * vt;
  std::vector<cplx> out(m);
  for (size_t k = 0; k < m; ++k) out[k] = i(static_cast<long>(k));
  if (cls == model::ElementClass::kVsource) {
    // Subtract the Norton source: current into the source terminals from the network.
    CVector vs;
    vsource_yprim(circuit_.vsources.items()[index], &vs);
    CVector full = CVector::Zero(static_cast<long>(m));
    full.head(vs.size()) = vs;
    const CVector inj = prim.y * full;
    for (size_t k = 0; k < m; ++k) out[k] -= inj(static_cast<long>(k));
  }
  return out;
}

std::vector<cplx> PowerFlow::shunt_terminal_currents(model::ElementClass cls, size_t index) const {
  const bool load = cls == model::ElementClass::kLoad;
  if (!load && cls != model::ElementClass::kPVSystem) {
    throw Error("internal: shunt_terminal_currents is for loads and PV systems");
  }
  const int k = load ? load_injection(index) : pv_injection(index);
  if (k < 0) return {};
  const model::ShuntDevice& d =
      load ? static_cast<const model::ShuntDevice&>(circuit_.loads.items()[index])
           : circuit_.pvsystems.items()[index];
  const Injection& inj = injections_[static_cast<size_t>(k)];
  const std::vector<int> nodes = network_.element_nodes(cls, index);
  const int nc = static_cast<int>(nodes.size());
  std::vector<cplx> out(nodes.size(), cplx(0, 0));
  for (int b = 0; b < inj.branches; ++b) {
    const cplx i = inj.current(branch_voltage(inj, b));
    out[static_cast<size_t>(b)] += i;
    out[static_cast<size_t>(return_conductor(d, nc, b))] -= i;
  }
  return out;
}

cplx PowerFlow::source_power_kva() const {
  cplx total(0, 0);
  for (size_t k = 0; k < circuit_.vsources.size(); ++k) {
    const int p = network_.primitive_of(model::ElementClass::kVsource, k);
    if (p < 0) continue;
    const Primitive& prim = network_.primitives()[static_cast<size_t>(p)];
    const std::vector<cplx> i = terminal_currents(model::ElementClass::kVsource, k);
    for (size_t c = 0; c < prim.nodes.size(); ++c) {
      const cplx vc = prim.nodes[c] >= 0 ? v_[static_cast<size_t>(prim.nodes[c])] : cplx(0, 0);
      total -= vc * std::conj(i[c]);  // power out of the source into the network
    }
  }
  return total / 1000.0;
}

cplx PowerFlow::injection_power_kva(int k) const {
  const Injection& inj = injections_[static_cast<size_t>(k)];
  cplx total(0, 0);
  for (int b = 0; b < inj.branches; ++b) {
    const cplx vb = branch_voltage(inj, b);
    total += vb * std::conj(inj.current(vb));
  }
  return total / 1000.0;
}

cplx PowerFlow::branch_voltage(const Injection& inj, int b) const {
  const int from = inj.from[static_cast<size_t>(b)];
  const int to = inj.to[static_cast<size_t>(b)];
  return (from >= 0 ? v_[static_cast<size_t>(from)] : cplx(0, 0)) -
         (to >= 0 ? v_[static_cast<size_t>(to)] : cplx(0, 0));
}

}  // namespace gridrl::powerflow
