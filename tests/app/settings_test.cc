// Every option reaches what it configures, or is an error: train --config FILE, and a policy's
// saved settings as the defaults of evaluate --controller policy:DIR and train --resume DIR.
// Trainings here are tiny (64 steps, 8-step episodes, on the built-in feeder).
#include "rl/settings.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "cli_run.h"
#include "problem/problem.h"
#include "test_support.h"

namespace {

using gridrl::testing::CliRun;
using gridrl::testing::one_line_error;
using gridrl::testing::ScriptDir;
using gridrl::testing::slurp;

const std::string kTiny =
    " --steps-per-update 64 --num-envs 1 --minibatch-size 16 --epochs 1 --episode-steps 8 ";

nlohmann::json json_file(const std::string& path) { return nlohmann::json::parse(slurp(path)); }

// The JSON object on the last line of stdout (evaluate --json).
nlohmann::json last_json_line(const std::string& out) {
  const size_t end = out.find_last_not_of('\n');
  const size_t begin = out.rfind('\n', end);
  return nlohmann::json::parse(out.substr(begin == std::string::npos ? 0 : begin + 1));
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(CliConfig, ConfigFileIsReadValidatedAndOverridden) {
  ScriptDir d;
  d.write("c.json",
          "{\"pv_scale\": 3, \"delta\": 0.05, \"iterations\": 1, \"steps-per-update\": 64,"
          " \"num_envs\": 1, \"minibatch_size\": 16, \"epochs\": 1, \"episode_steps\": 8,"
          " \"q_only\": true}");
  const CliRun r = run_cli(d, "train --config c.json --delta 0.04 --out run --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json p = json_file(d.path("run/policy.json"));
  EXPECT_EQ(p["problem"]["pv_scale"], 3.0);
  EXPECT_EQ(p["problem"]["delta"], 0.04);  // the command line wins
  EXPECT_EQ(p["problem"]["q_only"], true);
  EXPECT_EQ(p["ppo"]["steps_per_update"], 64);
  EXPECT_EQ(p["iteration"], 1);
  EXPECT_EQ(p["target_iterations"], 1);
}

TEST(CliConfig, BadConfigFilesAreOneLineErrors) {
  ScriptDir d;
  const struct {
    std::string name, text, expect;
  } cases[] = {
      {"typo.json", "{\"pv_scael\": 3}",
       "typo.json: unknown key \"pv_scael\" (did you mean "
       "\"pv_scale\"?)"},
      {"junk.json", "{\"pv_scale\": 3", "junk.json: not valid JSON"},
      {"array.json", "[1, 2]", "array.json: the --config file must hold one JSON object"},
      {"range.json", "{\"iterations\": 0}",
       "range.json: key \"iterations\": --iterations: must "
       "be a whole number >= 1"},
      {"nested.json", "{\"ppo\": {\"epochs\": 2}}", "nested.json: unknown key \"ppo\""},
      {"self.json", "{\"config\": \"other.json\"}", "self.json: unknown key \"config\""},
  };
  for (const auto& c : cases) {
    d.write(c.name, c.text);
    const CliRun r = run_cli(d, "train --config " + c.name + " --out run");
    EXPECT_TRUE(one_line_error(r)) << c.name;
    EXPECT_TRUE(has(r.err, c.expect)) << c.name << ": " << r.err;
  }
  const CliRun r = run_cli(d, "train --config missing.json --out run");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "missing.json: cannot open the --config file")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(d.path("run/checkpoint.pt")));
}

// The policy kind's defaults, which an option (or a --config key) given overrides: deadband
// bootstraps where an episode's steps run out and caps its gains; the paper's networks do
// neither. A resumed run keeps what it was trained with.
TEST(CliTrain, PolicyDependentDefaultsAreSavedAndGivenValuesWin) {
  ScriptDir d;
  const auto ppo_of = [&](const std::string& args, const std::string& out) {
    const CliRun r = run_cli(d, "train --iterations 1 --quiet --out " + out + kTiny + args);
    EXPECT_EQ(r.status, 0) << r.err;
    return json_file(d.path(out + "/policy.json"))["ppo"];
  };
  nlohmann::json p = ppo_of("", "deadband");
  EXPECT_EQ(p["bootstrap_truncated"], true);
  EXPECT_EQ(p["gain_budget"], 0.7);
  EXPECT_EQ(p["gain_caps"], "per-agent");
  EXPECT_EQ(p["init_log_std"], -2.5);
  p = ppo_of("--policy decentralized --reward global", "paper");
  EXPECT_EQ(p["bootstrap_truncated"], false);
  EXPECT_EQ(p["gain_budget"], 0.0);
  EXPECT_EQ(p["gain_caps"], "uniform");
  EXPECT_EQ(p["init_log_std"], 0.0);
  EXPECT_EQ(ppo_of("--bootstrap-truncated false", "off")["bootstrap_truncated"], false);
  EXPECT_EQ(ppo_of("--gain-caps uniform", "uniform")["gain_caps"], "uniform");
  EXPECT_EQ(ppo_of("--policy centralized --bootstrap-truncated true", "on")["bootstrap_truncated"],
            true);
  d.write("c.json", "{\"bootstrap_truncated\": false}");
  EXPECT_EQ(ppo_of("--config c.json", "config")["bootstrap_truncated"], false);
  // Resumed without the option, the run keeps its terminal ends; given the other value, an
  // error naming it.
  CliRun r = run_cli(d, "train --resume off --iterations 2 --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_file(d.path("off/policy.json"))["ppo"]["bootstrap_truncated"], false);
  r = run_cli(d, "train --resume off --iterations 3 --bootstrap-truncated true --quiet");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "bootstrap")) << r.err;
}

// Where the rule's gains must be lowered (the built-in feeder at 8x its peak load in PV, the
// demo's hard case) the default weights the caps per agent and says so; --gain-caps uniform
// keeps one factor; where the rule is inside the margin (the built-in feeder as it is) the
// per-agent default gives the uniform caps, lowering nothing.
TEST(CliTrain, GainCapsArePerAgentOnlyWhereTheRuleMustBeLowered) {
  ScriptDir d;
  const std::string hard = " --scenario solar --pv-scale 8" + kTiny;
  CliRun r = run_cli(d, "train --iterations 1 --out per-agent" + hard);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.err, "stability edge, per agent: Q ")) << r.err;
  EXPECT_EQ(json_file(d.path("per-agent/policy.json"))["ppo"]["gain_caps"], "per-agent");
  r = run_cli(d, "train --iterations 1 --gain-caps uniform --out uniform" + hard);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(has(r.err, "per agent")) << r.err;
  EXPECT_TRUE(has(r.err, "x the rule's; 150 of 150 agents start below")) << r.err;
  r = run_cli(d, "train --iterations 1 --out easy" + kTiny);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(has(r.err, "per agent")) << r.err;
  EXPECT_TRUE(has(r.err, "0 of 150 agents start below")) << r.err;
}

class CliPolicy : public ::testing::Test {
 protected:
  void SetUp() override {
    const CliRun r = run_cli(
        d_, "train --q-only --pv-scale 4 --delta 0.05 --iterations 1 --quiet --out run" + kTiny);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  ScriptDir d_;
};

TEST_F(CliPolicy, EvaluateTakesThePolicysSettings) {
  CliRun r = run_cli(d_, "evaluate --controller policy:run --episodes 2 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");  // nothing contradicts the policy, nothing to warn about
  nlohmann::json j = last_json_line(r.out);
  EXPECT_EQ(j["pv_scale"], 4.0);
  EXPECT_EQ(j["delta"], 0.05);
  EXPECT_EQ(j["q_only"], true);
  EXPECT_EQ(j["episode_steps"], 8);
  EXPECT_EQ(j["agents"], 150);
  // An explicit option that differs is used, with a warning naming it and the saved value.
  r = run_cli(d_, "evaluate --controller policy:run --episodes 2 --delta 0.03 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  j = last_json_line(r.out);
  EXPECT_EQ(j["delta"], 0.03);
  EXPECT_EQ(j["pv_scale"], 4.0);
  EXPECT_TRUE(has(r.err,
                  "warning: evaluating policy run with settings other than it was "
                  "trained with: --delta 0.03 (saved: 0.05)"))
      << r.err;
  // Other agents than the policy's cannot run it.
  r = run_cli(d_, "evaluate --controller policy:run --episodes 1 --agents 10");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "trained for 150 agents, the environment has 10 (omit --model")) << r.err;
  // The same value given explicitly is no contradiction.
  r = run_cli(d_, "evaluate --controller policy:run --episodes 1 --pv-scale 4 --q-only");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
}

TEST(CliInverterRatio, ReachesPolicyJsonAndEvaluateAndBadValuesAreErrors) {
  ScriptDir d;
  CliRun r = run_cli(d, "train --inverter-ratio 1.05 --iterations 1 --quiet --out run" + kTiny);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_file(d.path("run/policy.json"))["problem"]["inverter_ratio"], 1.05);
  r = run_cli(d, "evaluate --controller policy:run --episodes 1 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(last_json_line(r.out)["inverter_ratio"], 1.05);
  r = run_cli(d, "evaluate --episodes 1 --inverter-ratio 1 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(last_json_line(r.out)["inverter_ratio"], 1.0);
  for (const char* bad : {"0.9", "nan", "inf"}) {
    r = run_cli(d, std::string("evaluate --episodes 1 --inverter-ratio ") + bad);
    EXPECT_TRUE(one_line_error(r)) << bad;
    EXPECT_TRUE(has(r.err, "inverter-ratio")) << r.err;
    EXPECT_TRUE(has(r.err, "largest p_env")) << r.err;
  }
}

TEST_F(CliPolicy, ResumeKeepsTheRunsSettingsAndContinuesToItsTarget) {
  // Resume to 2 iterations: the run's k, delta, q-only and steps per update are kept.
  CliRun r = run_cli(d_, "train --resume run --iterations 2 --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  nlohmann::json p = json_file(d_.path("run/policy.json"));
  EXPECT_EQ(p["iteration"], 2);
  EXPECT_EQ(p["target_iterations"], 2);
  EXPECT_EQ(p["problem"]["pv_scale"], 4.0);
  EXPECT_EQ(p["problem"]["q_only"], true);
  EXPECT_EQ(p["ppo"]["steps_per_update"], 64);
  // A run stopped before its target (as if killed): --resume alone goes on to the target, not
  // to the default 10.
  p["target_iterations"] = 3;
  d_.write("run/policy.json", p.dump(2));
  r = run_cli(d_, "train --resume run --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  p = json_file(d_.path("run/policy.json"));
  EXPECT_EQ(p["iteration"], 3);
  EXPECT_EQ(p["target_iterations"], 3);
  // At its target, resuming again does nothing and says so.
  r = run_cli(d_, "train --resume run --quiet");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.err, "already trained 3 iterations")) << r.err;
  // Repeating the run's own options is fine; contradicting them is an error.
  r = run_cli(d_, "train --resume run --pv-scale 4 --q-only --agents all --quiet" + kTiny);
  EXPECT_EQ(r.status, 0) << r.err;
  r = run_cli(d_, "train --resume run --pv-scale 2 --steps-per-update 128");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "--pv-scale 2.0 (saved: 4.0)")) << r.err;
  EXPECT_TRUE(has(r.err, "--steps-per-update 128 (saved: 64)")) << r.err;
  r = run_cli(d_, "train --resume run --agents 10");
  EXPECT_TRUE(one_line_error(r));
  EXPECT_TRUE(has(r.err, "--agents 10 selects 10 loads, not the run's 150")) << r.err;
  p = json_file(d_.path("run/policy.json"));
  EXPECT_EQ(p["iteration"], 3);  // the refused resumes trained nothing
}

}  // namespace

namespace {

// The one declaration of the problem's settings (problem::visit_problem) is what the CLI, the
// JSON mapping and the validation read: every flagged setting is an option of evaluate and
// train, every setting a JSON key that round-trips, and an out-of-range value of any bounded
// setting is refused by the settings' own check with the setting's name.
TEST(ProblemSettings, EveryDeclaredSettingIsAnOptionAJsonKeyAndChecked) {
  ScriptDir d;
  const std::string evaluate_help = run_cli(d, "evaluate --help").out;
  const std::string train_help = run_cli(d, "train --help").out;
  const nlohmann::json schema = gridrl::problem::settings_schema();
  gridrl::problem::ProblemSettings p;
  p.load_profiles = gridrl::data::ProfileSource::builtin();  // so that to_json keeps the
                                                             // synthesized data's two keys
  const nlohmann::json j = gridrl::problem::to_json(p);
  int flagged = 0;
  for (const nlohmann::json& s : schema) {
    const std::string key = s["key"];
    EXPECT_TRUE(j.contains(key)) << key;
    if (key != "load_profiles") {
      EXPECT_EQ(j.value(key, nlohmann::json()), s["default"]) << key;
    }
    if (s.contains("flag")) {
      ++flagged;
      const std::string flag = s["flag"];
      EXPECT_TRUE(has(evaluate_help, flag + " ")) << flag;
      EXPECT_TRUE(has(train_help, flag + " ")) << flag;
    }
  }
  EXPECT_EQ(j.size(), schema.size()) << "a JSON key without a declaration";
  EXPECT_GE(flagged, 14);
  const gridrl::problem::ProblemSettings defaults;
  EXPECT_EQ(gridrl::problem::to_json(gridrl::problem::problem_from_json(j, defaults)), j);

  gridrl::env::EnvConfig defaults_config;
  gridrl::env::visit_config(defaults_config, [](const gridrl::Setting& s, const auto& value) {
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      if (!s.bounded()) return;
      const T bad = static_cast<T>(std::isfinite(s.low) ? s.low - 1 : s.high + 1);
      gridrl::env::EnvConfig c;  // the defaults, this one setting out of range
      gridrl::env::visit_config(c, [&](const gridrl::Setting& t, auto& v) {
        if constexpr (std::is_same_v<std::decay_t<decltype(v)>, T>) {
          if (std::string(t.key) == s.key) v = bad;
        }
      });
      std::string why;
      EXPECT_FALSE(c.IsValid(&why)) << s.key;
      EXPECT_TRUE(has(why, s.key)) << why;
    }
  });
}

// PPO's settings are declared once too (rl::visit_ppo_options): each is an option of train
// (and in docs/learning.md's table of them), a key of policy.json's "ppo" that round-trips,
// and an out-of-range value is refused by PpoOptions::IsValid with the setting's name.
TEST(PpoSettings, EveryDeclaredSettingIsAnOptionAJsonKeyDocumentedAndChecked) {
  ScriptDir d;
  const std::string train_help = run_cli(d, "train --help").out;
  const std::string learning = slurp(GRIDRL_SOURCE_DIR "/docs/learning.md");
  gridrl::rl::TrainSettings settings;
  const nlohmann::json ppo = gridrl::rl::to_json(settings, gridrl::rl::PolicyFacts{})["ppo"];
  int declared = 0;
  const gridrl::rl::PpoOptions defaults;
  gridrl::rl::visit_ppo_options(defaults, [&](const gridrl::Setting& s, const auto& value) {
    ++declared;
    ASSERT_NE(s.flag, nullptr) << s.key;
    const std::string flag = s.flag;
    EXPECT_TRUE(has(train_help, flag + " ")) << flag;
    EXPECT_TRUE(has(learning, "`" + flag + "`")) << flag << " is not in docs/learning.md";
    EXPECT_TRUE(ppo.contains(s.key)) << s.key;
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      if (!s.bounded()) return;
      const double bad_value = std::isfinite(s.low)    ? s.low - 1
                               : std::isfinite(s.high) ? s.high + 1
                                                       : NAN;
      gridrl::rl::PpoOptions o;  // the defaults, this one setting out of range
      gridrl::rl::visit_ppo_options(o, [&](const gridrl::Setting& t, auto& v) {
        if constexpr (std::is_same_v<std::decay_t<decltype(v)>, T>) {
          if (std::string(t.key) == s.key) v = static_cast<T>(bad_value);
        }
      });
      std::string why;
      EXPECT_FALSE(o.IsValid(&why)) << s.key;
      EXPECT_TRUE(has(why, s.key)) << why;
    }
  });
  EXPECT_EQ(static_cast<int>(ppo.size()), declared) << "a JSON key without a declaration";
  EXPECT_GE(declared, 20);
  settings.ppo.gamma = 0.5;
  settings.ppo.reward = gridrl::rl::RewardMode::kLocal;
  settings.ppo.norm_adv = false;
  const nlohmann::json j = gridrl::rl::to_json(settings, gridrl::rl::PolicyFacts{});
  EXPECT_EQ(
      gridrl::rl::to_json(gridrl::rl::settings_from_json(j, "p.json"), gridrl::rl::PolicyFacts{}),
      j);
}

}  // namespace

namespace {

// SIGTERM (as Ctrl-C, or a scheduler's end of job) during train: the run says where it stands
// and how to continue, exits with 128 + 15, and --resume continues from its last iteration.
TEST(CliTrain, AnInterruptedRunSaysHowToContinueAndResumes) {
  ScriptDir d;
  const std::string gridrl = "'" GRIDRL_BINARY_DIR "/gridrl'";
  // A minute at most for the first checkpoint: a run that fails early ends the wait (and the
  // status check says so) instead of hanging the suite.
  const std::string script =
      "cd '" + d.str() + "' && (" + gridrl + " train --iterations 500" + kTiny +
      "--out run --quiet 2>err.txt & pid=$!; " +
      "for i in $(seq 600); do [ -f run/checkpoint.pt ] && break; sleep 0.1; done; " +
      "kill -TERM $pid; wait $pid; echo $? > status.txt)";
  ASSERT_EQ(std::system(script.c_str()), 0);
  EXPECT_EQ(slurp(d.path("status.txt")), "143\n");
  const std::string err = slurp(d.path("err.txt"));
  EXPECT_TRUE(has(err, "train: interrupted; run holds iteration ")) << err;
  EXPECT_TRUE(has(err, " of 500; continue with: gridrl train --resume run")) << err;
  const int done = json_file(d.path("run/policy.json"))["iteration"];
  // The note follows each save; a signal in the microseconds between a save and the note's
  // update finds the note one iteration behind (an understatement: nothing is lost).
  EXPECT_TRUE(has(err, "holds iteration " + std::to_string(done) + " ") ||
              has(err, "holds iteration " + std::to_string(done - 1) + " "))
      << err << done;
  const CliRun r = gridrl::testing::run_cli(
      d, "train --resume run --iterations " + std::to_string(done + 1) + " --quiet");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_file(d.path("run/policy.json"))["iteration"], done + 1);
}

// policy.json is written before the first iteration: a run stopped before its first checkpoint
// leaves a directory --resume starts again from iteration 0 with the saved settings, to the
// same numbers as the run uninterrupted.
TEST(CliTrain, ARunStoppedBeforeItsFirstCheckpointResumesFromItsStart) {
  ScriptDir d;
  ASSERT_EQ(run_cli(d, "train --iterations 1 --seed 5 --out run" + kTiny + "--quiet").status, 0);
  const std::vector<std::string> whole =
      gridrl::test_support::metrics_without_timings(slurp(d.path("run/metrics.csv")));
  std::filesystem::remove(d.path("run/checkpoint.pt"));
  std::filesystem::remove(d.path("run/metrics.csv"));
  const CliRun r = run_cli(d, "train --resume run");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.err, "holds no finished iteration yet; starting at iteration 0")) << r.err;
  EXPECT_EQ(gridrl::test_support::metrics_without_timings(slurp(d.path("run/metrics.csv"))), whole);
  EXPECT_TRUE(std::filesystem::exists(d.path("run/checkpoint.pt")));
}

}  // namespace
