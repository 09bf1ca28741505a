// Passing clouds for time series (gridrl simulate): a clear-sky index c(t) in [cloud_min, 1]
// that the available PV power follows, p_env = p_rated x clear-sky irradiance x c(t).
//
// c = cloud_min + (1 - cloud_min) Phi(z), with z an Ornstein-Uhlenbeck process of unit
// variance and correlation time tau (z' = rho z + sqrt(1 - rho^2) n, rho = exp(-dt / tau), n
// standard normal) and Phi the normal distribution function. So at any moment c is uniform on
// [cloud_min, 1] -- the cloud factor each episode draws once (env/config.h) -- and moments
// closer than tau are alike: hourly steps with tau = 15 min are nearly independent hours,
// 1-second steps see a cloud's edge pass over a minute. One process for the whole feeder
// (clouds over a distribution feeder are one weather). Seeded: the same seed, the same sky.
// tau = 0 is a clear sky: c = 1 always.
#pragma once

#include <cstdint>

#include "env/rng.h"

namespace gridrl::env {

class CloudProcess {
 public:
  CloudProcess(double cloud_min, double tau_s, std::uint64_t seed);
  // Moves the sky on by dt_s seconds and returns the new factor.
  double advance(double dt_s);
  double factor() const;

 private:
  double cloud_min_;
  double tau_s_;
  Rng rng_;
  double z_ = 0;
};

}  // namespace gridrl::env
