#include "powerflow/lockstep_solver.h"

#include <algorithm>

namespace gridrl::powerflow {

void LockstepSolver::reserve(int count, int nodes) {
  const size_t room = 2 * static_cast<size_t>(nodes) * static_cast<size_t>(std::min(count, 4));
  if (scratch_.size() < room) scratch_.assign(room, 0.0);
  if (count <= capacity_) return;
  capacity_ = count;
  const size_t c = static_cast<size_t>(count);
  pairs_.assign(c * c, PairCheck{});
  grouped_.assign(c, 0);
  group_.assign(c, 0);
  active_.assign(c, 0);
  sides_.assign(c, nullptr);
}

bool LockstepSolver::share_factors(PowerFlow* const* flows, int a, int b) {
  const SparseLU& fa = flows[a]->factors();
  const SparseLU& fb = flows[b]->factors();
  PairCheck& check =
      pairs_[static_cast<size_t>(a) * static_cast<size_t>(capacity_) + static_cast<size_t>(b)];
  if (check.generation_a != fa.generation() || check.generation_b != fb.generation()) {
    check = PairCheck{fa.generation(), fb.generation(), fa.solves_like(fb)};
  }
  return check.same;
}

void LockstepSolver::solve(int count, PowerFlow* const* flows, const SolveOptions* const* options,
                           SolveSummary* summaries) {
  if (count <= 0) return;
  reserve(count, flows[0]->network().num_nodes());
  const size_t n = static_cast<size_t>(count);
  for (size_t r = 0; r < n; ++r) flows[r]->begin_solve(*options[r]);  // factors now final
  std::fill_n(grouped_.begin(), n, 0);
  for (int r = 0; r < count; ++r) {
    if (grouped_[static_cast<size_t>(r)]) continue;
    int size = 0;
    group_[static_cast<size_t>(size++)] = r;
    for (int s = r + 1; s < count; ++s) {
      if (sharing_ && !grouped_[static_cast<size_t>(s)] && share_factors(flows, r, s)) {
        grouped_[static_cast<size_t>(s)] = 1;
        group_[static_cast<size_t>(size++)] = s;
      }
    }
    solve_group(flows, size, summaries);
  }
}

void LockstepSolver::solve_group(PowerFlow* const* flows, int size, SolveSummary* summaries) {
  std::copy_n(group_.begin(), static_cast<size_t>(size), active_.begin());
  int active = size;
  const SparseLU& factors = flows[group_[0]]->factors();  // the same bytes as every member's
  while (active > 0) {
    for (int q = 0; q < active; ++q) {
      sides_[static_cast<size_t>(q)] = flows[active_[static_cast<size_t>(q)]]->next_rhs();
    }
    factors.solve_many(sides_.data(), active, &scratch_);
    if (sharing_) {
      sides_solved_ += active;
      if (active > 1) sides_shared_ += active;
    }
    int still = 0;
    for (int q = 0; q < active; ++q) {
      const int r = active_[static_cast<size_t>(q)];
      if (flows[r]->end_iteration()) {
        summaries[r] = flows[r]->solve_summary();
      } else {
        active_[static_cast<size_t>(still++)] = r;
      }
    }
    active = still;
  }
}

}  // namespace gridrl::powerflow
