// What a run was set up with, as the figures name it: feeder, k, delta, scenario and (for
// learned policies) the mode, read from evaluate's summary.json or train's policy.json. Titles
// give what all runs of a figure share; labels what differs.
#pragma once

#include <string>
#include <vector>

namespace gridrl::report {

struct RunSettings {
  std::string feeder;    // "built-in feeder", "iowa240/Master.dss"; empty: unknown
  std::string k, delta;  // as printed ("2", "0.03"); empty: unknown
  std::string scenario;  // "paper", "solar"; empty: unknown
  std::string mode;      // "joint P/Q", "Q only"; empty: not a learned policy, or unknown
};

// From evaluate's summary.json (mode only for policy:DIR controllers); all empty when the
// file does not exist. Malformed JSON is an Error naming the file.
RunSettings settings_from_summary(const std::string& path);
// From train's policy.json (always a learned policy); all empty when it does not exist.
RunSettings settings_from_policy(const std::string& path);

// "iowa240/Master.dss, k 2, δ 0.03, paper scenario, joint P/Q": the fields every run has
// alike (and knows); empty when none is.
std::string shared_text(const std::vector<RunSettings>& runs);
// The fields of runs[i] that differ between the runs ("k 4, δ 0.05"); empty when none does.
std::string own_text(const std::vector<RunSettings>& runs, size_t i);

// The name a figure shows for a controller: "MPPT (none)" for none, else the name as given.
std::string display_name(const std::string& controller);

// A feeder script's path as a figure names it: the last folders that say which feeder it is
// and the file ("../shared/data/iowa240/opendss/Master.dss" -> "iowa240/Master.dss"); an
// empty path or "builtin" is "built-in feeder".
std::string feeder_text(const std::string& model);

}  // namespace gridrl::report
