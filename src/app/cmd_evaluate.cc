// gridrl evaluate: run a controller on the control problem and report how it does.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/cli_support.h"
#include "app/commands.h"
#include "app/controllers.h"
#include "app/problem_options.h"
#include "common/atomic_file.h"
#include "common/log.h"
#include "control/evaluate.h"
#include "data/load_profiles.h"
#include "oracle/oracle_controller.h"

namespace gridrl::app {
namespace {

struct EvaluateOptions {
  problem::ProblemSettings problem;
  std::string controller = "none";
  int episodes = 10;
  std::uint64_t seed = 1;
  std::string priority = "reactive";
  bool json = false;
  std::string out;
  int certificate_episodes = -1;
};

nlohmann::json json_of(const control::EvaluationResult& r, const EvaluateOptions& o,
                       const control::Controller& c) {
  return evaluation_json(r, o.problem, o.episodes, o.seed, c);
}

void print_table(const control::EvaluationResult& r, const env::EnvConfig& c, int episodes) {
  std::printf("controller               %s (%d agents, %d episodes of %d steps)\n",
              r.controller.c_str(), r.agents, episodes, c.episode_steps);
  std::printf("settings                 scenario %s, k %.3g, R %.4g, delta %.3g, mu %.3g%s\n",
              env::scenario_name(c.scenario), c.pv_scale, c.inverter_ratio, c.delta, c.mu,
              c.q_only ? ", Q only (P at MPPT)" : "");
  std::printf("mean episode reward      %.4f\n", r.mean_episode_reward);
  std::printf(
      "violations               %.2f%% of bus-steps outside 1 +- %.3g (%.2f%% at the "
      "last step)\n",
      100 * r.violation_fraction, c.delta, 100 * r.final_violation_fraction);
  std::printf("voltage range            %.4f .. %.4f pu\n", r.v_min_pu, r.v_max_pu);
  std::printf("P / p_env                %.4f (curtailment %.2f%% of available energy)\n",
              r.mean_p_over_penv, 100 * r.curtailment_fraction);
  std::printf("Q / S                    %.4f (mean, + = injecting)\n", r.mean_q_over_s);
  std::printf("power-flow failures      %lld\n", r.powerflow_failures);
  std::printf("loop stability           %s\n", control::describe(r.certificate).c_str());
  std::printf("time                     %.2f s (%.0f env steps/s)\n", r.wall_s,
              r.wall_s > 0 ? r.env_steps / r.wall_s : 0.0);
}

}  // namespace

void register_evaluate(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<EvaluateOptions>();
  auto* cmd = app.add_subcommand(
      "evaluate",
      "Run a controller for N episodes of the PV control problem (100 steps of 10 ms on a random\n"
      "row of load data -- an hour, or a minute of 1-minute LoadShapes -- p_env drawn per\n"
      "bus) and report reward, voltage violations,\n"
      "curtailment and reactive power. Controllers: none (MPPT, unity pf), voltvar,\n"
      "voltvar-integral, voltwatt, voltvar-voltwatt (IEEE 1547-2018 Category B curves),\n"
      "voltvar-stable (integral Volt-VAR with gains chosen from the feeder's sensitivities so\n"
      "that the loop is stable, docs/stability.md), oracle\n"
      "(each step's optimum with full information, docs/oracle.md; slow: a yardstick), or\n"
      "policy:DIR, the policy gridrl train wrote to DIR: its saved problem settings (feeder,\n"
      "loads, agents, mu, delta, k, scenario, q-only, ...) are then the defaults, and an option\n"
      "given with another value is used with a warning. Every local controller also gets the\n"
      "stability certificate: the spectral radius of its closed loop's Jacobian at each\n"
      "episode's start (docs/stability.md); below 1 it settles, above 1 it oscillates.");
  add_problem_options(cmd, &o->problem);
  cmd->add_option(
         "--controller", o->controller,
         "none | voltvar | voltvar-integral | voltvar-stable | voltwatt | voltvar-voltwatt | "
         "oracle | policy:DIR")
      ->capture_default_str();
  cmd->add_option("--episodes", o->episodes, "Episodes")
      ->capture_default_str()
      ->check(whole_at_least(1, "episodes to run"));
  cmd->add_option("--seed", o->seed, "Episode e uses seed + e")->capture_default_str();
  cmd->add_option("--priority", o->priority,
                  "Who yields at the inverter limit for the curves: reactive (curtail P) or active")
      ->check(CLI::IsMember({"reactive", "active"}))
      ->capture_default_str();
  cmd->add_option("--certificate-episodes", o->certificate_episodes,
                  "Episodes whose start gets the stability certificate: the first N (-1: all, "
                  "0: none; each costs a linearization and an eigenvalue problem)")
      ->capture_default_str()
      ->check(CLI::Range(-1, 1000000));
  cmd->add_flag("--json", o->json, "Last stdout line: one JSON object with the results");
  cmd->add_option(
      "--out", o->out,
      "Directory for episodes.csv, buses.csv, final_states.csv and summary.json (created), "
      "and profile_map.csv with synthesized load data (--load-profiles)");
  cmd->callback([cmd, o, exit_code] {
    std::unique_ptr<control::Controller> controller = make_controller(
        o->controller, control::parse_priority(o->priority), cmd, true, &o->problem);
    std::vector<data::ProfileAssignment> profile_map;
    env::PvEnv env(problem::build_instance(o->problem, &profile_map));
    const env::EnvConfig& config = env.config();
    if (!controller) controller = make_oracle(&env);
    log::info("evaluating " + controller->name() + " on " + std::to_string(env.num_agents()) +
              " agents");
    control::EvaluationOptions eo;
    eo.episodes = o->episodes;
    eo.seed = o->seed;
    eo.certificate_episodes = o->certificate_episodes;
    const control::EvaluationResult r = control::evaluate(&env, controller.get(), eo);
    warn_if_unstable(r);
    if (!o->out.empty()) {
      std::filesystem::create_directories(o->out);
      control::write_episode_csv(r, o->out + "/episodes.csv");
      control::write_bus_csv(r, o->out + "/buses.csv");
      control::write_final_state_csv(r, env, o->out + "/final_states.csv");
      write_file_atomic(o->out + "/summary.json", json_of(r, *o, *controller).dump(2) + "\n");
      if (!profile_map.empty()) {
        data::write_profile_map(profile_map, o->out + "/profile_map.csv");
      }
    }
    print_table(r, config, o->episodes);
    if (const auto* oc = dynamic_cast<const oracle::OracleController*>(controller.get())) {
      std::printf("oracle cost              %s\n", oracle::describe(oc->stats()).c_str());
    }
    if (o->json) std::printf("%s\n", json_of(r, *o, *controller).dump().c_str());
    *exit_code = 0;
  });
}

}  // namespace gridrl::app
