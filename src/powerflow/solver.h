// The snapshot power flow: OpenDSS's fixed-point current-injection iteration on a nodal
// admittance matrix factored once with KLU.
//
//   PowerFlow pf(circuit);                 // numbers nodes, builds and factors Y
//   pf.set_injection_power(k, p_kw, q_kvar);
//   SolveSummary s = pf.solve(options);    // warm-started from the last voltages
//   if (!s.converged()) ...
//
// Contract: Y is refactored only when a primitive changes (refresh_primitive: taps, capacitor
// steps); changing load or PV powers never touches Y. solve() allocates nothing.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "model/circuit.h"
#include "powerflow/injections.h"
#include "powerflow/network.h"
#include "powerflow/sparse_lu.h"

namespace gridrl::powerflow {

struct SolveOptions {
  double tolerance = 1e-4;  // converged when max_i | |V_i| - |V_i,prev| | / Vbase_i <= this
  int max_iterations = 15;  // OpenDSS's MaxIterations
  int min_iterations = 2;   // OpenDSS always does at least two
  // Anderson acceleration of the fixed-point map V <- Y^-1 (I_src + comp(V)): the next iterate
  // mixes the last `acceleration_depth` + 1 map outputs instead of taking the newest one. The
  // equations and the stopping rule are OpenDSS's (the accepted V is a map output whose |V|
  // differs from its input's by <= tolerance everywhere); only the path to it changes.
  bool acceleration = true;
  int acceleration_depth = 3;  // history length m (0 turns acceleration off as well)
  // First iteration whose output is mixed (history starts one iteration earlier). Feeders that
  // converge in 2-4 plain iterations gain nothing from a mix and would pay its cost.
  int acceleration_from = 3;
  bool IsValid(std::string* error) const;
};

// Anderson mixing (type II) for x = G(x) on real vectors of a fixed dimension: keeps the last
// m differences of residuals f = G(x) - x and of images G(x), and proposes
// x' = G(x) - dG gamma with gamma = argmin |f - dF gamma|_2 (normal equations, m <= 8).
class AndersonMixer {
 public:
  static constexpr int kMaxDepth = 8;
  // Sizes the history (allocates only when dim or depth grow) and forgets it.
  void reset(size_t dim, int depth);
  // x: the current iterate, g = G(x). Overwrites x with the next iterate and returns true, or
  // returns false (x untouched) when there is no history yet: the caller takes g.
  bool mix(double* x, const double* g);

 private:
  void push(const double* x, const double* g);
  bool solve_gamma();

  size_t dim_ = 0;
  int depth_ = 0, count_ = 0, head_ = 0;
  bool have_prev_ = false;
  std::vector<double> df_, dg_;  // depth_ slots of dim_ each (ring)
  std::vector<double> f_prev_, g_prev_;
  double gram_[kMaxDepth][kMaxDepth] = {};
  double gamma_[kMaxDepth] = {};
  double rhs_dot_[kMaxDepth] = {};  // dF_s . f of the newest residual
};

enum class SolveStatus { kConverged, kMaxIterations, kSingular, kDiverged };

struct SolveSummary {
  SolveStatus status = SolveStatus::kMaxIterations;
  int iterations = 0;
  double max_change_pu = 0;  // last iteration's convergence measure
  bool converged() const { return status == SolveStatus::kConverged; }
  std::string report() const;  // one line
};

class PowerFlow {
 public:
  // Builds the network from `circuit` (kept by reference: controls change its taps), adds an
  // injection for every enabled Load and PVSystem, factors Y and initializes the voltages
  // with one direct solve (sources only, loads as their nominal admittance).
  explicit PowerFlow(model::Circuit& circuit);

  [[nodiscard]] SolveSummary solve(const SolveOptions& options);
  // solve() one iteration at a time, for power flows solved in lockstep (lockstep_solver.h):
  //   begin_solve(options);
  //   do factors().solve(next_rhs()); while (!end_iteration());
  //   solve_summary();
  // Each piece does what solve() does in that iteration, so the result is bitwise solve()'s.
  void begin_solve(const SolveOptions& options);  // validates, refactors Y if a primitive changed
  cplx* next_rhs();      // this iteration's I_src + comp(V), to be solved in place with factors()
  bool end_iteration();  // after that solve: true when the solve has ended (any status)
  const SolveSummary& solve_summary() const { return run_.summary; }

  const Network& network() const { return network_; }
  // The present factorization of Y (refactored by solve() when a primitive changed).
  const SparseLU& factors() const { return lu_; }
  // Y's values in the network's pattern (network().col_ptr/row_idx), as last factored.
  const std::vector<cplx>& admittance_values() const { return y_values_; }
  model::Circuit& circuit() { return circuit_; }
  const std::vector<cplx>& voltages() const { return v_; }  // volts, per system node
  std::vector<cplx>& mutable_voltages() { return v_; }
  double node_vbase_v(int node) const { return vbase_[static_cast<size_t>(node)]; }
  // Per-unit magnitude of a node on its bus's line-to-neutral base (0 when no base).
  double vmag_pu(int node) const;

  // Injections: every enabled Load (in circuit order), then PVSystems, then added ones.
  int num_injections() const { return static_cast<int>(injections_.size()); }
  const Injection& injection(int k) const { return injections_[static_cast<size_t>(k)]; }
  int load_injection(size_t load_index) const;  // -1 for a disabled load
  int pv_injection(size_t pv_index) const;
  void set_injection_power(int k, double p_kw, double q_kvar);
  double injection_p_kw(int k) const;
  double injection_q_kvar(int k) const;
  // Adds a constant-PQ injection on the same nodes as a load (a PV inverter behind the load's
  // meter). Returns its index. Consumption positive: pass negative p for generation.
  int add_injection_like_load(size_t load_index);

  // Recomputes an element's Yprim from the circuit (after a tap or capacitor change) and
  // refactors Y before the next solve.
  void refresh_primitive(model::ElementClass cls, size_t index);
  // On (default): a refactorization after refresh_primitive re-adds only the Y entries the
  // changed primitives stamp and writes its factors into the solve's existing row schedule.
  // Off: Y is assembled and the factors converted from scratch (the reference: the tests hold
  // the two to bitwise-equal voltages and regulator states).
  void set_factor_reuse(bool on);
  long long factorizations() const { return factorizations_; }  // of Y, since construction
  // Pivot columns those factorizations computed (each at most the node count: SparseLU).
  long long factored_columns() const { return factored_columns_; }
  // Forgets the last solution: the next solve starts from the sources-only direct solve, as
  // the first one did (so that what follows does not depend on what was solved before).
  void reinitialize();
  // Complex currents flowing INTO an element's conductors (Yprim * V, PD elements only).
  std::vector<cplx> terminal_currents(model::ElementClass cls, size_t index) const;
  // Complex currents flowing INTO the conductors of an enabled Load's or PVSystem's terminal,
  // as OpenDSS's ITerminal of a PC element: each phase branch draws its model current at the
  // present voltages (Injection::current: the load's consumption, a PV system's negative
  // one) in at its phase conductor and out at its return conductor. Nothing of Y enters:
  // OpenDSS's InjCurrent cancels the Yprim part. Empty for a disabled element.
  std::vector<cplx> shunt_terminal_currents(model::ElementClass cls, size_t index) const;
  // Power delivered by the sources (kW, kvar) and total load/injection consumption.
  cplx source_power_kva() const;
  cplx injection_power_kva(int k) const;

 private:
  Injection make_load_injection(const model::Load& load, const std::vector<int>& nodes) const;
  cplx branch_voltage(const Injection& inj, int b) const;  // across phase branch b, volts
  void refactor_if_needed();
  void add_compensation(std::vector<cplx>* current) const;
  double convergence_measure(const std::vector<cplx>& v_new, bool* finite);
  bool accelerate();
  void rebuild_branch_kernels();
  void append_branch_kernels(int k);  // the kernels of injection k, after all before it
  void index_injection_nodes(size_t first);
  void update_branch_kernels(int k);

  // The hot-loop view of the injections, one entry per phase branch, kept in step with
  // injections_ by set_injection_power. A constant-PQ branch inside its normal voltage band
  // (the usual case in an RL step) is computed inline from these few numbers: no std::abs,
  // no complex division, no model dispatch; anything else falls back to Injection::current.
  struct BranchKernel {
    int from = kGround, to = kGround;
    int injection = 0;
    double y_re = 0, y_im = 0;  // Injection::y_in_matrix
    double p_w = 0, q_var = 0;  // constant-PQ power of this branch
    // Normal band as squared branch voltages: constant PQ when lo2 < |V|^2 <= hi2.
    // lo2 = +inf for models that have no constant-PQ band (2, 4, 5): always the slow path.
    double lo2 = 0, hi2 = 0;
  };

  // The solve under way (begin_solve .. end_iteration).
  struct SolveRun {
    SolveOptions options;
    SolveSummary summary;
    int iteration = 0;  // of the last next_rhs()
    bool mix = false;   // Anderson acceleration on
  };

  model::Circuit& circuit_;
  Network network_;
  SparseLU lu_;
  std::vector<cplx> y_values_;
  bool needs_factor_ = true;
  bool factor_reuse_ = true;
  long long factorizations_ = 0;
  long long factored_columns_ = 0;
  std::vector<size_t> changed_primitives_;  // refreshed since the last factorization
  std::vector<int> changed_columns_;        // the columns of Y their reassembly recomputed
  std::vector<Injection> injections_;
  std::vector<BranchKernel> kernels_;
  std::vector<int> first_kernel_;  // per injection: index of its first branch in kernels_
  std::vector<int> load_to_injection_, pv_to_injection_;
  std::vector<double> vbase_;       // per node, volts (0: use relative test)
  std::vector<double> inv_vbase_;   // 1 / vbase_ (0 where vbase_ is 0)
  std::vector<int> no_base_nodes_;  // nodes whose vbase_ is 0 (relative test)
  std::vector<cplx> v_;             // node voltages
  std::vector<cplx> rhs_;           // work vector
  std::vector<double> vmag_prev_;   // |V| of the previous iteration
  // Acceleration acts on the nodes the injections read (the map depends on nothing else).
  std::vector<int> injection_nodes_;
  std::vector<double> mix_x_, mix_g_;  // their V as (re, im) pairs: iterate and image
  AndersonMixer mixer_;
  SolveRun run_;
};

}  // namespace gridrl::powerflow
