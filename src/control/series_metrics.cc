#include "control/series_metrics.h"

#include <algorithm>
#include <cmath>

namespace gridrl::control {

double SeriesFigures::curtailment_fraction() const {
  return pv_available_kwh > 0 ? pv_curtailed_kwh() / pv_available_kwh : 0.0;
}

void SeriesTally::add(const SeriesStep& s) {
  SeriesFigures& f = figures_;
  const double minutes = 60.0 * s.hours;
  for (int i = 0; i < s.agents; ++i) {
    const double v = s.v_pu[i];
    if (kAnsiRangeA.outside(v)) f.agent_minutes_outside_a += minutes;
    if (kAnsiRangeB.outside(v)) f.agent_minutes_outside_b += minutes;
    f.v_min_pu = std::isnan(f.v_min_pu) ? v : std::min(f.v_min_pu, v);
    f.v_max_pu = std::isnan(f.v_max_pu) ? v : std::max(f.v_max_pu, v);
    f.pv_available_kwh += s.p_env_kw[i] * s.hours;
    f.pv_delivered_kwh += s.p_kw[i] * s.hours;
    f.q_injected_kvarh += std::max(s.q_kvar[i], 0.0) * s.hours;
    f.q_absorbed_kvarh += std::max(-s.q_kvar[i], 0.0) * s.hours;
  }
  f.losses_kwh += s.losses_kw * s.hours;
  f.source_kwh += s.source_kw * s.hours;
  f.hours += s.hours;
  ++f.steps;
  reward_sum_ += s.reward;
  agent_steps_ += s.agents;
  violations_ += s.violations;
}

SeriesFigures SeriesTally::figures() const {
  SeriesFigures f = figures_;
  f.mean_reward = f.steps > 0 ? reward_sum_ / static_cast<double>(f.steps) : 0.0;
  f.violation_fraction =
      agent_steps_ > 0 ? static_cast<double>(violations_) / static_cast<double>(agent_steps_) : 0;
  return f;
}

}  // namespace gridrl::control
