#include "server/sim/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/hj/heading.h"
#include "server/sim/kinematics.h"

namespace hh {

std::string TrackStatusName(sim::Status s) {
  return s == sim::Status::kSuccess ? "arrived" : sim::StatusName(s);
}

Track SimulateClosedLoop(const ValueFunction& vf, const TrueCurrent& truth,
                         const TrueObstacle& is_obstacle, double lon, double lat, double t,
                         double t_end, double dt_s) {
  Track track;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double um = vf.meta().u_max_mps;
  t_end = std::min(t_end, vf.t_end());
  for (;;) {
    TrackPoint p{lon, lat, t, nan, 0, nan};
    auto ans = QueryPoint(vf, lon, lat, t);
    if (!ans.ok()) {
      track.points.push_back(p);
      track.status = sim::Status::kOutOfDomain;
      return track;
    }
    if (ans->ttr_s) p.ttr_s = *ans->ttr_s;
    if (ans->heading_deg) p.heading_deg = *ans->heading_deg;
    p.thrust_fraction = ans->thrust_fraction;
    track.points.push_back(p);
    if (ans->in_target) {
      track.status = sim::Status::kSuccess;
      return track;
    }
    if (t >= t_end - 1e-6) {
      track.status = sim::Status::kTimeout;
      return track;
    }
    const Velocity thrust =
        ans->heading_deg ? sim::ThrustMps(um, ans->thrust_fraction, *ans->heading_deg) : Velocity{};
    const double h = std::min(dt_s, t_end - t);
    const std::optional<sim::LonLat> next =
        sim::Rk4Step(lon, lat, t, h, [&](double x, double y, double tt, Velocity* v) {
          const Velocity c = truth(x, y, tt);
          *v = Velocity{c.u_mps + thrust.u_mps, c.v_mps + thrust.v_mps};
          return true;
        });
    lon = next->lon_deg;
    lat = next->lat_deg;
    t += h;
    if (is_obstacle && is_obstacle(lon, lat)) {
      track.points.push_back({lon, lat, t, nan, 0, nan});
      track.status = sim::Status::kStranded;
      return track;
    }
  }
}

}  // namespace hh
