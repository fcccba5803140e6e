// Solar position against published values: the equinox and solstice declinations (USNO dates),
// the equation of time's extremes, the NREL SPA paper's worked example (Reda & Andreas 2004,
// Golden CO, 2003-10-17 19:30:30 UTC: declination -9.31434 deg, equation of time 14.641503 min,
// topocentric zenith 50.11162 deg), noon elevations at the equinox, sunrise and night.
#include <gtest/gtest.h>

#include <cmath>

#include "server/planning/growth/solar.h"

namespace hh::growth {
namespace {

// 2024-03-20T03:06:00Z, the March equinox (USNO).
constexpr double kEquinox2024 = 1710903960;
// 2024-06-20T20:51:00Z, the June solstice.
constexpr double kSolstice2024 = 1718916660;

double MaxElevationOfDay(double lon, double lat, double day_start) {
  double best = -90;
  for (int m = 0; m < 1440; ++m)
    best = std::max(best, SolarElevationDeg(lon, lat, day_start + 60.0 * m));
  return best;
}

TEST(Solar, DeclinationAtEquinoxAndSolstice) {
  EXPECT_NEAR(SolarTermsAt(kEquinox2024).declination_deg, 0.0, 0.01);
  // Obliquity of the ecliptic in 2024: 23.4362 deg (IAU 2006: 23.43928 - 0.013 * 0.24).
  EXPECT_NEAR(SolarTermsAt(kSolstice2024).declination_deg, 23.436, 0.01);
  // 2024-12-21T09:20:00Z, the December solstice.
  EXPECT_NEAR(SolarTermsAt(1734772800).declination_deg, -23.436, 0.01);
}

TEST(Solar, EquationOfTimeExtremes) {
  // Published extremes: about -14.2 min around 11-12 February, +16.4 min around 3 November.
  EXPECT_NEAR(SolarTermsAt(1707652800).equation_of_time_min, -14.2, 0.15);  // 2024-02-11T12Z
  EXPECT_NEAR(SolarTermsAt(1730635200).equation_of_time_min, 16.4, 0.15);   // 2024-11-03T12Z
}

TEST(Solar, NrelSpaWorkedExample) {
  const double t = 1066419030;  // 2003-10-17T19:30:30Z
  const double lat = 39.742476, lon = -105.1786;
  const SolarTerms s = SolarTermsAt(t);
  EXPECT_NEAR(s.declination_deg, -9.31434, 0.01);
  EXPECT_NEAR(s.equation_of_time_min, 14.641503, 0.1);
  // The SPA's zenith includes refraction (0.016 deg there) and parallax: within 0.1 deg.
  EXPECT_NEAR(SolarElevationDeg(lon, lat, t), 90.0 - 50.11162, 0.1);
}

TEST(Solar, NoonElevationAtTheEquinox) {
  const double day = 1710892800;  // 2024-03-20T00:00Z
  // On the equator at the longitude whose solar noon is the equinox instant the sun is overhead.
  const double eot = SolarTermsAt(kEquinox2024).equation_of_time_min;
  const double lon_noon = (720.0 - (kEquinox2024 - day) / 60.0 - eot) / 4.0;
  EXPECT_NEAR(SolarElevationDeg(lon_noon, 0, kEquinox2024), 90.0, 0.05);
  // At 40 N the noon sun stands 90 - 40 = 50 deg high (the declination then is within 0.02 deg
  // of 0 over the hours around the instant).
  EXPECT_NEAR(SolarElevationDeg(lon_noon, 40, kEquinox2024), 50.0, 0.05);
  // Greenwich, 12 hours later: declination +0.15 deg (0.0165 deg/h), so 50.15 at 40 N.
  EXPECT_NEAR(MaxElevationOfDay(0, 40, day), 50.15, 0.1);
  EXPECT_NEAR(MaxElevationOfDay(0, -40, day), 49.85, 0.1);
}

TEST(Solar, HourAngleIsZeroAtSolarNoonAndSignedByMorning) {
  const SolarTerms s = SolarTermsAt(kSolstice2024);
  // Solar noon at lon: 12:00 - 4 lon - EoT minutes UTC.
  for (double lon : {-120.0, -30.0, 0.0, 45.0, 150.0}) {
    const double noon_min = 720.0 - 4.0 * lon - s.equation_of_time_min;
    SolarTerms at = s;
    at.utc_minutes_of_day = std::fmod(noon_min + 1440.0, 1440.0);
    EXPECT_NEAR(HourAngleDeg(at, lon), 0.0, 1e-9) << lon;
    at.utc_minutes_of_day = std::fmod(noon_min - 60 + 1440.0, 1440.0);
    EXPECT_NEAR(HourAngleDeg(at, lon), -15.0, 1e-9) << lon;
  }
}

TEST(Solar, SunriseAndSunsetHaveZeroElevation) {
  // cos H0 = -tan(lat) tan(decl): the geometric sunrise hour angle.
  const double day = 1718841600;  // 2024-06-20T00:00Z
  for (double lat : {0.0, 30.0, 52.0, -35.0}) {
    const SolarTerms s = SolarTermsAt(day + 43200);
    const double h0 =
        std::acos(-std::tan(lat * M_PI / 180) * std::tan(s.declination_deg * M_PI / 180)) * 180 /
        M_PI;
    // Greenwich: sunrise at 12:00 - EoT - 4 h0 minutes UTC.
    const double rise = day + 60.0 * (720.0 - s.equation_of_time_min - 4.0 * h0);
    const double set = day + 60.0 * (720.0 - s.equation_of_time_min + 4.0 * h0);
    EXPECT_NEAR(SolarElevationDeg(0, lat, rise), 0.0, 0.05) << lat;
    EXPECT_NEAR(SolarElevationDeg(0, lat, set), 0.0, 0.05) << lat;
    EXPECT_GT(SolarElevationDeg(0, lat, rise + 600), 0.5);
    EXPECT_LT(SolarElevationDeg(0, lat, rise - 600), -0.5);
  }
  // London, 2024-06-20: published sunrise 04:43 BST = 03:43 UTC (refracted, upper limb, i.e. the
  // geometric centre at -0.83 deg).
  EXPECT_NEAR(SolarElevationDeg(-0.1276, 51.5072, day + 3 * 3600 + 43 * 60), -0.83, 0.2);
}

TEST(Solar, ClearSkyIrradiance) {
  // Overhead sun: 1368 * 0.34 = 465.12 W/m^2.
  EXPECT_NEAR(ClearSkyIrradianceFromSin(1.0), 465.12, 1e-9);
  // s = 0.5: 1368 * 0.5 * (0.34 + 0.19 ln 0.5) = 684 * 0.208302... = 142.48
  EXPECT_NEAR(ClearSkyIrradianceFromSin(0.5), 684 * (0.34 + 0.19 * std::log(0.5)), 1e-9);
  EXPECT_NEAR(ClearSkyIrradianceFromSin(0.5), 142.478, 1e-3);
  // Below ~9.6 deg (s < exp(-0.34/0.19) = 0.1670) and at night: 0.
  EXPECT_EQ(ClearSkyIrradianceFromSin(0.16), 0.0);
  EXPECT_GT(ClearSkyIrradianceFromSin(0.175), 0.0);
  EXPECT_EQ(ClearSkyIrradianceFromSin(-0.5), 0.0);
  // Greenwich at local midnight.
  EXPECT_EQ(ClearSkyIrradianceWpm2(0, 45, 1718841600), 0.0);
  EXPECT_GT(ClearSkyIrradianceWpm2(0, 45, 1718841600 + 43200), 300.0);
}

}  // namespace
}  // namespace hh::growth
