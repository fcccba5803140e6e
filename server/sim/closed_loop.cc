#include "server/sim/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "server/geo/lonlat_grid.h"
#include "server/hj/heading.h"

namespace hh {

std::string TrackStatusName(TrackStatus s) {
  switch (s) {
    case TrackStatus::kArrived:
      return "arrived";
    case TrackStatus::kTimeout:
      return "timeout";
    case TrackStatus::kStranded:
      return "stranded";
    case TrackStatus::kOutOfDomain:
      return "out-of-domain";
  }
  return "?";
}

Track SimulateClosedLoop(const ValueFunction& vf, const TrueCurrent& truth,
                         const TrueObstacle& is_obstacle, double lon, double lat, double t,
                         double t_end, double dt_s) {
  Track track;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double um = vf.meta().u_max_mps;
  auto rate = [&](double x, double y, double tt, double ue, double un, double* dx, double* dy) {
    const Velocity v = truth(x, y, tt);
    *dx = (v.u_mps + ue) / (kEarthRadiusM * std::cos(y * kDegToRad)) * kRadToDeg;
    *dy = (v.v_mps + un) / kEarthRadiusM * kRadToDeg;
  };
  t_end = std::min(t_end, vf.t_end());
  for (;;) {
    TrackPoint p{lon, lat, t, nan, 0, nan};
    auto ans = QueryPoint(vf, lon, lat, t);
    if (!ans.ok()) {
      track.points.push_back(p);
      track.status = TrackStatus::kOutOfDomain;
      return track;
    }
    if (ans->ttr_s) p.ttr_s = *ans->ttr_s;
    if (ans->heading_deg) p.heading_deg = *ans->heading_deg;
    p.thrust_fraction = ans->thrust_fraction;
    track.points.push_back(p);
    if (ans->in_target) {
      track.status = TrackStatus::kArrived;
      return track;
    }
    if (t >= t_end - 1e-6) {
      track.status = TrackStatus::kTimeout;
      return track;
    }
    double ue = 0, un = 0;
    if (ans->heading_deg) {
      const double h = *ans->heading_deg * kDegToRad;
      ue = um * ans->thrust_fraction * std::sin(h);
      un = um * ans->thrust_fraction * std::cos(h);
    }
    const double h = std::min(dt_s, t_end - t);
    double k1x, k1y, k2x, k2y, k3x, k3y, k4x, k4y;
    rate(lon, lat, t, ue, un, &k1x, &k1y);
    rate(lon + 0.5 * h * k1x, lat + 0.5 * h * k1y, t + 0.5 * h, ue, un, &k2x, &k2y);
    rate(lon + 0.5 * h * k2x, lat + 0.5 * h * k2y, t + 0.5 * h, ue, un, &k3x, &k3y);
    rate(lon + h * k3x, lat + h * k3y, t + h, ue, un, &k4x, &k4y);
    lon += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    lat += h / 6 * (k1y + 2 * k2y + 2 * k3y + k4y);
    t += h;
    if (is_obstacle && is_obstacle(lon, lat)) {
      track.points.push_back({lon, lat, t, nan, 0, nan});
      track.status = TrackStatus::kStranded;
      return track;
    }
  }
}

}  // namespace hh
