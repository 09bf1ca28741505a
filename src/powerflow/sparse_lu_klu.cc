#include <klu.h>

#include "common/error.h"
#include "powerflow/sparse_lu.h"

namespace gridrl::powerflow {

struct SparseLU::Impl {
  int n = 0;
  std::vector<int> col_ptr, row_idx;
  klu_common common{};
  klu_symbolic* symbolic = nullptr;
  klu_numeric* numeric = nullptr;

  ~Impl() {
    if (numeric) klu_z_free_numeric(&numeric, &common);
    if (symbolic) klu_free_symbolic(&symbolic, &common);
  }
};

SparseLU::SparseLU() : impl_(std::make_unique<Impl>()) { klu_defaults(&impl_->common); }
SparseLU::~SparseLU() = default;

void SparseLU::analyze(int n, const std::vector<int>& col_ptr, const std::vector<int>& row_idx) {
  Impl& m = *impl_;
  if (m.numeric) klu_z_free_numeric(&m.numeric, &m.common);
  if (m.symbolic) klu_free_symbolic(&m.symbolic, &m.common);
  m.n = n;
  m.col_ptr = col_ptr;
  m.row_idx = row_idx;
  m.symbolic = klu_analyze(n, m.col_ptr.data(), m.row_idx.data(), &m.common);
  if (m.symbolic == nullptr) throw Error("KLU could not analyze the admittance matrix");
}

bool SparseLU::factor(const std::vector<std::complex<double>>& values) {
  Impl& m = *impl_;
  auto* ax = const_cast<double*>(reinterpret_cast<const double*>(values.data()));
  if (m.numeric) {
    // Same pattern: refactor reuses the pivot order, then check it stayed well conditioned.
    if (klu_z_refactor(m.col_ptr.data(), m.row_idx.data(), ax, m.symbolic, m.numeric,
                       &m.common)) {
      klu_z_rcond(m.symbolic, m.numeric, &m.common);
      if (m.common.rcond > 1e-14) return true;
    }
    klu_z_free_numeric(&m.numeric, &m.common);
  }
  m.numeric = klu_z_factor(m.col_ptr.data(), m.row_idx.data(), ax, m.symbolic, &m.common);
  if (m.numeric == nullptr || m.common.status == KLU_SINGULAR) {
    if (m.numeric) klu_z_free_numeric(&m.numeric, &m.common);
    return false;
  }
  klu_z_rcond(m.symbolic, m.numeric, &m.common);
  return true;
}

void SparseLU::solve(std::complex<double>* b) const {
  Impl& m = *impl_;
  klu_z_solve(m.symbolic, m.numeric, m.n, 1, reinterpret_cast<double*>(b), &m.common);
}

bool SparseLU::factored() const { return impl_->numeric != nullptr; }
double SparseLU::rcond() const { return impl_->common.rcond; }

}  // namespace gridrl::powerflow
