// One control problem made ready to run: where the feeder comes from, the settings, the load
// data and, when the regulators follow the year, the control state of every row of the data
// (hourly_controls.h). Built once and shared read-only by everything that runs the problem: a
// vector env's K environments, evaluation, the oracle, training and Python.
//
//   auto instance = make_instance(feeder, data, config);  // checks, then the regulator pass
//   PvEnv a(instance), b(instance);                        // each compiles its own feeder
//
// Each environment still compiles its own copy of the feeder: taps, injections and voltages
// change episode by episode.
#pragma once

#include <memory>

#include "data/load_data.h"
#include "env/config.h"
#include "env/hourly_controls.h"
#include "powerflow/solver.h"
#include "session/feeder.h"

namespace gridrl::env {

using session::FeederSpec;  // the script, or the built-in feeder (session/feeder.h)

struct Instance {
  FeederSpec feeder;
  EnvConfig config;
  std::shared_ptr<const data::LoadData> data;
  // Per row of the data (null: settle_regulators off, or nothing for a control to move; every
  // reset then restores the script's own state).
  std::shared_ptr<const HourlyControls> hourly;
};

// Checks the settings against the data (Error saying what is wrong: a setting out of range, no
// data, too few rows for the hour set), then, with settle_regulators, runs the regulator pass on
// a copy of the feeder of its own.
std::shared_ptr<const Instance> make_instance(const FeederSpec& feeder,
                                              std::shared_ptr<const data::LoadData> data,
                                              const EnvConfig& config);
// The same feeder and data under other settings: the row states are shared when the settings
// they depend on (settle_regulators, tolerance_pu, max_iterations) are those of `base`, and
// computed anew otherwise.
std::shared_ptr<const Instance> with_config(const Instance& base, const EnvConfig& config);

// The power flow's options the settings ask for (every solve of the problem uses them).
powerflow::SolveOptions solve_options_for(const EnvConfig& config);

}  // namespace gridrl::env
