#include "problem/evaluation_json.h"

namespace gridrl::problem {

nlohmann::json evaluation_json(const control::EvaluationResult& r, const ProblemSettings& problem,
                               int episodes, std::uint64_t seed) {
  nlohmann::json j = to_json(problem);
  j["model"] = problem.feeder.builtin() ? std::string("builtin") : problem.feeder.script_path;
  j["controller"] = r.controller;
  j["agents"] = r.agents;  // the count (the load names are in buses.csv)
  j["episodes"] = episodes;
  j["seed"] = seed;
  j["mean_episode_reward"] = r.mean_episode_reward;
  j["violation_fraction"] = r.violation_fraction;
  j["final_violation_fraction"] = r.final_violation_fraction;
  j["v_min_pu"] = r.v_min_pu;
  j["v_max_pu"] = r.v_max_pu;
  j["mean_p_over_penv"] = r.mean_p_over_penv;
  j["mean_q_over_s"] = r.mean_q_over_s;
  j["curtailment_fraction"] = r.curtailment_fraction;
  j["powerflow_failures"] = r.powerflow_failures;
  const control::CertificateSummary& c = r.certificate;
  j["certificate_episodes"] = c.episodes;
  j["loop_spectral_radius_worst"] = c.episodes > 0 ? nlohmann::json(c.worst) : nlohmann::json();
  j["loop_spectral_radius_median"] = c.episodes > 0 ? nlohmann::json(c.median) : nlohmann::json();
  j["loop_stable"] = c.episodes > 0 ? nlohmann::json(c.stable()) : nlohmann::json();
  j["env_steps"] = r.env_steps;
  j["wall_s"] = r.wall_s;
  return j;
}

}  // namespace gridrl::problem
