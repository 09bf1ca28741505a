// A learned dead-band policy (the default method) outside gridrl: each inverter's law in plain
// terms (inverters.csv, law.json), a dependency-free C99 header that implements it
// (gridrl_policy.h) with the inverters' parameters (gridrl_inverters.h), and check vectors:
// evaluate's own steps of the policy, every inverter's inputs and outputs (check_vectors.csv),
// with a C program (check.c) that replays them through the header and compares bit for bit.
//
// The law of one inverter, once per control step (deadband_actor.h; the environment's
// integral controller, env/pv_env.h):
//   x   = (V - 1) / 0.05                          V: its own measured voltage, pu
//   a_Q = -g_hi relu(x - b_hi) + g_lo relu(-b_lo - x),   a_P = r relu(b_P - x) - c relu(x - b_P)
//   P  <- P + dp_max S clip(a_P) + (load P change),     Q <- Q + dq_max S clip(a_Q) + (load Q
//   change) P into [0, P available], then Q into the circle sqrt(S^2 - P^2)
// The gains and thresholds are the policy's, as single-precision floats exactly as evaluate
// computes the mean action with them, so the header gives evaluate's actions bit for bit.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "env/pv_env.h"
#include "rl/policy_controller.h"

namespace gridrl::rl {

struct InverterLaw {
  std::string load;     // the load (and bus) the inverter sits behind
  std::string bus;      // bus name
  std::string nodes;    // the nodes measured, "1.2.3"
  std::string measure;  // positive-sequence | mean-phase | line-to-line (env/agents.h)
  double s_kva = 0, p_rated_kw = 0;
  // exp(theta) in DeadbandActor::Theta order: g_hi, b_hi, g_lo, b_lo, c, b_P, r (action units,
  // per unit of x).
  std::array<float, 7> e{};
};

struct PolicyLaw {
  double dp_max_frac = 0, dq_max_frac = 0;  // setpoint change per unit action, fraction of S
  double delta = 0;                         // the band the policy was trained for, pu
  bool q_only = false;                      // P held at the available power
  std::vector<InverterLaw> inverters;
};

// The law of `policy` on `env` (the environment of its own settings). Throws Error for a
// policy that is not the dead-band kind (an MLP's law has no such plain form).
PolicyLaw policy_law(const PolicyController& policy, env::PvEnv& env);

// Writes inverters.csv, law.json, gridrl_policy.h, gridrl_inverters.h and check.c to `dir`
// (created), each atomically.
void write_policy_law(const PolicyLaw& law, const std::string& dir);

// Runs `episodes` episodes of `policy` on `env` exactly as `gridrl evaluate` does (episode e
// from env.reset(seed + e)) and writes every step of every inverter to `path`: its inputs (the
// measured voltage, the setpoints before the step, the available P, its load) and outputs (the
// actions and the new setpoints), numbers as C99 hexadecimal floats. Returns the rows written.
long long write_check_vectors(PolicyController* policy, env::PvEnv* env, int episodes,
                              std::uint64_t seed, const std::string& path);

}  // namespace gridrl::rl
