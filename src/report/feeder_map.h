// feeder_map: the feeder drawn from its bus coordinates, lines and transformers as segments,
// buses coloured by their solved voltage.
#pragma once

#include <string>
#include <vector>

#include "model/circuit.h"
#include "report/gnuplot.h"
#include "session/session.h"

namespace gridrl::report {

struct MapBus {
  std::string name;
  double x = 0, y = 0;
  double v_pu = 0;  // max over the bus's nodes that have a voltage base; NaN if none has
};

struct MapSegment {
  double x1, y1, x2, y2;
};

struct FeederMap {
  std::string circuit;
  // Which solution the voltages are: the script's own (its last Solve, or one snapshot when
  // it solves none), never an episode's; said in the title.
  std::string operating_point;
  std::vector<MapBus> buses;         // the buses that have coordinates
  std::vector<MapSegment> segments;  // enabled Lines and Transformers with both ends placed
  int buses_without_coords = 0;
  // The substation: the bus of the first enabled Vsource or, when it has no coordinates, the
  // nearest bus (fewest lines and transformers away) that has them. Empty when none is found.
  std::string source_bus;
  double source_x = 0, source_y = 0;
};

// From a solved session. Throws Error when no bus has coordinates.
FeederMap feeder_map(session::Session& session);

// Adds the coordinates of a "bus,x,y" CSV (the built-in feeder's bus_coords_csv) to `circuit`.
void add_bus_coords_csv(model::Circuit* circuit, const std::string& csv, const std::string& origin);

struct MapStyle {
  std::string axis_unit = "BusCoords units";  // "ft" for the built-in feeder
  double delta = 0.03;                        // buses outside 1 +- delta are ringed
};

Figure plot_feeder_map(const FeederMap& map, const MapStyle& style, const std::string& figures_dir,
                       const Gnuplot& gp);

}  // namespace gridrl::report
