// gridrl solve --csv-series: every node's voltage (pu) at every time step, one row per step,
// written atomically (the file appears only when the run succeeded).
//
//   step,hour,sec,<bus.node>...     step counts the time steps of the whole run (1, 2, ...);
//                                   hour and sec are the solution's clock at the step (OpenDSS's
//                                   intHour and t); Vpu on each bus's line-to-neutral base
//
// A run that solved no time step gets one row, step 0, of its final (snapshot) solution.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "powerflow/solver.h"
#include "powerflow/time_modes.h"

namespace gridrl::app {

class SeriesCsv {
 public:
  explicit SeriesCsv(const std::string& path);  // throws Error when it cannot be created
  // Appends the row of a time step; on stderr, a progress line every few seconds.
  void add_step(const powerflow::TimeStep& step, const powerflow::PowerFlow& pf);
  // Writes the step-0 row when no step was added, then renames the file into place.
  void finish(const powerflow::PowerFlow& pf, const model::SolutionTime& time);
  int rows() const { return rows_; }

 private:
  void add_row(int step, const model::SolutionTime& time, const powerflow::PowerFlow& pf);
  void header(const powerflow::PowerFlow& pf);

  AtomicFileWriter out_;
  std::vector<std::string> nodes_;  // the header's node names
  int rows_ = 0;
  std::chrono::steady_clock::time_point start_, last_progress_;
};

}  // namespace gridrl::app
