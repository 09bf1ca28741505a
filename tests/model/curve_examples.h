// Curves and temperature shapes for the model tests (header-only, as test_support.h).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "model/elements.h"

namespace gridrl::model::examples {

inline XYCurve curve(std::vector<double> x, std::vector<double> y) {
  XYCurve c;
  c.name = "c";
  c.x = std::move(x);
  c.y = std::move(y);
  return c;
}

// An efficiency curve (pu of the panel's kW against panel kW / kVA) and a P-T curve (pu of
// Pmpp against C), as OpenDSS's examples.
inline XYCurve eff() { return curve({0.1, 0.2, 0.4, 1.0}, {0.86, 0.9, 0.93, 0.97}); }
inline XYCurve p_t() { return curve({0, 25, 75, 100}, {1.2, 1.0, 0.8, 0.6}); }

inline TShape tshape(double interval_h, std::vector<double> temp, std::vector<double> hours = {}) {
  TShape t;
  t.name = "t";
  t.interval_h = interval_h;
  t.temp = std::move(temp);
  t.hours = std::move(hours);
  return t;
}

}  // namespace gridrl::model::examples
