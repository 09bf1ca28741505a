#include "rl/neighbour_reward.h"

#include <algorithm>
#include <cstddef>

#include "common/error.h"

namespace gridrl::rl {

std::vector<double> neighbour_coupling(const std::vector<double>& m, int n) {
  const size_t nn = static_cast<size_t>(n);
  if (m.size() != nn * nn) throw Error("neighbour_coupling: the matrix is not n x n");
  std::vector<double> w(nn * nn, 0.0);
  for (size_t i = 0; i < nn; ++i) {
    const double own = m[i * nn + i];
    if (!(own > 0)) continue;  // an agent whose Q does not move its own voltage: no neighbours
    double sum = 0;
    for (size_t j = 0; j < nn; ++j) {
      if (j == i) continue;
      w[i * nn + j] = std::max(0.0, m[i * nn + j] / own);
      sum += w[i * nn + j];
    }
    if (sum > 0) {
      for (size_t j = 0; j < nn; ++j) w[i * nn + j] /= sum;
    }
  }
  return w;
}

void add_neighbour_terms(const std::vector<double>& coupling, int n, int envs, double weight,
                         const double* voltage_terms, double* rewards) {
  const size_t nn = static_cast<size_t>(n);
  for (size_t k = 0; k < static_cast<size_t>(envs); ++k) {
    const double* rv = voltage_terms + k * nn;
    double* r = rewards + k * nn;
    for (size_t i = 0; i < nn; ++i) {
      const double* c = coupling.data() + i * nn;
      double sum = 0;
      for (size_t j = 0; j < nn; ++j) sum += c[j] * rv[j];
      r[i] += weight * sum;
    }
  }
}

}  // namespace gridrl::rl
