#include "app/saved_settings.h"

namespace gridrl::app {
namespace {

// A given option's JSON key ("pv_scale" for --pv-scale); "" when it was not given or has no
// long name.
std::string given_key(const CLI::Option& opt) {
  if (opt.count() == 0 || opt.get_lnames().empty()) return "";
  std::string key = opt.get_lnames()[0];
  for (char& c : key) c = c == '-' ? '_' : c;
  return key;
}

}  // namespace

std::vector<std::string> given_keys(const CLI::App* cmd) {
  std::vector<std::string> keys;
  for (const CLI::Option* opt : cmd->get_options()) {
    const std::string key = given_key(*opt);
    if (!key.empty()) keys.push_back(key);
  }
  return keys;
}

std::vector<Difference> differences(const CLI::App* cmd, const nlohmann::json& given_json,
                                    const nlohmann::json& saved_json) {
  return problem::differences(given_keys(cmd), given_json, saved_json);
}

std::vector<Difference> adopt_saved_problem(CLI::App* cmd, const problem::ProblemSettings& saved,
                                            problem::ProblemSettings* o) {
  // Not the hours: a policy trained on --hours train is judged on the command's own --hours
  // (evaluate: all unless told test).
  const env::HourSet own_hours = o->config.hours;
  *o = saved;
  o->config.hours = own_hours;
  // The given options store their parsed values again (CLI11 reruns the option's callback,
  // which writes the bound variable), over the saved ones.
  const nlohmann::json saved_json = problem::to_json(saved);
  for (CLI::Option* opt : cmd->get_options()) {
    const std::string key = given_key(*opt);
    if (!key.empty() && saved_json.contains(key)) opt->run_callback();
  }
  return differences(cmd, problem::to_json(*o), saved_json);
}

}  // namespace gridrl::app
