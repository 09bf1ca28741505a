#include "env/cloud_process.h"

#include <cmath>

namespace gridrl::env {

CloudProcess::CloudProcess(double cloud_min, double tau_s, std::uint64_t seed)
    : cloud_min_(cloud_min), tau_s_(tau_s), rng_(seed) {
  if (tau_s_ > 0) z_ = rng_.normal();  // the stationary distribution from the first moment
}

double CloudProcess::advance(double dt_s) {
  if (tau_s_ > 0) {
    const double rho = std::exp(-dt_s / tau_s_);
    z_ = rho * z_ + std::sqrt(std::max(0.0, 1.0 - rho * rho)) * rng_.normal();
  }
  return factor();
}

double CloudProcess::factor() const {
  if (!(tau_s_ > 0)) return 1.0;
  const double phi = 0.5 * std::erfc(-z_ / std::sqrt(2.0));
  return cloud_min_ + (1.0 - cloud_min_) * phi;
}

}  // namespace gridrl::env
