// gridrl bench: timing of the hot paths, as docs/benchmarks.md records them.
#include "app/commands.h"

namespace gridrl::app {

void register_bench(CLI::App& app, int* exit_code) {
  (void)app;
  (void)exit_code;
}

}  // namespace gridrl::app
