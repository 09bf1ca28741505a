#include "powerflow/tap_export.h"

#include <cstdio>

#include "common/error.h"
#include "powerflow/control_devices.h"

namespace gridrl::powerflow {

std::string taps_file_name(const std::string& circuit_name) {
  return circuit_name + "_EXP_Taps.csv";
}

std::string export_taps_csv(const model::Circuit& c) {
  std::string out =
      "Name, RegControl, Tap, Min, Max, Step, Position, Winding, Direction, CogenMode\n";
  for (const model::RegControl& rc : c.regcontrols.items()) {
    size_t t_index = 0;
    const model::Transformer& t = controlled_transformer(c, rc, &t_index);
    const int w = regulated_winding(rc);
    if (w < 0 || static_cast<size_t>(w) >= t.windings.size()) {
      throw Error(rc.defined_at, "RegControl." + rc.name + ": winding " + std::to_string(w + 1) +
                                     " of Transformer." + t.name + " does not exist");
    }
    const model::Winding& wd = t.windings[static_cast<size_t>(w)];
    // Free Pascal's Format('%8.5f') pads to 8 characters as printf does.
    char line[512];
    std::snprintf(line, sizeof line, "%s, %s , %8.5f, %8.5f, %8.5f, %8.5f, %d, %d, %s, %s\n",
                  t.name.c_str(), rc.name.c_str(), wd.tap, wd.min_tap, wd.max_tap,
                  tap_increment(wd), tap_position(t, w), w + 1,
                  rc.in_reverse_mode ? "Reverse" : "Forward", rc.in_cogen_mode ? "True" : "False");
    out += line;
  }
  return out;
}

}  // namespace gridrl::powerflow
