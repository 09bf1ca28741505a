#include "env/step_metrics.h"

#include <algorithm>

namespace gridrl::env {
namespace {
double ratio(double num, long long den) { return den > 0 ? num / static_cast<double>(den) : 0.0; }
}  // namespace

double p_over_penv(const PvEnv& env, int i) {
  const double p_env = env.p_env_kw(i);
  return p_env > kSunlitKw ? env.p_kw(i) / p_env : 1.0;
}

void AgentStepTally::add(const PvEnv& env, int i) {
  ++agent_steps_;
  const double v = env.v_pu(i);
  if (env.violates(i)) ++violations_;
  v_sum_ += v;
  v_min_ = std::min(v_min_, v);
  v_max_ = std::max(v_max_, v);
  q_over_s_sum_ += env.q_kvar(i) / env.s_kva(i);
  p_kw_sum_ += env.p_kw(i);
  p_env_kw_sum_ += env.p_env_kw(i);
  if (env.p_env_kw(i) > kSunlitKw) {
    ++sunlit_steps_;
    p_over_penv_sum_ += env.p_kw(i) / env.p_env_kw(i);
  }
}

void AgentStepTally::add_step(const PvEnv& env) {
  for (int i = 0; i < env.num_agents(); ++i) add(env, i);
}

void AgentStepTally::merge(const AgentStepTally& o) {
  agent_steps_ += o.agent_steps_;
  violations_ += o.violations_;
  sunlit_steps_ += o.sunlit_steps_;
  p_over_penv_sum_ += o.p_over_penv_sum_;
  q_over_s_sum_ += o.q_over_s_sum_;
  p_kw_sum_ += o.p_kw_sum_;
  p_env_kw_sum_ += o.p_env_kw_sum_;
  v_sum_ += o.v_sum_;
  v_min_ = std::min(v_min_, o.v_min_);
  v_max_ = std::max(v_max_, o.v_max_);
}

void AgentStepTally::pack(double* out) const {
  const double fields[kPackedSize] = {static_cast<double>(agent_steps_),
                                      static_cast<double>(violations_),
                                      static_cast<double>(sunlit_steps_),
                                      p_over_penv_sum_,
                                      q_over_s_sum_,
                                      p_kw_sum_,
                                      p_env_kw_sum_,
                                      v_sum_,
                                      v_min_,
                                      v_max_};
  std::copy(fields, fields + kPackedSize, out);
}

AgentStepTally AgentStepTally::unpack(const double* in) {
  AgentStepTally t;
  t.agent_steps_ = static_cast<long long>(in[0]);
  t.violations_ = static_cast<long long>(in[1]);
  t.sunlit_steps_ = static_cast<long long>(in[2]);
  t.p_over_penv_sum_ = in[3];
  t.q_over_s_sum_ = in[4];
  t.p_kw_sum_ = in[5];
  t.p_env_kw_sum_ = in[6];
  t.v_sum_ = in[7];
  t.v_min_ = in[8];
  t.v_max_ = in[9];
  return t;
}

double AgentStepTally::violation_fraction() const {
  return ratio(static_cast<double>(violations_), agent_steps_);
}
double AgentStepTally::mean_p_over_penv() const {
  return sunlit_steps_ > 0 ? ratio(p_over_penv_sum_, sunlit_steps_) : 1.0;
}
double AgentStepTally::mean_q_over_s() const { return ratio(q_over_s_sum_, agent_steps_); }
double AgentStepTally::curtailment_fraction() const {
  return p_env_kw_sum_ > 0 ? 1.0 - p_kw_sum_ / p_env_kw_sum_ : 0.0;
}
double AgentStepTally::v_min_pu() const { return agent_steps_ > 0 ? v_min_ : 0.0; }
double AgentStepTally::v_max_pu() const { return agent_steps_ > 0 ? v_max_ : 0.0; }
double AgentStepTally::v_mean_pu() const { return ratio(v_sum_, agent_steps_); }

}  // namespace gridrl::env
