#include "report/feeder_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/strings.h"
#include "data/csv_table.h"
#include "report/style.h"

namespace gridrl::report {
namespace {

// Voltage per network bus: the highest node, since over-voltage is what PV causes.
std::unordered_map<std::string, double> bus_voltages(powerflow::PowerFlow& pf) {
  std::unordered_map<std::string, double> v;
  const powerflow::Network& net = pf.network();
  for (const powerflow::BusInfo& bus : net.buses()) {
    double best = std::numeric_limits<double>::quiet_NaN();
    for (int node : bus.nodes) {
      if (pf.node_vbase_v(node) <= 0) continue;
      best = std::isnan(best) ? pf.vmag_pu(node) : std::max(best, pf.vmag_pu(node));
    }
    v[bus.name] = best;
  }
  return v;
}

void add_segment(const model::Circuit& c, const std::string& a, const std::string& b,
                 std::vector<MapSegment>* out) {
  const auto pa = c.bus_coords.find(a);
  const auto pb = c.bus_coords.find(b);
  if (pa == c.bus_coords.end() || pb == c.bus_coords.end() || a == b) return;
  out->push_back({pa->second.x, pa->second.y, pb->second.x, pb->second.y});
}

std::vector<MapSegment> segments(const model::Circuit& c) {
  std::vector<MapSegment> out;
  for (const model::Line& l : c.lines.items()) {
    if (l.enabled) add_segment(c, l.bus1.bus, l.bus2.bus, &out);
  }
  for (const model::Transformer& t : c.transformers.items()) {
    if (!t.enabled) continue;
    for (size_t w = 1; w < t.windings.size(); ++w) {
      add_segment(c, t.windings[0].bus.bus, t.windings[w].bus.bus, &out);
    }
  }
  return out;
}

// Breadth-first from the source bus over enabled Lines and Transformers to the first bus with
// coordinates.
void locate_source(const model::Circuit& c, FeederMap* map) {
  std::string start;
  for (const model::Vsource& v : c.vsources.items()) {
    if (v.enabled) {
      start = v.bus1.bus;
      break;
    }
  }
  if (start.empty()) return;
  std::unordered_map<std::string, std::vector<std::string>> next;
  auto link = [&](const std::string& a, const std::string& b) {
    next[a].push_back(b);
    next[b].push_back(a);
  };
  for (const model::Line& l : c.lines.items()) {
    if (l.enabled) link(l.bus1.bus, l.bus2.bus);
  }
  for (const model::Transformer& t : c.transformers.items()) {
    if (!t.enabled) continue;
    for (size_t w = 1; w < t.windings.size(); ++w)
      link(t.windings[0].bus.bus, t.windings[w].bus.bus);
  }
  std::vector<std::string> queue{start};
  std::unordered_map<std::string, bool> seen{{start, true}};
  for (size_t q = 0; q < queue.size(); ++q) {
    const auto at = c.bus_coords.find(queue[q]);
    if (at != c.bus_coords.end()) {
      map->source_bus = queue[q];
      map->source_x = at->second.x;
      map->source_y = at->second.y;
      return;
    }
    for (const std::string& n : next[queue[q]]) {
      if (!seen[n]) {
        seen[n] = true;
        queue.push_back(n);
      }
    }
  }
}

void write_data_files(const FeederMap& map, const std::string& dir) {
  std::ostringstream b;
  b << "# feeder_map_buses.dat: x y v_pu(max over nodes) bus\n";
  for (const MapBus& bus : map.buses) {
    b << fmt("%.6g", bus.x) << " " << fmt("%.6g", bus.y) << " "
      << (std::isnan(bus.v_pu) ? std::string("NaN") : fmt("%.6f", bus.v_pu)) << " " << bus.name
      << "\n";
  }
  write_file_atomic(dir + "/feeder_map_buses.dat", b.str());
  std::ostringstream s;
  s << "# feeder_map_segments.dat: one Line or Transformer per block (x y of each end)\n";
  for (const MapSegment& seg : map.segments) {
    s << fmt("%.6g", seg.x1) << " " << fmt("%.6g", seg.y1) << "\n"
      << fmt("%.6g", seg.x2) << " " << fmt("%.6g", seg.y2) << "\n\n";
  }
  write_file_atomic(dir + "/feeder_map_segments.dat", s.str());
  std::ostringstream src;
  src << "# feeder_map_source.dat: x y bus of the substation (the source)\n";
  if (!map.source_bus.empty()) {
    src << fmt("%.6g", map.source_x) << " " << fmt("%.6g", map.source_y) << " " << map.source_bus
        << "\n";
  }
  write_file_atomic(dir + "/feeder_map_source.dat", src.str());
}

std::string map_script(const FeederMap& map, const MapStyle& style) {
  double lo = 1e9, hi = -1e9;
  int outside = 0;
  for (const MapBus& b : map.buses) {
    if (std::isnan(b.v_pu)) continue;
    lo = std::min(lo, b.v_pu);
    hi = std::max(hi, b.v_pu);
    if (std::abs(b.v_pu - 1) > style.delta) ++outside;
  }
  if (hi - lo < 0.002) {  // a flat profile still needs a readable colour bar
    lo -= 0.001;
    hi += 0.001;
  }
  const std::string band = fmt("%.3g", style.delta);
  std::ostringstream s;
  s << "set title "
    << gp_string("Feeder map: " + map.circuit + ", solved bus voltages (" +
                 std::to_string(map.buses.size()) + " buses, " + fmt("%.4f", lo) + " to " +
                 fmt("%.4f", hi) + " pu)\noperating point: " + map.operating_point)
    << "\nset xlabel " << gp_string("x (" + style.axis_unit + ")") << "\nset ylabel "
    << gp_string("y (" + style.axis_unit + ")") << "\nset size ratio -1\n"
    << "set cblabel 'bus voltage, highest phase (pu)'\n"
    << "set cbrange [" << fmt("%.4f", lo) << ":" << fmt("%.4f", hi) << "]\n"
    << "set palette defined (0 '#313695', 0.3 '#4575b4', 0.5 '#1a9850', 0.7 '#fdae61', "
       "1 '#a50026')\nset key bmargin center horizontal box\nset offsets graph 0.03, graph 0.03,"
       " graph 0.03, graph 0.03\n"
    << "outside(v) = abs(v - 1) > " << fmt("%.6g", style.delta) << " ? 1 : 0\n"
    << "plot 'feeder_map_segments.dat' using 1:2 with lines lw 1 lc rgb '#9a9a9a' "
       "title 'lines and transformers', \\\n"
    << "  'feeder_map_buses.dat' using 1:2:3 with points pt 7 ps 0.7 lc palette title 'bus', \\\n"
    << "  '' using 1:(outside($3) ? $2 : NaN) with points pt 6 ps 1.6 lw 1.5 lc rgb 'black' "
       "title "
    << gp_string(std::to_string(outside) + " buses outside 1 ± " + band + " pu");
  if (!map.source_bus.empty()) {
    s << ", \\\n  'feeder_map_source.dat' using 1:2 with points pt 5 ps 2.8 lc rgb 'black' "
         "title "
      << gp_string("substation (" + map.source_bus + ")");
  }
  s << "\n";
  return s.str();
}

}  // namespace

FeederMap feeder_map(session::Session& session) {
  session.ensure_solved();
  const model::Circuit& c = session.circuit();
  FeederMap map;
  map.circuit = c.name;
  map.operating_point =
      c.settings.mode == model::SolveMode::kSnapshot
          ? "the script's snapshot solve (loads at kW x LoadMult), no inverter agents"
          : std::string("the last step of the script's ") +
                model::solve_mode_name(c.settings.mode) + " solve, no inverter agents";
  const std::unordered_map<std::string, double> v = bus_voltages(session.powerflow());
  for (const auto& [name, voltage] : v) {
    const auto at = c.bus_coords.find(name);
    if (at == c.bus_coords.end()) {
      ++map.buses_without_coords;
      continue;
    }
    map.buses.push_back({name, at->second.x, at->second.y, voltage});
  }
  if (map.buses.empty()) {
    throw Error("feeder map: no bus of circuit '" + c.name +
                "' has coordinates: the script runs no BusCoords; pass --buscoords FILE "
                "(or --builtin for the built-in feeder)");
  }
  std::sort(map.buses.begin(), map.buses.end(),
            [](const MapBus& a, const MapBus& b) { return a.name < b.name; });
  map.segments = segments(c);
  locate_source(c, &map);
  return map;
}

void add_bus_coords_csv(model::Circuit* circuit, const std::string& csv,
                        const std::string& origin) {
  const data::CsvTable t = data::CsvTable::parse(origin, csv);
  if (t.columns() < 3) throw Error(SourceLocation{origin, t.header_line()}, "expected bus,x,y");
  for (int r = 0; r < t.rows(); ++r) {
    circuit->bus_coords[to_lower(std::string(t.cell(r, 0)))] =
        model::BusCoordinate{t.required_number(r, 1), t.required_number(r, 2)};
  }
}

Figure plot_feeder_map(const FeederMap& map, const MapStyle& style, const std::string& figures_dir,
                       const Gnuplot& gp) {
  write_data_files(map, figures_dir);
  return gp.render(figures_dir, "feeder_map", map_script(map, style));
}

}  // namespace gridrl::report
