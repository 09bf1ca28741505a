#include "app/series_csv.h"

#include <cstdio>

#include "common/error.h"

namespace gridrl::app {
namespace {
constexpr double kProgressEverySeconds = 2.0;
}  // namespace

SeriesCsv::SeriesCsv(const std::string& path) : out_(path) {
  start_ = last_progress_ = std::chrono::steady_clock::now();
}

void SeriesCsv::header(const powerflow::PowerFlow& pf) {
  const powerflow::Network& net = pf.network();
  std::string line = "step,hour,sec";
  for (int node = 0; node < net.num_nodes(); ++node) {
    nodes_.push_back(net.node_name(node));
    line += "," + nodes_.back();
  }
  out_.write(line + "\n");
}

void SeriesCsv::add_row(int step, const model::SolutionTime& time, const powerflow::PowerFlow& pf) {
  const powerflow::Network& net = pf.network();
  if (rows_ == 0) header(pf);
  if (static_cast<size_t>(net.num_nodes()) != nodes_.size()) {
    throw Error("--csv-series: the circuit's nodes changed during the run (" +
                std::to_string(nodes_.size()) + " then " + std::to_string(net.num_nodes()) +
                "); one file holds one set of nodes");
  }
  char cell[64];
  std::snprintf(cell, sizeof cell, "%d,%d,%.6f", step, time.hour, time.sec);
  std::string line = cell;
  for (int node = 0; node < net.num_nodes(); ++node) {
    std::snprintf(cell, sizeof cell, ",%.9f", pf.vmag_pu(node));
    line += cell;
  }
  out_.write(line + "\n");
  ++rows_;
}

void SeriesCsv::add_step(const powerflow::TimeStep& step, const powerflow::PowerFlow& pf) {
  add_row(rows_ + 1, step.time, pf);
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_progress_).count() < kProgressEverySeconds) return;
  last_progress_ = now;
  std::fprintf(stderr, "progress: step %d (hour %d, %.0f s), %d rows written, %.1f s\n", step.step,
               step.time.hour, step.time.sec, rows_,
               std::chrono::duration<double>(now - start_).count());
}

void SeriesCsv::finish(const powerflow::PowerFlow& pf, const model::SolutionTime& time) {
  if (rows_ == 0) add_row(0, time, pf);
  out_.commit();
}

}  // namespace gridrl::app
