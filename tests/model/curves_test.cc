// XYCurve and TShape lookups (model/elements.h) on numbers worked out by hand from dss_capi's
// XYcurve.pas (TXYcurveObj.GetYValue) and TempShape.pas (TTShapeObj.GetTemperature).
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "common/error.h"
#include "curve_examples.h"
#include "model/elements.h"

namespace gridrl::model {
namespace {

using examples::curve;
using examples::eff;
using examples::p_t;
using examples::tshape;

TEST(XYCurveLookup, InterpolatesBetweenPointsAndExtrapolatesBeyondBothEnds) {
  const XYCurve e = eff();
  EXPECT_DOUBLE_EQ(curve_y_at(e, 0.3), 0.915);                    // 0.9 + 0.5 x 0.03
  EXPECT_DOUBLE_EQ(curve_y_at(e, 0.05), 0.84);                    // the first two points' line
  EXPECT_DOUBLE_EQ(curve_y_at(e, 1.2), 0.93 + 0.04 * 0.8 / 0.6);  // the last two points'
  EXPECT_EQ(curve_y_at(e, 0.400001), 0.93) << "within 1e-5 of a point: the point";
  EXPECT_EQ(curve_y_at(e, 1.0), 0.97);
  EXPECT_EQ(curve_y_at(curve({3}, {0.5}), 100), 0.5) << "one point: its y";
}

TEST(XYCurveLookup, NptsBelowTheValuesUsesTheFirstNpts) {
  XYCurve c = curve({0, 1, 2}, {0, 10, 100});
  c.npts = 2;
  EXPECT_DOUBLE_EQ(curve_y_at(c, 2), 20) << "extrapolated from points 1 and 2";
}

TEST(XYCurveLookup, ACurveThatCannotBeUsedIsAnErrorAtItsDefinition) {
  XYCurve c = curve({0, 1, 2}, {1, 2, 3});
  c.defined_at = SourceLocation{"curves.dss", 7};
  c.npts = 4;
  try {
    check_curve(c);
    FAIL() << "npts above the values";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("curves.dss:7"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("npts=4 but xarray has only 3 values"), std::string::npos)
        << e.what();
  }
  c.npts = 0;
  c.y.pop_back();
  EXPECT_THROW(check_curve(c), Error) << "x and y of different lengths without npts";
  EXPECT_THROW(check_curve(curve({0, 2, 1}, {1, 2, 3})), Error) << "x not increasing";
  EXPECT_THROW(check_curve(curve({}, {})), Error) << "no points";
  EXPECT_NO_THROW(check_curve(eff()));
}

TEST(TShapeLookup, AVariableIntervalInterpolatesWrapsAndExtrapolatesBeforeTheFirstHour) {
  const TShape t = tshape(0, {10, 8, 20, 45, 35, 12}, {1, 4, 8, 12, 16, 24});
  EXPECT_DOUBLE_EQ(temperature_at(t, 0.5), 10 + 1.0 / 3.0) << "the line through points 1 and 2";
  EXPECT_DOUBLE_EQ(temperature_at(t, 6), 14);
  EXPECT_EQ(temperature_at(t, 24), 12);
  EXPECT_DOUBLE_EQ(temperature_at(t, 26), 10 - 2.0 / 3.0) << "26 h wraps to 2 h";
}

TEST(TShapeLookup, AFixedIntervalHoldsPointRoundOfHourOverInterval) {
  const TShape t = tshape(4, {5, 15, 40, 50, 30, 10});
  EXPECT_EQ(temperature_at(t, 6), 15);   // round(1.5) = 2
  EXPECT_EQ(temperature_at(t, 10), 15);  // round(2.5) = 2 (halves to even)
  EXPECT_EQ(temperature_at(t, 2), 10);   // round(0.5) = 0: the last point
  EXPECT_EQ(temperature_at(t, 30), 15);  // round(7.5) = 8, 8 mod 6 = 2
  EXPECT_EQ(temperature_at(tshape(1, {7}), 3), 7);
  EXPECT_THROW(temperature_at(tshape(1e-300, {1, 2}), 1e9), Error) << "no index holds the point";
}

}  // namespace
}  // namespace gridrl::model
