#include "app/problem_options.h"

#include <cstdint>
#include <string>
#include <type_traits>

#include "app/setting_options.h"

namespace gridrl::app {
void add_problem_options(CLI::App* cmd, problem::ProblemSettings* p) {
  problem::visit_problem(*p, [cmd](const Setting& s, auto& value) {
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, std::map<std::string, double>>) {
      (void)s;  // mu_per_load: JSON and Python only
    } else {
      add_setting(cmd, s, value);
    }
  });
}

}  // namespace gridrl::app
