// Several power flows solved at once, each bitwise as its own PowerFlow::solve() would be.
// Flows whose factors are the same bytes (a vector env's environments whose regulators and
// capacitors are in the same state: on Iowa 240 two environments in 87% of hours) iterate in
// lockstep and make each triangular solve one pass over the factors for all of them
// (SparseLU::solve_many, whose K chains of sums the core overlaps); every other flow solves
// alone, start to end, as before.
//
//   LockstepSolver solver;                      // one per thread: it keeps scratch space
//   solver.solve(count, flows, options, summaries);
//
// Whether two flows share their factors is compared once per pair and factorization
// (SparseLU::generation). Allocates nothing after reserve() for as many flows and nodes.
#pragma once

#include <complex>
#include <cstdint>
#include <vector>

#include "powerflow/solver.h"

namespace gridrl::powerflow {

class LockstepSolver {
 public:
  // Room for `count` flows of `nodes` nodes each, so that solving them allocates nothing.
  void reserve(int count, int nodes);
  // Solves flows[r] with *options[r] into summaries[r], r in [0, count).
  void solve(int count, PowerFlow* const* flows, const SolveOptions* const* options,
             SolveSummary* summaries);
  // Off: every flow solves alone, start to end, as PowerFlow::solve() does (the same results:
  // for comparisons of the time). On by default.
  void set_sharing(bool on) { sharing_ = on; }
  // Triangular solves so far with sharing on, and those of them done in a pass with another
  // flow's.
  long long sides_solved() const { return sides_solved_; }
  long long sides_shared() const { return sides_shared_; }

 private:
  // The last comparison of two flows' factors, valid while both generations stand.
  struct PairCheck {
    std::uint64_t generation_a = 0, generation_b = 0;
    bool same = false;
  };
  bool share_factors(PowerFlow* const* flows, int a, int b);  // a < b
  // Flows group_[0..size) share factors: iterate them together until each has ended.
  void solve_group(PowerFlow* const* flows, int size, SolveSummary* summaries);

  bool sharing_ = true;
  long long sides_solved_ = 0, sides_shared_ = 0;
  int capacity_ = 0;
  std::vector<PairCheck> pairs_;  // capacity_ x capacity_, entry a * capacity_ + b for a < b
  std::vector<char> grouped_;
  std::vector<int> group_, active_;
  std::vector<std::complex<double>*> sides_;
  std::vector<double> scratch_;  // SparseLU::solve_many's
};

}  // namespace gridrl::powerflow
