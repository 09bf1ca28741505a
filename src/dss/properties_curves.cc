// Properties of XYCurve and TShape (dss_capi's XYcurve.pas and TempShape.pas), in OpenDSS's
// order. What they hold is checked where it is used (model::check_curve,
// model::check_tshape_for_time), with the object's definition in the message.
#include <string>
#include <vector>

#include "dss/properties.h"

namespace gridrl::dss {
namespace {

using model::GrowthShape;
using model::TShape;
using model::XYCurve;

// csvfile reads npts lines (DoCSVFile stops there), so npts must come first: without it
// OpenDSS reads nothing. Fewer lines than npts, or a line with fewer than `columns` numbers,
// is an Error here.
std::vector<std::vector<double>> csv_rows(const Param& p, int npts, size_t columns,
                                          PropContext& c) {
  if (npts <= 0) {
    throw Error(c.where, c.element + " csvfile=" + p.value +
                             ": give npts before csvfile (OpenDSS reads npts lines of it)");
  }
  const std::string spec = "file=" + p.value;
  std::vector<std::vector<double>> rows = read_number_rows(spec, c);
  const std::string path = number_file_path(spec, c);
  if (rows.size() < static_cast<size_t>(npts)) {
    throw Error(c.where, c.element + ": npts=" + std::to_string(npts) + " but " + path +
                             " has only " + std::to_string(rows.size()) + " lines");
  }
  rows.resize(static_cast<size_t>(npts));
  for (size_t k = 0; k < rows.size(); ++k) {
    if (rows[k].size() < columns) {
      throw Error(SourceLocation{path, static_cast<int>(k + 1)},
                  c.element + " needs " + std::to_string(columns) + " numbers on each line");
    }
  }
  return rows;
}

// npts: a whole number of points, >= 0.
template <class T>
Property<T> npts_prop() {
  return {"npts", [](T& o, const Param& p, PropContext& c) {
            const int n = to_int(p, "npts", c.where);
            if (n < 0) throw Error(c.where, c.element + ": npts must be >= 0");
            o.npts = n;
          }};
}

template <class T>
Property<T> binary_file_refused(const char* name) {
  return {name, [name](T&, const Param&, PropContext& c) {
            throw Error(c.where, c.element + " " + name + " (binary data) is not supported");
          }};
}

// Points=[x1 y1 x2 y2 ...]: the pairs, and npts their number (SetPoints).
void set_points(XYCurve& o, const Param& p, PropContext& c) {
  const std::vector<double> v = shape_values(p, "points", c);
  if (v.size() % 2 != 0) {
    throw Error(c.where, c.element + ": points needs x y pairs, found " + std::to_string(v.size()) +
                             " values");
  }
  o.x.clear();
  o.y.clear();
  for (size_t k = 0; k + 1 < v.size(); k += 2) {
    o.x.push_back(v[k]);
    o.y.push_back(v[k + 1]);
  }
  o.npts = static_cast<int>(o.x.size());
  o.source.clear();
}

void set_curve_csv(XYCurve& o, const Param& p, PropContext& c) {
  o.x.clear();
  o.y.clear();
  for (const std::vector<double>& row : csv_rows(p, o.npts, 2, c)) {
    o.x.push_back(row[0]);
    o.y.push_back(row[1]);
  }
  o.source = number_file_path("file=" + p.value, c);
}

// TShape csvfile: one temperature a line with a fixed interval, "hour, temp" with interval=0
// (the interval when csvfile is read decides, as DoCSVFile's OnlyLoadB).
void set_tshape_csv(TShape& o, const Param& p, PropContext& c) {
  const bool fixed = o.interval_h != 0;
  o.temp.clear();
  o.hours.clear();
  for (const std::vector<double>& row : csv_rows(p, o.npts, fixed ? 1 : 2, c)) {
    if (fixed) {
      o.temp.push_back(row[0]);
    } else {
      o.hours.push_back(row[0]);
      o.temp.push_back(row[1]);
    }
  }
  o.source = number_file_path("file=" + p.value, c);
}

// sinterval/minterval: the interval in seconds or minutes.
Property<TShape> interval_in(const char* name, double seconds_per_unit) {
  return {name, [name, seconds_per_unit](TShape& o, const Param& p, PropContext& c) {
            o.interval_h = to_double(p, name, c.where) * seconds_per_unit / 3600.0;
          }};
}

// GrowthShape csvfile: npts lines of "year, mult".
void set_growth_csv(GrowthShape& o, const Param& p, PropContext& c) {
  o.years.clear();
  o.mults.clear();
  for (const std::vector<double>& row : csv_rows(p, o.npts, 2, c)) {
    o.years.push_back(row[0]);
    o.mults.push_back(row[1]);
  }
}

}  // namespace

const PropertyTable<GrowthShape>& growthshape_properties() {
  static const PropertyTable<GrowthShape> table = {
      npts_prop<GrowthShape>(),
      {"year", [](GrowthShape& o, const Param& p,
                  PropContext& c) { o.years = shape_values(p, "year", c); }},
      {"mult", [](GrowthShape& o, const Param& p,
                  PropContext& c) { o.mults = shape_values(p, "mult", c); }},
      {"csvfile", set_growth_csv},
      binary_file_refused<GrowthShape>("sngfile"),
      binary_file_refused<GrowthShape>("dblfile"),
  };
  return table;
}

const PropertyTable<XYCurve>& xycurve_properties() {
  static const PropertyTable<XYCurve> table = {
      npts_prop<XYCurve>(),
      {"points", set_points},
      {"yarray",
       [](XYCurve& o, const Param& p, PropContext& c) {
         o.y = shape_values(p, "yarray", c);
         o.source.clear();
       }},
      {"xarray",
       [](XYCurve& o, const Param& p, PropContext& c) {
         o.x = shape_values(p, "xarray", c);
         o.source.clear();
       }},
      {"csvfile", set_curve_csv},
      binary_file_refused<XYCurve>("sngfile"),
      binary_file_refused<XYCurve>("dblfile"),
      // x, y and their shifts and scales are the class's calculator (TXYcurveObj.X/Y); the
      // lookup PVSystems use (GetYValue) ignores them.
      no_effect<XYCurve>("x"),
      no_effect<XYCurve>("y"),
      no_effect<XYCurve>("xshift"),
      no_effect<XYCurve>("yshift"),
      no_effect<XYCurve>("xscale"),
      no_effect<XYCurve>("yscale"),
  };
  return table;
}

const PropertyTable<TShape>& tshape_properties() {
  static const PropertyTable<TShape> table = {
      npts_prop<TShape>(),
      {"interval",
       [](TShape& o, const Param& p, PropContext& c) {
         const double h = to_double(p, "interval", c.where);
         if (!(h >= 0)) throw Error(c.where, c.element + ": interval must be >= 0 hours");
         o.interval_h = h;
       }},
      {"temp",
       [](TShape& o, const Param& p, PropContext& c) {
         o.temp = shape_values(p, "temp", c);
         o.source.clear();
       }},
      // Unlike a LoadShape's, hour= does not make the interval variable: OpenDSS ignores the
      // hours unless interval=0 is given.
      {"hour",
       [](TShape& o, const Param& p, PropContext& c) { o.hours = shape_values(p, "hour", c); }},
      no_effect<TShape>("mean"),  // statistics, for Monte Carlo modes
      no_effect<TShape>("stddev"),
      {"csvfile", set_tshape_csv},
      binary_file_refused<TShape>("sngfile"),
      binary_file_refused<TShape>("dblfile"),
      interval_in("sinterval", 1.0),
      interval_in("minterval", 60.0),
      no_effect<TShape>("action"),  // DblSave/SngSave write files
  };
  return table;
}

}  // namespace gridrl::dss
