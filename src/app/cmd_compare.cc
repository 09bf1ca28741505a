// gridrl compare: several controllers on the same episodes, each judged against the oracle
// (the per-step optimum, docs/oracle.md): the optimality gap and the energy delivered.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/cli_support.h"
#include "app/commands.h"
#include "app/controllers.h"
#include "app/problem_options.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/log.h"
#include "common/strings.h"
#include "control/comparison.h"
#include "control/evaluate.h"

namespace gridrl::app {
namespace {

struct CompareOptions {
  problem::ProblemSettings problem;
  std::string controllers =
      "none,voltvar,voltvar-integral,voltvar-stable,voltwatt,voltvar-voltwatt,oracle";
  int episodes = 10;
  int certificate_episodes = -1;
  std::uint64_t seed = 1;
  bool json = false;
  std::string out;
};

// One entry of --controllers: a controller name with optional suffixes: "/active" or
// "/reactive" (who yields at the inverter limit, for the curves; reactive by default) and
// "/q-only" (P held at MPPT: the same episodes with --q-only). A policy trained with --q-only
// is evaluated so without the suffix.
struct Entry {
  std::string label, name;
  control::Priority priority = control::Priority::kReactive;
  bool q_only = false;
};

Entry parse_entry(const std::string& item) {
  Entry e;
  e.label = e.name = trim(item);
  if (e.name.rfind("policy:", 0) == 0) return e;  // a directory may hold a '/'
  std::vector<std::string> parts = split(e.name, "/");
  e.name = parts.empty() ? std::string() : parts[0];
  for (size_t k = 1; k < parts.size(); ++k) {
    if (parts[k] == "q-only") {
      e.q_only = true;
    } else if (parts[k] == "active" || parts[k] == "reactive") {
      e.priority = control::parse_priority(parts[k]);
    } else {
      throw Error("--controllers: '" + e.label + "': unknown suffix '/" + parts[k] +
                  "' (/active, /reactive, /q-only)");
    }
  }
  return e;
}

std::vector<Entry> parse_entries(const std::string& list) {
  std::vector<Entry> out;
  for (const std::string& item : split(list, ",")) {
    if (!trim(item).empty()) out.push_back(parse_entry(item));
  }
  if (out.empty()) throw Error("--controllers: no controller named");
  return out;
}

struct Row {
  Entry entry;
  control::EvaluationResult result;
  nlohmann::json json;  // evaluate --json's object, with the two figures below
  std::optional<double> gap, energy;
};

// The row's figures against the oracle's and MPPT's rows (none without them).
std::optional<double> optimality_gap(double r, const Row* oracle, const Row* mppt) {
  if (oracle == nullptr || mppt == nullptr) return std::nullopt;
  return control::optimality_gap(r, oracle->result.mean_episode_reward,
                                 mppt->result.mean_episode_reward);
}

std::optional<double> energy_vs_oracle(const control::EvaluationResult& r, const Row* oracle) {
  if (oracle == nullptr) return std::nullopt;
  return control::energy_vs_oracle(r.curtailment_fraction, oracle->result.curtailment_fraction);
}

nlohmann::json or_null(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

const Row* find_row(const std::vector<Row>& rows, const std::string& name) {
  for (const Row& r : rows) {
    if (r.entry.label == name) return &r;
  }
  return nullptr;
}

std::string percent(const std::optional<double>& v) {
  if (!v) return "-";
  char s[32];
  std::snprintf(s, sizeof s, "%.2f%%", 100 * *v);
  return s;
}

std::string rho_cell(const control::CertificateSummary& c) {
  if (c.episodes == 0) return "-";
  char s[32];
  std::snprintf(s, sizeof s, "%.3f%s", c.worst, c.stable() ? "" : "!");
  return s;
}

void print_table(const std::vector<Row>& rows, const CompareOptions& o) {
  const env::EnvConfig& c = o.problem.config;
  std::printf("%d episodes of %d steps (seed %llu), scenario %s, k %.3g, delta %.3g, mu %.3g%s\n",
              o.episodes, c.episode_steps, static_cast<unsigned long long>(o.seed),
              env::scenario_name(c.scenario), c.pv_scale, c.delta, c.mu,
              c.q_only ? ", Q only" : "");
  std::printf("%-26s %12s %8s %11s %12s %9s %8s %9s\n", "controller", "reward", "gap", "violations",
              "curtailment", "energy", "Q/S", "loop rho");
  for (const Row& r : rows) {
    const control::EvaluationResult& e = r.result;
    std::printf("%-26s %12.4f %8s %10.2f%% %11.2f%% %9s %+8.4f %9s\n", r.entry.label.c_str(),
                e.mean_episode_reward, percent(r.gap).c_str(), 100 * e.violation_fraction,
                100 * e.curtailment_fraction, percent(r.energy).c_str(), e.mean_q_over_s,
                rho_cell(e.certificate).c_str());
  }
  std::printf(
      "gap: (R_oracle - R) / (R_oracle - R_MPPT); energy: delivered / the oracle's;\n"
      "loop rho: the stability certificate's worst spectral radius (! unstable: >= 1)\n");
}

void write_csv(const std::vector<Row>& rows, const std::string& path) {
  std::string out =
      "controller,mean_episode_reward,optimality_gap,violation_fraction,curtailment_fraction,"
      "energy_vs_oracle,mean_q_over_s,v_min_pu,v_max_pu,powerflow_failures,"
      "loop_spectral_radius_worst,loop_spectral_radius_median\n";
  for (const Row& r : rows) {
    auto cell = [](const std::optional<double>& v) {
      return v ? nlohmann::json(*v).dump() : std::string();
    };
    const control::EvaluationResult& e = r.result;
    char line[512];
    const bool certified = e.certificate.episodes > 0;
    std::snprintf(line, sizeof line, "%s,%.10g,%s,%.10g,%.10g,%s,%.10g,%.10g,%.10g,%lld,%s,%s\n",
                  r.entry.label.c_str(), e.mean_episode_reward, cell(r.gap).c_str(),
                  e.violation_fraction, e.curtailment_fraction, cell(r.energy).c_str(),
                  e.mean_q_over_s, e.v_min_pu, e.v_max_pu, e.powerflow_failures,
                  certified ? cell(e.certificate.worst).c_str() : "",
                  certified ? cell(e.certificate.median).c_str() : "");
    out += line;
  }
  write_file_atomic(path, out);
}

// The environments the entries run on: the problem's, and the same with --q-only for the
// entries that hold P at MPPT. Episode e draws the same hour and p_env in both (the draws do not
// depend on q_only), so every controller meets the same episodes.
class Environments {
 public:
  explicit Environments(const problem::ProblemSettings& p)
      : instance_(problem::build_instance(p)) {}
  env::PvEnv* get(bool q_only) {
    auto& slot = q_only ? q_only_ : joint_;
    if (!slot) {
      env::EnvConfig c = instance_->config;
      c.q_only = c.q_only || q_only;
      slot = std::make_unique<env::PvEnv>(env::with_config(*instance_, c));
    }
    return slot.get();
  }

 private:
  std::shared_ptr<const env::Instance> instance_;
  std::unique_ptr<env::PvEnv> joint_, q_only_;
};

std::vector<Row> run_all(CLI::App* cmd, CompareOptions* o) {
  std::vector<Entry> entries = parse_entries(o->controllers);
  // Made first: the first policy's saved settings are the defaults of the options not given.
  std::vector<std::unique_ptr<control::Controller>> made;
  bool adopted = false;
  for (Entry& e : entries) {
    const bool policy = e.name.rfind("policy:", 0) == 0;
    made.push_back(make_controller(e.name, e.priority, cmd, policy && !adopted, &o->problem));
    adopted = adopted || policy;
    if (policy) e.q_only = e.q_only || policy_q_only(*made.back());
  }
  Environments envs(o->problem);
  control::EvaluationOptions eo;
  eo.episodes = o->episodes;
  eo.seed = o->seed;
  eo.certificate_episodes = o->certificate_episodes;
  std::vector<Row> rows;
  for (size_t k = 0; k < entries.size(); ++k) {
    env::PvEnv* env = envs.get(entries[k].q_only);
    if (!made[k]) made[k] = make_oracle(env);
    Row row{entries[k], control::evaluate(env, made[k].get(), eo), {}, {}, {}};
    if (log::level() <= log::Level::kWarn) {  // progress (stderr; -q hides it)
      std::fprintf(stderr, "compare: %zu/%zu %s on %d agents: reward %.4f (%.1f s)\n", k + 1,
                   entries.size(), entries[k].label.c_str(), env->num_agents(),
                   row.result.mean_episode_reward, row.result.wall_s);
    }
    row.result.controller = entries[k].label;
    warn_if_unstable(row.result);
    problem::ProblemSettings run = o->problem;
    run.config.q_only = run.config.q_only || entries[k].q_only;
    row.json = evaluation_json(row.result, run, o->episodes, o->seed, *made[k]);
    rows.push_back(std::move(row));
  }
  const Row* oracle = find_row(rows, kOracleName);
  const Row* mppt = find_row(rows, "none");
  for (Row& r : rows) {
    r.gap = optimality_gap(r.result.mean_episode_reward, oracle, mppt);
    r.energy = energy_vs_oracle(r.result, oracle);
    r.json["optimality_gap"] = or_null(r.gap);
    r.json["energy_vs_oracle"] = or_null(r.energy);
  }
  if (oracle && mppt && !optimality_gap(0, oracle, mppt)) {
    log::warn("MPPT is already optimal on these episodes: no optimality gap to report");
  }
  return rows;
}

}  // namespace

void register_compare(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<CompareOptions>();
  auto* cmd = app.add_subcommand(
      "compare",
      "Run several controllers on the same episodes and judge each against the oracle, each\n"
      "step's optimum with full information (docs/oracle.md): the optimality gap\n"
      "(R_oracle - R) / (R_oracle - R_MPPT), 0 at the optimum and 1 at MPPT, and the energy\n"
      "delivered as a share of the oracle's. The gap needs `none` and `oracle` in the list.");
  add_problem_options(cmd, &o->problem);
  cmd->add_option("--controllers", o->controllers,
                  "Comma-separated: none, voltvar, voltvar-integral, voltvar-stable, voltwatt, "
                  "voltvar-voltwatt "
                  "(add /active for active priority), oracle, policy:DIR; /q-only holds P at MPPT")
      ->capture_default_str();
  cmd->add_option("--episodes", o->episodes, "Episodes (the same for every controller)")
      ->capture_default_str()
      ->check(whole_at_least(1, "episodes to run"));
  cmd->add_option("--seed", o->seed, "Episode e uses seed + e")->capture_default_str();
  cmd->add_option("--certificate-episodes", o->certificate_episodes,
                  "Episodes whose start gets the stability certificate: the first N (-1: all, "
                  "0: none)")
      ->capture_default_str()
      ->check(CLI::Range(-1, 1000000));
  cmd->add_flag("--json", o->json, "Last stdout line: one JSON object with the results");
  cmd->add_option("--out", o->out, "Directory for compare.csv and summary.json (created)");
  cmd->callback([cmd, o, exit_code] {
    const std::vector<Row> rows = run_all(cmd, o.get());
    nlohmann::json j = problem::to_json(o->problem);
    j["episodes"] = o->episodes;
    j["seed"] = o->seed;
    j["controllers"] = nlohmann::json::array();
    for (const Row& r : rows) j["controllers"].push_back(r.json);
    if (!o->out.empty()) {
      std::filesystem::create_directories(o->out);
      write_csv(rows, o->out + "/compare.csv");
      write_file_atomic(o->out + "/summary.json", j.dump(2) + "\n");
    }
    print_table(rows, *o);
    if (o->json) std::printf("%s\n", j.dump().c_str());
    *exit_code = 0;
  });
}

}  // namespace gridrl::app
