#include "server/planning/geo/sphere.h"

#include <algorithm>
#include <cmath>

#include "server/planning/geo/lonlat_grid.h"

namespace hh {

double GreatCircleDistanceM(double lon1, double lat1, double lon2, double lat2) {
  const double p1 = lat1 * kDegToRad, p2 = lat2 * kDegToRad;
  const double dp = p2 - p1, dl = (lon2 - lon1) * kDegToRad;
  const double a = std::sin(dp / 2) * std::sin(dp / 2) +
                   std::cos(p1) * std::cos(p2) * std::sin(dl / 2) * std::sin(dl / 2);
  return 2 * kEarthRadiusM * std::asin(std::min(1.0, std::sqrt(a)));
}

double InitialBearingDeg(double lon1, double lat1, double lon2, double lat2) {
  const double p1 = lat1 * kDegToRad, p2 = lat2 * kDegToRad;
  const double dl = (lon2 - lon1) * kDegToRad;
  const double y = std::sin(dl) * std::cos(p2);
  const double x = std::cos(p1) * std::sin(p2) - std::sin(p1) * std::cos(p2) * std::cos(dl);
  return NormalizeBearingDeg(std::atan2(y, x) * kRadToDeg);
}

void DestinationPoint(double lon, double lat, double bearing_deg, double distance_m,
                      double* out_lon, double* out_lat) {
  const double d = distance_m / kEarthRadiusM;
  const double b = bearing_deg * kDegToRad;
  const double p1 = lat * kDegToRad, l1 = lon * kDegToRad;
  const double p2 =
      std::asin(std::sin(p1) * std::cos(d) + std::cos(p1) * std::sin(d) * std::cos(b));
  const double l2 = l1 + std::atan2(std::sin(b) * std::sin(d) * std::cos(p1),
                                    std::cos(d) - std::sin(p1) * std::sin(p2));
  *out_lat = p2 * kRadToDeg;
  *out_lon = l2 * kRadToDeg;
}

double NormalizeBearingDeg(double deg) {
  double r = std::fmod(deg, 360.0);
  if (r < 0) r += 360.0;
  if (r >= 360.0) r -= 360.0;
  return r == 0.0 ? 0.0 : r;  // never -0
}

}  // namespace hh
