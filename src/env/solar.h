// A clear-sky irradiance shape for the `solar` scenario mode: the sun's elevation from the
// day of year and hour at a latitude, and a simple air-mass attenuation (Meinel), normalised
// so that the year's highest sun (solar noon at the June solstice north of the tropics) gives 1.
#pragma once

namespace gridrl::env {

// hour_of_year: 0-based hour of a non-leap year (hour h covers [h, h+1), local solar time);
// the irradiance of its middle. Returns irradiance in [0, 1].
double clear_sky_irradiance(int hour_of_year, double latitude_deg);
// The irradiance at an instant: `hours` since midnight, January 1st (wrapped to the year).
double clear_sky_irradiance_at(double hours, double latitude_deg);
// The sun's elevation above the horizon at that instant, degrees (negative at night).
double solar_elevation_deg(double hours, double latitude_deg);

}  // namespace gridrl::env
