#include "oracle/oracle_controller.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "common/error.h"
#include "common/log.h"

namespace gridrl::oracle {

std::string describe(const OracleStats& s) {
  const double e = std::max(1, s.episodes);
  char line[256];
  std::snprintf(line, sizeof line,
                "per episode %.1f LP steps, %.0f power flows, %.3f s (%d of %d episodes "
                "stationary)",
                s.iterations / e, s.power_flows / e, s.seconds / e, s.stationary, s.episodes);
  return line;
}

nlohmann::json to_json(const OracleStats& s) {
  const double e = std::max(1, s.episodes);
  return {{"stationary_episodes", s.stationary},
          {"lp_steps_per_episode", s.iterations / e},
          {"power_flows_per_episode", s.power_flows / e},
          {"seconds_per_episode", s.seconds / e}};
}

OracleController::OracleController(env::PvEnv* env, const OracleOptions& options)
    : env_(env), options_(options) {}

void OracleController::reset(const env::PvEnv& env) {
  if (&env != env_) throw Error("oracle: evaluated on another environment than it probes");
  const auto start = std::chrono::steady_clock::now();
  optimum_ = optimize_step(env_, options_);
  stats_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ++stats_.episodes;
  stats_.stationary += optimum_.stationary ? 1 : 0;
  if (!optimum_.stationary) {
    log::info("oracle: hour " + std::to_string(env.hour()) + ": stopped (" + optimum_.stop_reason +
              ") before the stationarity test, at the best point found");
  }
  stats_.iterations += optimum_.iterations;
  stats_.power_flows += optimum_.power_flows;
}

void OracleController::act(const env::PvEnv& env, double* p_kw, double* q_kvar) {
  (void)env;
  std::copy(optimum_.p_kw.begin(), optimum_.p_kw.end(), p_kw);
  std::copy(optimum_.q_kvar.begin(), optimum_.q_kvar.end(), q_kvar);
}

}  // namespace gridrl::oracle
