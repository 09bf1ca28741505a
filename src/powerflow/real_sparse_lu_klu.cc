// The real KLU backend of RealSparseLU (sparse_lu.h). With sparse_lu_klu.cc the only files
// that include klu.h.
#include <klu.h>

#include "common/error.h"
#include "powerflow/sparse_lu.h"

namespace gridrl::powerflow {

struct RealSparseLU::Impl {
  klu_common common{};
  klu_symbolic* symbolic = nullptr;
  klu_numeric* numeric = nullptr;
  int n = 0;
  std::vector<int> col_ptr, row_idx;
  void release() {
    if (numeric) klu_free_numeric(&numeric, &common);
    if (symbolic) klu_free_symbolic(&symbolic, &common);
  }
  ~Impl() { release(); }
};

RealSparseLU::RealSparseLU() : impl_(std::make_unique<Impl>()) { klu_defaults(&impl_->common); }
RealSparseLU::~RealSparseLU() = default;

bool RealSparseLU::factor(int n, const std::vector<int>& col_ptr, const std::vector<int>& row_idx,
                          const std::vector<double>& values) {
  Impl& m = *impl_;
  m.release();
  m.n = n;
  m.col_ptr = col_ptr;
  m.row_idx = row_idx;
  m.symbolic = klu_analyze(n, m.col_ptr.data(), m.row_idx.data(), &m.common);
  if (m.symbolic == nullptr) throw Error("KLU could not analyze the power flow's Jacobian");
  auto* ax = const_cast<double*>(values.data());
  m.numeric = klu_factor(m.col_ptr.data(), m.row_idx.data(), ax, m.symbolic, &m.common);
  if (m.numeric == nullptr || m.common.status == KLU_SINGULAR) {
    if (m.numeric) klu_free_numeric(&m.numeric, &m.common);
    return false;
  }
  return true;
}

void RealSparseLU::solve(double* b, int k) const {
  Impl& m = *impl_;
  if (m.numeric == nullptr) throw Error("RealSparseLU::solve before a successful factor");
  klu_solve(m.symbolic, m.numeric, m.n, k, b, &m.common);
}

void RealSparseLU::solve_transpose(double* b, int k) const {
  Impl& m = *impl_;
  if (m.numeric == nullptr) throw Error("RealSparseLU::solve_transpose before a successful factor");
  klu_tsolve(m.symbolic, m.numeric, m.n, k, b, &m.common);
}

}  // namespace gridrl::powerflow
