#include "app/controllers.h"

#include <algorithm>
#include <vector>

#include "app/cli_support.h"
#include "app/saved_settings.h"
#include "common/error.h"
#include "common/log.h"
#include "common/suggest.h"
#include "oracle/oracle_controller.h"
#include "problem/evaluation_json.h"
#if GRIDRL_WITH_TORCH
#include "rl/policy_controller.h"
#endif

namespace gridrl::app {
namespace {

constexpr const char* kPolicyPrefix = "policy:";

void check_known(const std::string& name, std::vector<std::string> names) {
  names.push_back(kOracleName);
  if (std::find(names.begin(), names.end(), name) != names.end()) return;
  std::string known;
  for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
  const std::string guess = closest_name(name, names);
  throw Error("unknown controller '" + name + "'" +
              (guess.empty() ? std::string() : " (did you mean " + guess + "?)") +
              "; the controllers are " + known + " and policy:DIR");
}

#if GRIDRL_WITH_TORCH
// The keys of the problem mapping whose values differ ("pv_scale 4 (saved: 2)").
std::string json_differences(const nlohmann::json& given, const nlohmann::json& saved) {
  std::string out;
  for (auto it = saved.begin(); it != saved.end(); ++it) {
    if (!given.contains(it.key()) || given[it.key()] == it.value()) continue;
    if (it.key() == "q_only") continue;  // compare runs a Q-only policy with P held at MPPT
    out += (out.empty() ? "" : ", ") + it.key() + " " + given[it.key()].dump() +
           " (saved: " + it.value().dump() + ")";
  }
  return out;
}
#endif

}  // namespace

std::unique_ptr<control::Controller> make_controller(const std::string& name,
                                                     control::Priority priority, CLI::App* cmd,
                                                     bool adopt,
                                                     problem::ProblemSettings* problem) {
  if (name.rfind(kPolicyPrefix, 0) != 0) {
    check_known(name, control::baseline_names());
    if (name == kOracleName) return nullptr;
    control::BaselineOptions bo;
    bo.priority = priority;
    return control::make_baseline(name, bo);
  }
#if GRIDRL_WITH_TORCH
  const std::string dir = name.substr(std::string(kPolicyPrefix).size());
  auto policy = std::make_unique<rl::PolicyController>(dir);
  if (adopt) {
    const std::vector<Difference> d = adopt_saved_problem(cmd, policy->settings().problem, problem);
    if (!d.empty()) {
      log::warn("evaluating policy " + dir +
                " with settings other than it was trained with: " + describe(d));
    }
  } else {
    const std::string d =
        json_differences(problem::to_json(*problem), problem::to_json(policy->settings().problem));
    if (!d.empty()) {
      log::warn("evaluating policy " + dir + " with settings other than it was trained with: " + d);
    }
  }
  return policy;
#else
  (void)cmd;
  (void)adopt;
  (void)problem;
  throw Error("policy:DIR needs LibTorch: this gridrl was built with -DGRIDRL_WITH_TORCH=OFF");
#endif
}

bool policy_q_only(const control::Controller& controller) {
#if GRIDRL_WITH_TORCH
  const auto* p = dynamic_cast<const rl::PolicyController*>(&controller);
  return p != nullptr && p->settings().problem.config.q_only;
#else
  (void)controller;
  return false;
#endif
}

std::unique_ptr<control::Controller> make_oracle(env::PvEnv* env) {
  return std::make_unique<oracle::OracleController>(env);
}

void warn_if_unstable(const control::EvaluationResult& r) {
  if (r.certificate.episodes > 0 && !r.certificate.stable()) {
    log::warn(r.controller + ": loop " + control::describe(r.certificate));
  }
}

nlohmann::json evaluation_json(const control::EvaluationResult& r,
                               const problem::ProblemSettings& problem, int episodes,
                               std::uint64_t seed, const control::Controller& controller) {
  nlohmann::json j = problem::evaluation_json(r, problem, episodes, seed);
  if (const auto* oc = dynamic_cast<const oracle::OracleController*>(&controller)) {
    j["oracle"] = oracle::to_json(oc->stats());
  }
  return j;
}

}  // namespace gridrl::app
