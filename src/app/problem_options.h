// The options every command that builds the control problem shares (evaluate, bench env,
// train): which feeder and load data, which agents, and the problem's settings.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <memory>
#include <string>

#include "data/load_data.h"
#include "env/config.h"
#include "env/pv_env.h"

namespace gridrl::app {

struct ProblemOptions {
  std::string model;  // OpenDSS script; empty: the built-in feeder
  std::string loads;  // load-index CSV; required with --model
  std::uint64_t feeder_seed = 1;
  std::string scenario = "paper";
  std::string hours = "all";  // train | test | all (`gridrl train` defaults to train)
  env::EnvConfig config;
};

void add_problem_options(CLI::App* cmd, ProblemOptions* o);
// Reads the load data (or the built-in feeder's profiles) and checks the options.
std::shared_ptr<const data::LoadData> load_problem_data(const ProblemOptions& o);
env::FeederSpec feeder_spec(const ProblemOptions& o);
// The config with the scenario string applied.
env::EnvConfig problem_config(const ProblemOptions& o);

}  // namespace gridrl::app
