// What a run over time reports (gridrl simulate; docs/simulate.md states each for users),
// defined once. Every step stands for the interval (t - h, t] that ends at its time t: an
// energy is the step's power times h, a duration is h for each agent outside a range.
//   agent-minutes outside Range A / B   sum over steps and agents of h (minutes) where the
//                                       agent's voltage is outside ANSI C84.1 Range A
//                                       (0.95-1.05 pu) / Range B (110/120-127/120 pu)
//   v_min_pu, v_max_pu                  over all agent-steps
//   pv_available_kwh, pv_delivered_kwh  sum of p_env h, of P h; curtailed = their difference
//   q_injected_kvarh, q_absorbed_kvarh  sum of max(Q, 0) h, of max(-Q, 0) h (inverters)
//   losses_kwh                          sum of (P from the sources - P all loads and
//                                       inverters draw) h: lines, transformers, shunts
//   source_kwh                          sum of P from the sources h (the substation's import)
//   mean_reward, violation_fraction     the problem's per-step reward, and agent-steps with
//                                       |1 - V| > delta (env/step_metrics.h's rule)
// A step whose power flow failed counts in failed_steps only.
#pragma once

#include <limits>
#include <vector>

namespace gridrl::control {

struct VoltageRange {
  double low_pu, high_pu;
  bool outside(double v_pu) const { return v_pu < low_pu || v_pu > high_pu; }
};
inline constexpr VoltageRange kAnsiRangeA{0.95, 1.05};
inline constexpr VoltageRange kAnsiRangeB{110.0 / 120.0, 127.0 / 120.0};

// One step's state, as a run's step or a hand-made series gives it.
struct SeriesStep {
  double hours = 0;  // h, the interval the step stands for
  int agents = 0;
  const double* v_pu = nullptr;  // per agent
  const double* p_kw = nullptr;
  const double* p_env_kw = nullptr;
  const double* q_kvar = nullptr;
  double source_kw = 0, losses_kw = 0;
  double reward = 0;
  int violations = 0;  // agents with |1 - V| > delta
};

struct SeriesFigures {
  long long steps = 0, failed_steps = 0;
  double hours = 0;  // the time the counted steps cover
  double agent_minutes_outside_a = 0, agent_minutes_outside_b = 0;
  double v_min_pu = std::numeric_limits<double>::quiet_NaN();
  double v_max_pu = std::numeric_limits<double>::quiet_NaN();
  double pv_available_kwh = 0, pv_delivered_kwh = 0;
  double q_injected_kvarh = 0, q_absorbed_kvarh = 0;
  double losses_kwh = 0, source_kwh = 0;
  double mean_reward = 0, violation_fraction = 0;
  std::vector<int> tap_operations;        // per RegControl
  std::vector<int> capacitor_switchings;  // per Capacitor
  double pv_curtailed_kwh() const { return pv_available_kwh - pv_delivered_kwh; }
  // curtailed / available (0 without sun)
  double curtailment_fraction() const;
};

class SeriesTally {
 public:
  void add(const SeriesStep& step);
  void add_failed_step() { ++figures_.failed_steps; }
  // The figures so far (tap operations and switchings are the caller's to fill).
  SeriesFigures figures() const;

 private:
  SeriesFigures figures_;
  double reward_sum_ = 0;
  long long agent_steps_ = 0, violations_ = 0;
};

}  // namespace gridrl::control
