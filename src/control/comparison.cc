#include "control/comparison.h"

#include <algorithm>
#include <cmath>

namespace gridrl::control {

std::optional<double> optimality_gap(double reward, double oracle_reward, double mppt_reward) {
  const double margin = oracle_reward - mppt_reward;
  if (!(margin > 1e-9 * std::max(1.0, std::fabs(oracle_reward)))) return std::nullopt;
  return (oracle_reward - reward) / margin;
}

std::optional<double> energy_vs_oracle(double curtailment_fraction,
                                       double oracle_curtailment_fraction) {
  const double delivered = 1.0 - oracle_curtailment_fraction;
  if (!(delivered > 0)) return std::nullopt;
  return (1.0 - curtailment_fraction) / delivered;
}

}  // namespace gridrl::control
