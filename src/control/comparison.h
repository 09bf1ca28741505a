// How far a controller is from the optimum, given the same episodes' results of the oracle
// (each step's optimum, docs/oracle.md) and of MPPT (no control): what `gridrl compare` and
// gridrl.compare report.
#pragma once

#include <optional>

namespace gridrl::control {

// (R_oracle - R) / (R_oracle - R_MPPT): 0 at the optimum, 1 where MPPT is. None when MPPT is
// already optimal on these episodes (nothing to close).
std::optional<double> optimality_gap(double reward, double oracle_reward, double mppt_reward);

// Energy delivered over the oracle's (every controller has the same p_env on the same
// episodes), from the curtailment fractions; none when the oracle delivered nothing.
std::optional<double> energy_vs_oracle(double curtailment_fraction,
                                       double oracle_curtailment_fraction);

}  // namespace gridrl::control
