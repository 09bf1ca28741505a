// The rules of a training run's directory and of continuing a run (`gridrl train --resume DIR`,
// docs/learning.md "Determinism and resume"), for every front end: a run keeps its settings,
// continues to its saved target unless told another, and a new run never starts over an old one.
#pragma once

#include <string>
#include <vector>

#include "env/instance.h"
#include "rl/settings.h"

namespace gridrl::rl {

// The directory a run writes: `out` for a new run, `resume` to continue one. Throws Error when
// neither is given, or both and they differ.
std::string run_directory(const std::string& out, const std::string& resume);

// A new run may not start in `dir` when it already holds one (DIR/checkpoint.pt): Error naming
// --resume DIR and another --out.
void check_new_run_directory(const std::string& dir);

// The settings a run in `dir` continues with: those of DIR/policy.json. `requested` are the
// settings the front end's options make and `given_keys` the JSON keys of the options it was
// given ("pv_scale", "iterations"; see problem::differences); a given setting whose value
// contradicts the saved one is an Error naming each. "iterations" given: the run continues to
// requested.target_iterations; otherwise to its saved target (a file without one: to
// requested.target_iterations, with a warning).
TrainSettings resumed_settings(const std::string& dir, const TrainSettings& requested,
                               const std::vector<std::string>& given_keys);

// Agents given to a resumed run (e.g. "all" or "16"): the loads they select on `instance` must
// be the run's `load_names`, in order; Error otherwise.
void check_resumed_agents(const std::string& dir, const env::Instance& instance,
                          const env::AgentChoice& agents,
                          const std::vector<std::string>& load_names);

}  // namespace gridrl::rl
