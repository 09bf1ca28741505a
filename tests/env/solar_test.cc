// The clear-sky shape of the solar scenario: the sun's noon elevation at the solstices and the
// equinox against the textbook values (90 - latitude + declination, the declination +-23.44
// degrees at the solstices and 0 at the equinox), its course over a day, and an irradiance that
// stays in [0, 1] at every latitude, so that p_env = p_rated x irradiance x cloud never exceeds
// the PV's rated power.
#include "env/solar.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace gridrl::env {
namespace {

TEST(ClearSkyIrradiance, StaysInZeroToOneAndReachesNearOneAtEveryLatitude) {
  for (double latitude_deg : {-35.0, -10.0, 0.0, 10.0, 30.0, 42.0, 60.0}) {
    double highest = 0;
    for (int hour = 0; hour < 8760; ++hour) {
      const double g = clear_sky_irradiance(hour, latitude_deg);
      EXPECT_GE(g, 0.0) << latitude_deg << " hour " << hour;
      EXPECT_LE(g, 1.0) << latitude_deg << " hour " << hour;
      highest = std::max(highest, g);
    }
    EXPECT_GT(highest, 0.98) << latitude_deg;  // mid-hour samples miss the noon peak slightly
  }
}

// Hours since midnight, January 1st, of solar noon on day `day` (1 = January 1st).
double noon(int day) { return (day - 1) * 24.0 + 12.0; }

TEST(SolarElevation, NoonAtTheSolsticesAndTheEquinoxIsTheTextbookValue) {
  for (double latitude_deg : {0.0, 23.44, 42.0, 60.0, -35.0}) {
    SCOPED_TRACE(latitude_deg);
    // June 21st (day 172), December 21st (day 355): the declination's extremes; the elevation
    // is measured from the horizon the sun is over, so it is 90 - |latitude - declination|.
    EXPECT_NEAR(solar_elevation_deg(noon(172), latitude_deg), 90 - std::fabs(latitude_deg - 23.44),
                0.05);
    EXPECT_NEAR(solar_elevation_deg(noon(355), latitude_deg), 90 - std::fabs(latitude_deg + 23.44),
                0.05);
    // March 20th (day 79): the equinox of the calendar; the simple declination formula puts it
    // two days later, within a degree.
    EXPECT_NEAR(solar_elevation_deg(noon(79), latitude_deg), 90 - std::fabs(latitude_deg), 1.0);
  }
}

TEST(SolarElevation, RisesToNoonAndSetsSymmetricallyAtTheEquinox) {
  const double lat = 42.0;
  // At the equinox the sun rises at 6:00 and sets at 18:00 solar time everywhere.
  EXPECT_NEAR(solar_elevation_deg(noon(81) - 6, lat), 0.0, 0.1);
  EXPECT_NEAR(solar_elevation_deg(noon(81) + 6, lat), 0.0, 0.1);
  EXPECT_NEAR(solar_elevation_deg(noon(81) - 3, lat), solar_elevation_deg(noon(81) + 3, lat), 1e-9);
  EXPECT_LT(solar_elevation_deg(noon(81) - 3, lat), solar_elevation_deg(noon(81), lat));
  EXPECT_LT(solar_elevation_deg(noon(81) - 12, lat), -40.0);  // midnight
}

TEST(ClearSkyIrradiance, NightIsDark) {
  EXPECT_EQ(clear_sky_irradiance(0, 42.0), 0.0);              // January 1st, 00:00-01:00
  EXPECT_GT(clear_sky_irradiance(171 * 24 + 12, 42.0), 0.9);  // June 21st, 12:00-13:00
}

}  // namespace
}  // namespace gridrl::env
