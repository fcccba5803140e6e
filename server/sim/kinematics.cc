#include "server/sim/kinematics.h"

namespace hh::sim {

LonLatRate RateDegPerS(const Velocity& v, double lat_deg) {
  return LonLatRate{v.u_mps / (kEarthRadiusM * std::cos(lat_deg * kDegToRad)) * kRadToDeg,
                    v.v_mps / kEarthRadiusM * kRadToDeg};
}

std::optional<LonLat> Rk4Step(double x, double y, double t, double h, GroundVelocityFn velocity) {
  auto stage = [&](double lon, double lat, double tt, LonLatRate* k) {
    Velocity v;
    if (!velocity(lon, lat, tt, &v)) return false;
    *k = RateDegPerS(v, lat);
    return true;
  };
  LonLatRate k1, k2, k3, k4;
  if (!stage(x, y, t, &k1) ||
      !stage(x + 0.5 * h * k1.lon_deg_per_s, y + 0.5 * h * k1.lat_deg_per_s, t + 0.5 * h, &k2) ||
      !stage(x + 0.5 * h * k2.lon_deg_per_s, y + 0.5 * h * k2.lat_deg_per_s, t + 0.5 * h, &k3) ||
      !stage(x + h * k3.lon_deg_per_s, y + h * k3.lat_deg_per_s, t + h, &k4)) {
    return std::nullopt;
  }
  return LonLat{
      x + h / 6 *
              (k1.lon_deg_per_s + 2 * k2.lon_deg_per_s + 2 * k3.lon_deg_per_s + k4.lon_deg_per_s),
      y + h / 6 *
              (k1.lat_deg_per_s + 2 * k2.lat_deg_per_s + 2 * k3.lat_deg_per_s + k4.lat_deg_per_s)};
}

}  // namespace hh::sim
