#include "server/planning/growth/solar.h"

#include <algorithm>
#include <cmath>

namespace hh::growth {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = kPi / 180.0;

double Mod(double x, double m) {
  const double r = std::fmod(x, m);
  return r < 0 ? r + m : r;
}

}  // namespace

SolarTerms SolarTermsAt(double unix_s) {
  const double jd = unix_s / 86400.0 + 2440587.5;
  const double jc = (jd - 2451545.0) / 36525.0;
  const double l0 = Mod(280.46646 + jc * (36000.76983 + jc * 0.0003032), 360.0);
  const double m = 357.52911 + jc * (35999.05029 - 0.0001537 * jc);
  const double e = 0.016708634 - jc * (0.000042037 + 0.0000001267 * jc);
  const double c = std::sin(m * kRad) * (1.914602 - jc * (0.004817 + 0.000014 * jc)) +
                   std::sin(2 * m * kRad) * (0.019993 - 0.000101 * jc) +
                   std::sin(3 * m * kRad) * 0.000289;
  const double true_long = l0 + c;
  const double omega = 125.04 - 1934.136 * jc;
  const double app_long = true_long - 0.00569 - 0.00478 * std::sin(omega * kRad);
  const double mean_obliq =
      23.0 + (26.0 + (21.448 - jc * (46.815 + jc * (0.00059 - jc * 0.001813))) / 60.0) / 60.0;
  const double obliq = mean_obliq + 0.00256 * std::cos(omega * kRad);
  SolarTerms t;
  t.declination_deg = std::asin(std::sin(obliq * kRad) * std::sin(app_long * kRad)) / kRad;
  const double y = std::tan(obliq * kRad / 2) * std::tan(obliq * kRad / 2);
  const double eot_rad = y * std::sin(2 * l0 * kRad) - 2 * e * std::sin(m * kRad) +
                         4 * e * y * std::sin(m * kRad) * std::cos(2 * l0 * kRad) -
                         0.5 * y * y * std::sin(4 * l0 * kRad) -
                         1.25 * e * e * std::sin(2 * m * kRad);
  t.equation_of_time_min = 4.0 * eot_rad / kRad;
  t.utc_minutes_of_day = Mod(unix_s, 86400.0) / 60.0;
  return t;
}

double HourAngleDeg(const SolarTerms& terms, double lon_deg) {
  const double true_solar_min =
      Mod(terms.utc_minutes_of_day + terms.equation_of_time_min + 4.0 * lon_deg, 1440.0);
  return true_solar_min / 4.0 - 180.0;
}

double SinElevation(double lat_deg, double declination_deg, double hour_angle_deg) {
  return std::sin(lat_deg * kRad) * std::sin(declination_deg * kRad) +
         std::cos(lat_deg * kRad) * std::cos(declination_deg * kRad) *
             std::cos(hour_angle_deg * kRad);
}

double SolarElevationDeg(double lon_deg, double lat_deg, double unix_s) {
  const SolarTerms t = SolarTermsAt(unix_s);
  const double s = SinElevation(lat_deg, t.declination_deg, HourAngleDeg(t, lon_deg));
  return std::asin(std::clamp(s, -1.0, 1.0)) / kRad;
}

double ClearSkyIrradianceFromSin(double sin_elevation) {
  const double s = std::max(sin_elevation, 1e-4);
  return std::max(1368.0 * s * (0.34 + 0.19 * std::log(s)), 0.0);
}

double ClearSkyIrradianceWpm2(double lon_deg, double lat_deg, double unix_s) {
  const SolarTerms t = SolarTermsAt(unix_s);
  return ClearSkyIrradianceFromSin(
      SinElevation(lat_deg, t.declination_deg, HourAngleDeg(t, lon_deg)));
}

}  // namespace hh::growth
