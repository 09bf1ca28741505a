#include "data/load_shapes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "common/error.h"
#include "common/log.h"
#include "common/strings.h"

namespace gridrl::data {
namespace {

using model::Load;
using model::LoadShape;

std::string shape_label(const LoadShape& shape) {
  std::string label = "LoadShape." + shape.name;
  if (!shape.mult_source.empty()) label += " (mult from " + shape.mult_source + ")";
  return label;
}

// The shape a load follows: yearly, else daily (OpenDSS's yearly defaults to daily); nullptr
// for a load with neither. A name that matches no LoadShape is an error.
const LoadShape* shape_of(const Load& load, const model::Circuit& circuit) {
  const std::string name = to_lower(trim(load.yearly.empty() ? load.daily : load.yearly));
  if (name.empty()) return nullptr;
  const LoadShape* shape = circuit.loadshapes.find(name);
  if (shape == nullptr) {
    throw Error(load.defined_at, "Load." + load.name + " follows LoadShape '" + name +
                                     "', which the script does not define");
  }
  return shape;
}

// Checks one shape on its own: data present, npts consistent, a fixed interval, finite values.
void check_shape(const LoadShape& shape) {
  const SourceLocation& where = shape.defined_at;
  const std::string label = shape_label(shape);
  if (shape.mult.empty()) throw Error(where, label + " has no mult values");
  if (!(shape.interval_h > 0)) {
    throw Error(where, label +
                           " has a variable interval (interval=0 with hour=); load data "
                           "need a fixed minterval, sinterval or interval");
  }
  if (shape.npts > 0 && static_cast<size_t>(shape.npts) != shape.mult.size()) {
    throw Error(where, label + ": npts=" + std::to_string(shape.npts) + " but mult has " +
                           std::to_string(shape.mult.size()) + " values");
  }
  if (!shape.qmult.empty() && shape.qmult.size() != shape.mult.size()) {
    throw Error(where, label + ": qmult has " + std::to_string(shape.qmult.size()) +
                           " values, mult " + std::to_string(shape.mult.size()));
  }
  for (const std::vector<double>* values : {&shape.mult, &shape.qmult}) {
    for (size_t k = 0; k < values->size(); ++k) {
      if (!std::isfinite((*values)[k])) {
        throw Error(where, label + ": point " + std::to_string(k + 1) + " is not finite");
      }
    }
  }
}

// All shapes must share one time grid, the data's rows.
void check_same_grid(const LoadShape& shape, const LoadShape& first) {
  if (shape.mult.size() != first.mult.size() || shape.interval_h != first.interval_h) {
    char grid[160];
    std::snprintf(grid, sizeof grid, "%zu points of %g min, but %s has %zu of %g min",
                  shape.mult.size(), shape.interval_h * 60, ("LoadShape." + first.name).c_str(),
                  first.mult.size(), first.interval_h * 60);
    throw Error(shape.defined_at, shape_label(shape) + " has " + grid +
                                      "; every shape used as load data must share one grid");
  }
}

// Q of a useactual shape's point without qmult: P at the load's given pf, else unity pf.
double actual_q_from_pf(const Load& load, double p_kw) {
  if (!load.pf_given || load.pf == 1.0) return 0.0;
  const double q = p_kw * std::sqrt(1.0 / (load.pf * load.pf) - 1.0);
  return load.pf < 0 ? -q : q;
}

LoadSeries shaped_series(const Load& load, const LoadShape& shape, double load_mult) {
  double kw = 0, kvar = 0;
  model::load_kw_kvar(load, &kw, &kvar);
  LoadSeries s;
  s.load_name = to_lower(load.name);
  const size_t n = shape.mult.size();
  s.p_kw.resize(n);
  s.q_kvar.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const double mult = shape.mult[k];
    const double qmult = shape.qmult.empty() ? mult : shape.qmult[k];
    if (shape.use_actual) {
      s.p_kw[k] = mult;
      s.q_kvar[k] = !shape.qmult.empty() && qmult != 0 ? qmult : actual_q_from_pf(load, mult);
    } else {
      s.p_kw[k] = kw * mult * load_mult;
      s.q_kvar[k] = kvar * qmult * load_mult;
    }
    if (s.p_kw[k] < 0) {
      throw Error(shape.defined_at, shape_label(shape) + ": point " + std::to_string(k + 1) +
                                        " gives Load." + load.name +
                                        " P = " + std::to_string(s.p_kw[k]) +
                                        " kW; negative load data are not supported");
    }
  }
  return s;
}

LoadSeries constant_series(const Load& load, int rows, double load_mult) {
  double kw = 0, kvar = 0;
  model::load_kw_kvar(load, &kw, &kvar);
  LoadSeries s;
  s.load_name = to_lower(load.name);
  s.p_kw.assign(static_cast<size_t>(rows), kw * load_mult);
  s.q_kvar.assign(static_cast<size_t>(rows), kvar * load_mult);
  return s;
}

void log_summary(const LoadData& data, const std::string& script, int shaped, int constant) {
  char note[320];
  std::snprintf(note, sizeof note, "load data %s: %d loads x %d rows of %g min from %zu files",
                data.source.c_str(), shaped, data.rows, data.minutes_per_row,
                data.files_read.size());
  log::info(note);
  if (constant > 0) {
    log::warn(script + ": " + std::to_string(constant) + " of " +
              std::to_string(shaped + constant) +
              " enabled loads have no yearly or daily LoadShape; they draw their own kW and "
              "kvar in every row, as OpenDSS does");
  }
}

}  // namespace

LoadData from_load_shapes(const model::Circuit& circuit, const std::string& source) {
  LoadData data;
  data.source = "shapes of " + source;
  const double load_mult = circuit.settings.load_mult;
  const LoadShape* first = nullptr;
  std::vector<const Load*> unshaped;
  std::map<std::string, bool> checked;  // shape name -> checked
  for (const Load& load : circuit.loads.items()) {
    if (!load.enabled) continue;
    const LoadShape* shape = shape_of(load, circuit);
    if (shape == nullptr) {
      unshaped.push_back(&load);
      continue;
    }
    if (!checked[shape->name]) {
      check_shape(*shape);
      if (first != nullptr) check_same_grid(*shape, *first);
      if (first == nullptr) first = shape;
      checked[shape->name] = true;
      const std::string& file = shape->mult_source;
      if (!file.empty() && std::find(data.files_read.begin(), data.files_read.end(), file) ==
                               data.files_read.end()) {
        data.files_read.push_back(file);
      }
    }
    data.loads.push_back(shaped_series(load, *shape, load_mult));
  }
  if (first == nullptr) {
    throw Error(SourceLocation{source, 0},
                "--loads shapes: no enabled Load has a yearly or daily LoadShape");
  }
  data.rows = static_cast<int>(first->mult.size());
  // Rounded to a micro-minute: minterval=1 is stored as 1/60 h, and 60 x (1/60) must be 1
  // exactly for the hour and day split.
  data.minutes_per_row = std::round(first->interval_h * 60.0 * 1e6) / 1e6;
  const int shaped = static_cast<int>(data.loads.size());
  for (const Load* load : unshaped) {
    data.loads.push_back(constant_series(*load, data.rows, load_mult));
  }
  log_summary(data, source, shaped, static_cast<int>(unshaped.size()));
  return data;
}

}  // namespace gridrl::data
