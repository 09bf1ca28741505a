// gridrl shapes: write a feeder's load data as OpenDSS LoadShapes (data/shape_export.h), for
// time-series solutions of the feeder in gridrl or in OpenDSS itself.
#include <cstdio>
#include <memory>
#include <string>

#include "app/commands.h"
#include "common/error.h"
#include "data/load_data.h"
#include "data/shape_export.h"

namespace gridrl::app {

void register_shapes(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand(
      "shapes",
      "Write load data as OpenDSS LoadShapes: DIR/loadshapes.dss defines one LoadShape per load\n"
      "(useactual: the data's kW and kvar at every row, from DIR/shapes/*.txt) and names it as\n"
      "the load's yearly (daily, duty) shape. Then, e.g. for a year of hourly steps:\n"
      "  gridrl solve Master.dss -c \"Redirect DIR/loadshapes.dss\" -c \"Set mode=yearly\" -c "
      "Solve\n"
      "OpenDSS reads the same files.");
  auto loads = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto assign = std::make_shared<std::string>("yearly");
  cmd->add_option("--loads", *loads,
                  "Load index CSV (the Iowa 240 data's load_index.csv; see docs/scenarios.md)")
      ->required();
  cmd->add_option("--out", *out, "Directory to write (created if missing)")->required();
  cmd->add_option("--assign", *assign, "Load property the shapes go to")
      ->capture_default_str()
      ->check(CLI::IsMember({"yearly", "daily", "duty"}));
  cmd->callback([=] {
    const data::LoadData d = data::read_load_index(*loads);
    const data::ShapeExport e = data::write_load_shapes(d, *out, *assign);
    std::printf("wrote %s: %d LoadShapes of %d rows (%g min), as each load's %s shape\n",
                e.script.c_str(), e.shapes, d.rows, d.minutes_per_row, assign->c_str());
    if (d.synthesized_loads() > 0) {
      std::fprintf(stderr,
                   "note: %d loads have kvar synthesized for %lld load-hours (the data has no Q "
                   "there; ISU's rule, see docs/scenarios.md)\n",
                   d.synthesized_loads(), d.synthesized_hours());
    }
    *exit_code = 0;
  });
}

}  // namespace gridrl::app
