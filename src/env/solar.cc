#include "env/solar.h"

#include <algorithm>
#include <cmath>

namespace gridrl::env {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Direct-beam-like clear-sky intensity at solar elevation `elev` (radians), unnormalised.
double intensity(double elev) {
  if (elev <= 0) return 0.0;
  const double air_mass =
      1.0 / (std::sin(elev) + 0.50572 * std::pow(elev / kDeg + 6.07995, -1.6364));
  return std::sin(elev) * std::pow(0.7, std::pow(air_mass, 0.678));
}

double elevation(double day_of_year, double solar_hour, double latitude_deg) {
  const double declination = 23.44 * kDeg * std::sin(2 * kPi * (284.0 + day_of_year) / 365.0);
  const double hour_angle = (solar_hour - 12.0) * 15.0 * kDeg;
  const double lat = latitude_deg * kDeg;
  return std::asin(std::sin(lat) * std::sin(declination) +
                   std::cos(lat) * std::cos(declination) * std::cos(hour_angle));
}

// The year's highest intensity: solar noon on the day the sun stands highest. North of the
// tropics that is the June solstice (day 172); in the tropics and the south it is not, and
// normalising by June's noon there gave irradiance above 1 (p_env above the PV's rating).
// A year of noons is ~365 x 0.2 us: kept per thread for the latitude last asked (one per run).
double yearly_peak_intensity(double latitude_deg) {
  thread_local double cached_latitude_deg = std::nan("");
  thread_local double cached_peak = 0;
  if (latitude_deg == cached_latitude_deg) return cached_peak;
  double peak = 0;
  for (int day = 1; day <= 365; ++day) {
    peak = std::max(peak, intensity(elevation(day, 12.0, latitude_deg)));
  }
  cached_latitude_deg = latitude_deg;
  cached_peak = peak;
  return peak;
}

// The elevation (radians) at `hours` since midnight, January 1st (wrapped to the year).
double elevation_at(double hours, double latitude_deg) {
  constexpr double kHoursPerYear = 8760;
  const double hour_of_year = std::fmod(hours, kHoursPerYear);
  const double day = std::floor(hour_of_year / 24.0) + 1.0;
  const double solar_hour = std::fmod(hour_of_year, 24.0);
  return elevation(day, solar_hour, latitude_deg);
}

}  // namespace

double clear_sky_irradiance(int hour_of_year, double latitude_deg) {
  return clear_sky_irradiance_at(hour_of_year + 0.5, latitude_deg);  // middle of the hour
}

double clear_sky_irradiance_at(double hours, double latitude_deg) {
  const double peak = yearly_peak_intensity(latitude_deg);
  if (peak <= 0) return 0.0;
  return intensity(elevation_at(hours, latitude_deg)) / peak;
}

double solar_elevation_deg(double hours, double latitude_deg) {
  return elevation_at(hours, latitude_deg) / kDeg;
}

}  // namespace gridrl::env
