// The clear-sky shape of the solar scenario stays in [0, 1] at every latitude, so that
// p_env = p_rated x irradiance x cloud never exceeds the PV's rated power.
#include "env/solar.h"

#include <gtest/gtest.h>

#include <algorithm>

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

TEST(ClearSkyIrradiance, NightIsDark) {
  EXPECT_EQ(clear_sky_irradiance(0, 42.0), 0.0);              // January 1st, 00:00-01:00
  EXPECT_GT(clear_sky_irradiance(171 * 24 + 12, 42.0), 0.9);  // June 21st, 12:00-13:00
}

}  // namespace
}  // namespace gridrl::env
