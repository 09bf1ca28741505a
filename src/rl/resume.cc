#include "rl/resume.h"

#include <algorithm>
#include <filesystem>

#include "common/error.h"
#include "common/log.h"
#include "env/pv_env.h"
#include "problem/setting_differences.h"

namespace gridrl::rl {

std::string run_directory(const std::string& out, const std::string& resume) {
  if (out.empty() && resume.empty()) throw Error("train needs --out DIR (or --resume DIR)");
  if (!resume.empty() && !out.empty() && out != resume) {
    throw Error("--resume DIR continues in DIR; --out must be omitted or the same");
  }
  return resume.empty() ? out : resume;
}

void check_new_run_directory(const std::string& dir) {
  if (std::filesystem::exists(dir + "/checkpoint.pt")) {
    throw Error(dir + " already holds a training run; use --resume " + dir +
                " to continue it or choose another --out");
  }
}

TrainSettings resumed_settings(const std::string& dir, const TrainSettings& requested,
                               const std::vector<std::string>& given_keys) {
  const nlohmann::json saved_json = read_policy_json(dir);
  TrainSettings s = settings_from_json(saved_json, dir + "/policy.json");
  // --iterations, --threads and --quiet have no saved value to contradict: a run may change them.
  const std::vector<problem::Difference> d =
      problem::differences(given_keys, to_json(requested, PolicyFacts{}), saved_json);
  if (!d.empty()) {
    throw Error("--resume " + dir + " continues with the run's saved settings, and " +
                problem::describe(d) + " contradict(s) them: omit the option(s), or start a " +
                "new run with another --out");
  }
  const bool iterations_given =
      std::find(given_keys.begin(), given_keys.end(), "iterations") != given_keys.end();
  if (iterations_given) {
    s.target_iterations = requested.target_iterations;
  } else if (s.target_iterations <= 0) {
    log::warn(dir + "/policy.json records no target number of iterations (written by an " +
              "older gridrl); continuing to " + std::to_string(requested.target_iterations) +
              " (--iterations K to choose)");
    s.target_iterations = requested.target_iterations;
  }
  return s;
}

void check_resumed_agents(const std::string& dir, const env::Instance& instance,
                          const env::AgentChoice& agents,
                          const std::vector<std::string>& load_names) {
  env::EnvConfig c = instance.config;
  c.agents = agents;
  const env::PvEnv probe(env::with_config(instance, c));
  std::vector<std::string> names;
  for (const env::Agent& a : probe.agents()) names.push_back(a.load_name);
  if (names != load_names) {
    throw Error("--resume " + dir + ": --agents " + env::text_of(agents) + " selects " +
                std::to_string(names.size()) + " loads, not the run's " +
                std::to_string(load_names.size()) + " (omit --agents to continue the run)");
  }
}

}  // namespace gridrl::rl
