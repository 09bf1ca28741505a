// LoadShape and TShape values in time and XYCurve values, as OpenDSS looks them up (dss_capi's
// LoadShape.pas TLoadShapeObj.GetMultAtHour, TempShape.pas TTShapeObj.GetTemperature,
// XYcurve.pas TXYcurveObj.GetYValue), and the solution modes' names.
#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"
#include "common/strings.h"
#include "model/circuit.h"

namespace gridrl::model {
namespace {

// OpenDSS takes a point "close to" the requested hour as is (LoadShape.pas: 0.00001 h).
constexpr double kSameHour = 0.00001;
// And an XYCurve point "close to" the requested x (XYcurve.pas: 0.00001).
constexpr double kSameX = 0.00001;

ShapeFactor point(const LoadShape& shape, size_t k) {
  ShapeFactor f;
  f.p = shape.mult[k];
  f.q = !shape.qmult.empty() ? shape.qmult[k] : (shape.use_actual ? 0.0 : f.p);
  return f;
}

// The 0-based point a fixed-interval shape of n points holds at `hour`: Pascal's Round
// (halves to even), then 1-based with wrap-around (index n stays n, above it the remainder, 0
// is the last point).
size_t fixed_interval_index(double hour, double interval_h, size_t n) {
  const double ratio = std::nearbyint(hour / interval_h);
  // A tiny interval at a late hour gives an index no integer holds (OpenDSS's Round fails
  // there too): an error rather than an undefined conversion.
  if (!(ratio >= 0 && ratio < 9.0e18)) {
    throw Error("a shape of interval " + number_text(interval_h) + " h has no point for hour " +
                number_text(hour));
  }
  long long i = static_cast<long long>(ratio);
  const long long points = static_cast<long long>(n);
  if (i > points) i %= points;
  if (i == 0) i = points;
  return static_cast<size_t>(i - 1);
}

ShapeFactor fixed_interval(const LoadShape& shape, size_t n, double hour) {
  return point(shape, fixed_interval_index(hour, shape.interval_h, n));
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

template <class T>
std::string source_label(const char* cls, const T& obj, const char* what) {
  std::string s = std::string(cls) + "." + obj.name;
  if (!obj.source.empty()) s += std::string(" (") + what + " from " + obj.source + ")";
  return s;
}

// Throws unless `values` has at least n values and the first n are finite.
void check_values(const SourceLocation& at, const std::string& label,
                  const std::vector<double>& values, const char* what, size_t n) {
  if (values.size() < n) {
    throw Error(at, label + ": npts=" + std::to_string(n) + " but " + what + " has only " +
                        std::to_string(values.size()) + " values");
  }
  for (size_t k = 0; k < n; ++k) {
    if (!std::isfinite(values[k])) {
      throw Error(at, label + ": " + what + " point " + std::to_string(k + 1) + " is not finite");
    }
  }
}

void check_increasing(const SourceLocation& at, const std::string& label,
                      const std::vector<double>& values, const char* what, size_t n) {
  for (size_t k = 1; k < n; ++k) {
    if (!(values[k] > values[k - 1])) {
      throw Error(
          at, label + ": " + what + " values must increase (point " + std::to_string(k + 1) + ")");
    }
  }
}

// TXYcurveObj.InterpolatePoints(i, j): the line through points i and j at x, in its order of
// operations; coincident x gives point i's y.
double interpolate_points(const std::vector<double>& xs, const std::vector<double>& ys, size_t i,
                          size_t j, double x) {
  const double den = xs[i] - xs[j];
  if (den != 0.0) return ys[j] + (x - xs[j]) / den * (ys[i] - ys[j]);
  return ys[i];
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

void normalize_shape(LoadShape* shape) {
  const size_t n = std::min(shape_points(*shape), shape->mult.size());
  auto divide = [n](std::vector<double>* values, double base) {
    const size_t m = std::min(n, values->size());
    if (m == 0) return;
    if (!(base > 0)) {
      base = 0;
      for (size_t k = 0; k < m; ++k) base = std::max(base, std::fabs((*values)[k]));
    }
    if (base == 0) base = 1;  // as OpenDSS: nothing to divide by
    for (size_t k = 0; k < m; ++k) (*values)[k] /= base;
  };
  divide(&shape->mult, shape->pbase);
  divide(&shape->qmult, shape->qbase);
  shape->use_actual = false;
}

ShapeFactor shape_factor_at(const LoadShape& shape, double hour) {
  const size_t n = shape_points(shape);
  if (n == 0) return ShapeFactor{};
  if (n == 1) return point(shape, 0);
  if (shape.interval_h > 0) return fixed_interval(shape, n, hour);
  return variable_interval(shape, n, hour);
}

size_t curve_points(const XYCurve& curve) {
  return curve.npts > 0 ? static_cast<size_t>(curve.npts) : curve.x.size();
}

void check_curve(const XYCurve& curve) {
  const std::string label = source_label("XYCurve", curve, "points");
  const size_t n = curve_points(curve);
  if (n == 0) throw Error(curve.defined_at, label + " has no points (give xarray and yarray)");
  if (curve.npts <= 0 && curve.y.size() != curve.x.size()) {
    throw Error(curve.defined_at, label + ": xarray has " + std::to_string(curve.x.size()) +
                                      " values but yarray " + std::to_string(curve.y.size()) +
                                      " (give npts, or as many of each)");
  }
  check_values(curve.defined_at, label, curve.x, "xarray", n);
  check_values(curve.defined_at, label, curve.y, "yarray", n);
  check_increasing(curve.defined_at, label, curve.x, "xarray", n);
}

// The lookup from the first point on, as OpenDSS's does after LastValueAccessed restarts at 1.
// OpenDSS resumes from the point it last read when x has not gone below it; that skips the
// "close to a point" test of that one point, which changes the result by less than the
// curve's slope times 1e-5.
double curve_y_at(const XYCurve& curve, double x) {
  const size_t n = curve_points(curve);
  if (n == 0) return 0.0;
  if (n == 1) return curve.y[0];
  const std::vector<double>& xs = curve.x;
  const std::vector<double>& ys = curve.y;
  if (xs[0] > x) return interpolate_points(xs, ys, 0, 1, x);
  for (size_t i = 1; i < n; ++i) {
    if (std::fabs(xs[i] - x) < kSameX) return ys[i];
    if (xs[i] > x) return interpolate_points(xs, ys, i, i - 1, x);
  }
  return interpolate_points(xs, ys, n - 1, n - 2, x);
}

double curve_y_resuming(XYCurve& curve, double x) {
  const size_t n = curve_points(curve);
  if (n == 0) return 0.0;
  if (n == 1) return curve.y[0];
  const std::vector<double>& xs = curve.x;
  const std::vector<double>& ys = curve.y;
  size_t& last = curve.last_accessed;
  if (last >= n || xs[last] > x) last = 0;
  if (last == 0 && xs[0] > x) return interpolate_points(xs, ys, 0, 1, x);
  for (size_t i = last + 1; i < n; ++i) {
    // 0.00001 is an 80-bit constant in dss_capi's Free Pascal build.
    if (std::fabs(xs[i] - x) < 0.00001L) {
      last = i;
      return ys[i];
    }
    if (xs[i] > x) {
      last = i - 1;
      return interpolate_points(xs, ys, i, last, x);
    }
  }
  last = n - 2;
  return interpolate_points(xs, ys, n - 1, last, x);
}

size_t tshape_points(const TShape& shape) {
  return shape.npts > 0 ? static_cast<size_t>(shape.npts) : shape.temp.size();
}

void check_tshape_for_time(const TShape& shape) {
  const std::string label = source_label("TShape", shape, "temp");
  const size_t n = tshape_points(shape);
  if (n == 0) throw Error(shape.defined_at, label + " has no temp values");
  check_values(shape.defined_at, label, shape.temp, "temp", n);
  if (shape.interval_h < 0 || !std::isfinite(shape.interval_h)) {
    throw Error(shape.defined_at, label + ": the interval must not be negative");
  }
  if (shape.interval_h > 0 || n == 1) return;
  if (shape.hours.empty()) {
    throw Error(shape.defined_at,
                label +
                    " has interval=0 but no hour= values (a variable interval needs each "
                    "point's hour)");
  }
  check_values(shape.defined_at, label, shape.hours, "hour", n);
  check_increasing(shape.defined_at, label, shape.hours, "hour", n);
  if (!(shape.hours[n - 1] > 0)) {
    throw Error(shape.defined_at, label + ": the last hour value must be positive");
  }
}

// As TTShapeObj.GetTemperature from its first point (see curve_y_at on the point OpenDSS
// resumes from).
double temperature_at(const TShape& shape, double hour) {
  const size_t n = tshape_points(shape);
  if (n == 0) return 0.0;
  if (n == 1) return shape.temp[0];
  if (shape.interval_h > 0) return shape.temp[fixed_interval_index(hour, shape.interval_h, n)];
  const std::vector<double>& h = shape.hours;
  const std::vector<double>& t = shape.temp;
  const double last = h[n - 1];
  if (hour > last) hour -= std::trunc(hour / last) * last;
  for (size_t i = 1; i < n; ++i) {
    if (std::fabs(h[i] - hour) < kSameHour) return t[i];
    if (h[i] > hour) return t[i - 1] + (hour - h[i - 1]) / (h[i] - h[i - 1]) * (t[i] - t[i - 1]);
  }
  return t[n - 1];
}

double growth_multiplier(const GrowthShape& shape, int year) {
  const size_t n = shape.npts > 0 ? static_cast<size_t>(shape.npts) : shape.years.size();
  if (n == 0) return 1.0;
  if (shape.years.size() < n || shape.mults.size() < n) {
    throw Error(shape.defined_at, "GrowthShape." + shape.name + ": " + std::to_string(n) +
                                      " points need as many years and multipliers (" +
                                      std::to_string(shape.years.size()) + " years, " +
                                      std::to_string(shape.mults.size()) + " mult)");
  }
  const int first = static_cast<int>(std::nearbyint(shape.years[0]));
  const int index = year - first;
  if (index <= 0) return 1.0;
  // ReCalcYearMult: the first year's multiplier, then each year's, which changes where a
  // point's year is reached.
  double mult = shape.mults[0], step = shape.mults[0];
  size_t point = 0;
  int y = first;
  for (int i = 2; i <= index; ++i) {
    ++y;
    if (point + 1 < n && shape.years[point + 1] == y) {
      ++point;
      step = shape.mults[point];
    }
    mult *= step;
  }
  return mult;
}

}  // namespace gridrl::model
