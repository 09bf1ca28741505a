// `gridrl evaluate --controller oracle`: every step, the setpoints of the step's optimum
// (step_optimum.h). The loads, p_env and regulator taps stay fixed through an episode
// (docs/problem.md), so every step of an episode poses the same problem: it is solved once,
// when the episode starts, and its answer applied at every step.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "control/baselines.h"
#include "env/pv_env.h"
#include "oracle/step_optimum.h"

namespace gridrl::oracle {

// What the oracle did over an evaluation, for the docs' cost figures.
struct OracleStats {
  int episodes = 0;
  int stationary = 0;  // episodes whose search ended at a stationary point
  long long iterations = 0, power_flows = 0;
  double seconds = 0;  // in the search
};

// One line: episodes, how many ended stationary, LP steps, power flows and seconds per episode.
std::string describe(const OracleStats& stats);
// The same per episode as the "oracle" object of evaluate --json.
nlohmann::json to_json(const OracleStats& stats);

class OracleController : public control::Controller {
 public:
  // The oracle reads and probes `env` itself (full information): it must be the environment
  // evaluate() runs.
  explicit OracleController(env::PvEnv* env, const OracleOptions& options = {});
  std::string name() const override { return "oracle"; }
  void reset(const env::PvEnv& env) override;
  // Over time: each new moment is a new problem, solved as an episode's start is.
  void conditions_changed(const env::PvEnv& env) override { reset(env); }
  void act(const env::PvEnv& env, double* p_kw, double* q_kvar) override;
  const OracleStats& stats() const { return stats_; }
  const StepOptimum& last_optimum() const { return optimum_; }

 private:
  env::PvEnv* env_;
  OracleOptions options_;
  StepOptimum optimum_;
  OracleStats stats_;
};

}  // namespace gridrl::oracle
