// LoadShape values in time, as OpenDSS looks them up (dss_capi's LoadShape.pas,
// TLoadShapeObj.GetMultAtHour), and the solution modes' names.
#include <cmath>
#include <string>

#include "common/error.h"
#include "model/circuit.h"

namespace gridrl::model {
namespace {

// OpenDSS takes a point "close to" the requested hour as is (LoadShape.pas: 0.00001 h).
constexpr double kSameHour = 0.00001;

ShapeFactor point(const LoadShape& shape, size_t k) {
  ShapeFactor f;
  f.p = shape.mult[k];
  f.q = !shape.qmult.empty() ? shape.qmult[k] : (shape.use_actual ? 0.0 : f.p);
  return f;
}

ShapeFactor fixed_interval(const LoadShape& shape, size_t n, double hour) {
  // Pascal's Round (halves to even), then 1-based with wrap-around: index n stays n, above it
  // the remainder, 0 is the last point.
  long long i = static_cast<long long>(std::nearbyint(hour / shape.interval_h));
  const long long points = static_cast<long long>(n);
  if (i > points) i %= points;
  if (i == 0) i = points;
  return point(shape, static_cast<size_t>(i - 1));
}

ShapeFactor variable_interval(const LoadShape& shape, size_t n, double hour) {
  const std::vector<double>& h = shape.hours;
  const double last = h[n - 1];
  if (hour > last) hour -= std::trunc(hour / last) * last;
  for (size_t i = 0; i < n; ++i) {
    if (std::fabs(h[i] - hour) < kSameHour) return point(shape, i);
    if (h[i] > hour) {
      if (i == 0) return point(shape, 0);
      const ShapeFactor a = point(shape, i - 1), b = point(shape, i);
      const double w = (hour - h[i - 1]) / (h[i] - h[i - 1]);
      ShapeFactor f;
      f.p = a.p + w * (b.p - a.p);
      f.q = !shape.qmult.empty() ? a.q + w * (b.q - a.q) : (shape.use_actual ? 0.0 : f.p);
      return f;
    }
  }
  return point(shape, n - 2);  // OpenDSS's fall-through (not reached after the wrap)
}

std::string label(const LoadShape& shape) {
  std::string s = "LoadShape." + shape.name;
  if (!shape.mult_source.empty()) s += " (mult from " + shape.mult_source + ")";
  return s;
}

void check_count(const LoadShape& shape, const std::vector<double>& values, const char* what,
                 size_t n) {
  if (values.size() < n) {
    throw Error(shape.defined_at, label(shape) + ": npts=" + std::to_string(n) + " but " + what +
                                      " has only " + std::to_string(values.size()) + " values");
  }
  for (size_t k = 0; k < n; ++k) {
    if (!std::isfinite(values[k])) {
      throw Error(shape.defined_at, label(shape) + ": " + what + " point " + std::to_string(k + 1) +
                                        " is not finite");
    }
  }
}

}  // namespace

const char* solve_mode_name(SolveMode mode) {
  switch (mode) {
    case SolveMode::kSnapshot:
      return "snapshot";
    case SolveMode::kDaily:
      return "daily";
    case SolveMode::kYearly:
      return "yearly";
    case SolveMode::kDuty:
      return "duty";
  }
  return "?";
}

size_t shape_points(const LoadShape& shape) {
  return shape.npts > 0 ? static_cast<size_t>(shape.npts) : shape.mult.size();
}

void check_shape_for_time(const LoadShape& shape) {
  const size_t n = shape_points(shape);
  if (n == 0) throw Error(shape.defined_at, label(shape) + " has no mult values");
  check_count(shape, shape.mult, "mult", n);
  if (!shape.qmult.empty()) check_count(shape, shape.qmult, "qmult", n);
  if (shape.interval_h < 0 || !std::isfinite(shape.interval_h)) {
    throw Error(shape.defined_at, label(shape) + ": the interval must not be negative");
  }
  if (shape.interval_h > 0 || n == 1) return;
  if (shape.hours.empty()) {
    throw Error(shape.defined_at,
                label(shape) +
                    " has interval=0 but no hour= values (a variable interval needs "
                    "each point's hour)");
  }
  check_count(shape, shape.hours, "hour", n);
  for (size_t k = 1; k < n; ++k) {
    if (!(shape.hours[k] > shape.hours[k - 1])) {
      throw Error(shape.defined_at, label(shape) + ": hour values must increase (point " +
                                        std::to_string(k + 1) + ")");
    }
  }
  if (!(shape.hours[n - 1] > 0)) {
    throw Error(shape.defined_at, label(shape) + ": the last hour value must be positive");
  }
}

ShapeFactor shape_factor_at(const LoadShape& shape, double hour) {
  const size_t n = shape_points(shape);
  if (n == 0) return ShapeFactor{};
  if (n == 1) return point(shape, 0);
  if (shape.interval_h > 0) return fixed_interval(shape, n, hour);
  return variable_interval(shape, n, hour);
}

}  // namespace gridrl::model
