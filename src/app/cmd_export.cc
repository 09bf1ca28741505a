// gridrl export: a trained dead-band policy's law outside gridrl (rl/policy_export.h).
#include <cstdio>
#include <memory>
#include <string>

#include "app/cli_support.h"
#include "app/commands.h"
#include "app/controllers.h"
#include "app/problem_options.h"
#include "problem/problem.h"
#include "rl/policy_export.h"

namespace gridrl::app {
namespace {

struct ExportOptions {
  problem::ProblemSettings problem;
  std::string policy, out;
  int check_episodes = 2;
  std::uint64_t seed = 1;
};

}  // namespace

void register_export(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<ExportOptions>();
  auto* cmd = app.add_subcommand(
      "export",
      "Write a trained policy's control law for use outside gridrl (docs/export.md): each\n"
      "inverter's dead band, gains and limits in plain units (OUT/inverters.csv, OUT/law.json),\n"
      "the law as a dependency-free C99 header (OUT/gridrl_policy.h) with the inverters'\n"
      "parameters (OUT/gridrl_inverters.h), and check vectors: every inverter's inputs and\n"
      "outputs over evaluate's first episodes of the policy (OUT/check_vectors.csv), which\n"
      "OUT/check.c replays through the header, comparing bit for bit:\n"
      "  cc -std=c99 -O2 -o check OUT/check.c -lm && ./check OUT/check_vectors.csv\n"
      "The policy must be of the dead-band kind (the default method of gridrl train). The check\n"
      "vectors' problem is the one evaluate runs the policy on: its saved settings, with the\n"
      "options below given instead (warned about), and evaluate's --hours.");
  add_problem_options(cmd, &o->problem);
  cmd->add_option("policy", o->policy, "The directory gridrl train wrote (policy.json, checkpoint)")
      ->required();
  cmd->add_option("--out", o->out, "Directory to write (created)")->required();
  cmd->add_option("--check-episodes", o->check_episodes,
                  "Episodes of check vectors (evaluate's first N, from --seed; 0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--seed", o->seed, "Episode e of the check vectors uses seed + e, as evaluate")
      ->capture_default_str();
  cmd->callback([cmd, o, exit_code] {
    std::unique_ptr<control::Controller> controller = make_controller(
        "policy:" + o->policy, control::Priority::kReactive, cmd, true, &o->problem);
    auto& policy = dynamic_cast<rl::PolicyController&>(*controller);
    env::PvEnv env(problem::build_instance(o->problem));
    policy.reset(env);  // the environment's agents are the policy's
    const rl::PolicyLaw law = rl::policy_law(policy, env);
    rl::write_policy_law(law, o->out);
    std::printf(
        "wrote %s: the law of %zu inverters (inverters.csv, law.json, gridrl_policy.h, "
        "gridrl_inverters.h, check.c)\n",
        o->out.c_str(), law.inverters.size());
    if (o->check_episodes > 0) {
      const long long rows = rl::write_check_vectors(&policy, &env, o->check_episodes, o->seed,
                                                     o->out + "/check_vectors.csv");
      std::printf("wrote %s/check_vectors.csv: %lld inverter-steps of %d episodes (seed %llu)\n",
                  o->out.c_str(), rows, o->check_episodes,
                  static_cast<unsigned long long>(o->seed));
    }
    *exit_code = 0;
  });
}

}  // namespace gridrl::app
