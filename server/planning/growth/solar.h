// Solar position and clear-sky surface irradiance for the growth model (issue 15 §1).
//
// Contract: the NOAA solar-position algorithm (the NOAA ESRL "General Solar Position" spreadsheet,
// after Meeus, "Astronomical Algorithms"): declination and equation of time from the Julian
// century, hour angle from the true solar time at the given longitude. Good to about 0.01 deg in
// declination and 0.1 min in the equation of time for 1950-2050, i.e. well within 0.1 deg in
// elevation. Elevations are geometric (no atmospheric refraction: the sun's centre against the
// ideal horizon), so the elevation at the refracted sunrise is about -0.83 deg. Pure functions.
#ifndef HITCHHIKE_SERVER_PLANNING_GROWTH_SOLAR_H_
#define HITCHHIKE_SERVER_PLANNING_GROWTH_SOLAR_H_

namespace hh::growth {

// The time-only part of the solar position at one instant.
struct SolarTerms {
  double declination_deg = 0;
  double equation_of_time_min = 0;  // apparent minus mean solar time
  double utc_minutes_of_day = 0;    // [0, 1440)
};

SolarTerms SolarTermsAt(double unix_s);

// Hour angle (deg, 0 at local solar noon, negative in the morning) at longitude lon_deg (east
// positive) for the given terms, in [-180, 180).
double HourAngleDeg(const SolarTerms& terms, double lon_deg);

// sin(elevation) from latitude, declination and hour angle (all in degrees).
double SinElevation(double lat_deg, double declination_deg, double hour_angle_deg);

// Geometric solar elevation above the horizon (deg, negative at night).
double SolarElevationDeg(double lon_deg, double lat_deg, double unix_s);

// The clear-sky surface irradiance (W/m^2) for a given sin(elevation):
//   I_s = max(1368 * s * (0.34 + 0.19 * ln s), 0),  s = max(sin(elevation), 1e-4).
// Zero at night and below about 9.6 deg of elevation (where 0.34 + 0.19 ln s crosses 0).
double ClearSkyIrradianceFromSin(double sin_elevation);
double ClearSkyIrradianceWpm2(double lon_deg, double lat_deg, double unix_s);

}  // namespace hh::growth

#endif  // HITCHHIKE_SERVER_PLANNING_GROWTH_SOLAR_H_
