// Load data (load_data.h) written as OpenDSS LoadShapes, so that a time-series solution of the
// feeder follows it — in gridrl (`gridrl solve ... -c "Redirect DIR/loadshapes.dss"`) or in
// OpenDSS itself, which reads the same files:
//
//   DIR/loadshapes.dss         per load:  New LoadShape.<load> npts=<rows> minterval=<minutes>
//                                         ~ mult=(file=DIR/shapes/<load>_kw.txt)
//                                         ~ qmult=(file=DIR/shapes/<load>_kvar.txt) useactual=yes
//                                         Load.<load>.<assign>=<load>
//   DIR/shapes/<load>_kw.txt   one value per line: the load's kW (kvar) at each row
//
// useactual=yes: each step draws the data's kW and kvar (LoadMult not applied, as OpenDSS).
// Paths are absolute, so the script can be redirected after a Compile changed the directory.
// Every file is written atomically; the values with 9 significant digits.
#pragma once

#include <string>

#include "data/load_data.h"

namespace gridrl::data {

struct ShapeExport {
  std::string script;  // DIR/loadshapes.dss (absolute)
  int shapes = 0;      // loads written
};

// `assign` is the Load property the shapes go to: "yearly", "daily" or "duty". Throws
// gridrl::Error when `dir` cannot be created or written, or `assign` is none of those.
ShapeExport write_load_shapes(const LoadData& data, const std::string& dir,
                              const std::string& assign = "yearly");

}  // namespace gridrl::data
