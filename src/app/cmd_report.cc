// gridrl report: draw the figures (PNG and SVG, with gnuplot) from what train and evaluate
// wrote, and a feeder map coloured by the solved voltage.
#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "common/error.h"
#include "feeders/builtin_feeder.h"
#include "report/feeder_map.h"
#include "report/report.h"
#include "session/feeder.h"

namespace gridrl::app {
namespace {

struct ReportOptions {
  std::string dir, out, model, buscoords, gnuplot = "gnuplot";
  bool map = false, builtin = false;
  report::TrainingFigureOptions training;
  std::uint64_t seed = 1;
  double delta = 0.03;
};

void print_figure(const report::Figure& f) {
  std::printf("wrote %s and %s (script %s)\n", f.png.c_str(), f.svg.c_str(), f.script.c_str());
}

// Loads the feeder with coordinates: the built-in one with its generator's coordinates, or a
// script with its own BusCoords and optionally a --buscoords file on top.
void load_map_feeder(const ReportOptions& o, session::Session* session) {
  const session::FeederSpec feeder{o.builtin ? "" : o.model, o.seed};
  session::load_feeder(session, feeder);
  if (feeder.builtin()) {
    feeders::BuiltinFeederOptions fo;
    fo.seed = o.seed;
    fo.profile_days = 1;  // the coordinates are all the map needs of it
    report::add_bus_coords_csv(&session->circuit(), feeders::make_builtin_feeder(fo).bus_coords_csv,
                               session::feeder_origin(feeder) + " coordinates");
  }
  if (!o.buscoords.empty()) {
    if (!std::filesystem::exists(o.buscoords)) throw Error("file not found: " + o.buscoords);
    const std::string path = std::filesystem::absolute(o.buscoords).string();
    session->interpreter().run_command("BusCoords \"" + path + "\"",
                                       SourceLocation{"--buscoords", 0});
  }
}

void draw_map(const ReportOptions& o, const report::Gnuplot& gp) {
  if (o.model.empty() == !o.builtin) {
    throw Error("report --map needs exactly one of --model SCRIPT or --builtin");
  }
  session::Session session;
  load_map_feeder(o, &session);
  session.ensure_solved();
  if (!session.last().last.converged()) {
    throw Error("feeder map: the power flow did not converge: " + session.last().last.report());
  }
  const report::FeederMap map = report::feeder_map(session);
  if (map.buses_without_coords > 0) {
    std::fprintf(stderr, "note: %d bus(es) have no coordinates and are not drawn\n",
                 map.buses_without_coords);
  }
  report::MapStyle style;
  style.axis_unit = o.builtin ? "ft" : "BusCoords units";
  style.delta = o.delta;
  const std::string figures = (o.out.empty() ? o.dir : o.out) + "/figures";
  std::filesystem::create_directories(figures);
  print_figure(report::plot_feeder_map(map, style, figures, gp));
}

void run(const ReportOptions& o) {
  if (o.dir.empty() && !o.map) throw Error("report needs DIR, or --map (see gridrl report --help)");
  if (o.map && o.dir.empty() && o.out.empty()) throw Error("report --map needs --out DIR");
  report::GnuplotOptions go;
  go.program = o.gnuplot;
  const report::Gnuplot gp(go);
  if (!o.dir.empty()) {
    const report::ReportSummary s =
        report::report_directory(o.dir, o.out.empty() ? o.dir : o.out, gp, o.training);
    for (const report::Figure& f : s.figures) print_figure(f);
    for (const std::string& note : s.notes) std::printf("note: %s\n", note.c_str());
  }
  if (o.map) draw_map(o, gp);
}

}  // namespace

void register_report(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<ReportOptions>();
  auto* cmd = app.add_subcommand(
      "report",
      "Draw the figures (PNG and SVG, with gnuplot) into DIR/figures from the CSVs that train\n"
      "and evaluate wrote: training_curves from DIR/metrics.csv or "
      "DIR/<label>/<seed>/metrics.csv;\n"
      "voltage_profile and p_over_penv_histogram from DIR/final_states.csv or\n"
      "DIR/<controller>/final_states.csv. With --map, feeder_map: the feeder from its BusCoords\n"
      "coloured by solved bus voltage. The .gp scripts and .dat files stay next to the figures\n"
      "(see docs/report.md).");
  cmd->add_option("dir", o->dir, "Directory of a training run, study or evaluation");
  cmd->add_option("--out", o->out, "Write OUT/figures instead of DIR/figures");
  cmd->add_flag("--reward-zero", o->training.reward_zero,
                "training_curves: draw the paper's criterion, mean episode reward 0, as a dashed "
                "line");
  cmd->add_flag("--map", o->map, "Draw the feeder map (needs --model or --builtin)");
  cmd->add_option("--model", o->model, "OpenDSS script of the feeder for --map");
  cmd->add_flag("--builtin", o->builtin, "Map the built-in feeder (generator coordinates, ft)");
  cmd->add_option("--seed", o->seed, "Seed of the built-in feeder")->capture_default_str();
  cmd->add_option("--buscoords", o->buscoords,
                  "Bus coordinate file ('bus x y' per line) read after the script");
  cmd->add_option("--delta", o->delta, "Map: ring buses outside 1 +- delta pu")
      ->capture_default_str();
  cmd->add_option("--gnuplot", o->gnuplot, "gnuplot program")->capture_default_str();
  cmd->callback([o, exit_code] {
    run(*o);
    *exit_code = 0;
  });
}

}  // namespace gridrl::app
