#include "server/planning/hj/heading.h"

#include <cmath>
#include <limits>

#include "server/planning/geo/sphere.h"

namespace hh {

absl::StatusOr<PointAnswer> QueryPoint(const ValueFunction& vf, double lon, double lat, double t) {
  PointAnswer a;
  const ValueMeta& m = vf.meta();
  if (absl::Status s = vf.CheckQuery(lon, lat, t); !s.ok()) {
    // Outside a planning box chosen by the speed bound (or the operating area) the target is
    // out of reach by construction; outside the times, or with no box, it is a caller error.
    const bool time_ok = vf.CheckQuery(vf.grid().lon0_deg, vf.grid().lat0_deg, t).ok();
    if (!m.forecast_box || !m.forecast_box->Contains(lon, lat) || !time_ok) return s;
    a.value = std::numeric_limits<double>::infinity();
    a.note = "outside the planning box (" + m.planning_grid + "): the target is out of reach";
    return a;
  }
  if (vf.IsObstacleAt(lon, lat)) {
    a.obstacle = true;
    a.value = std::numeric_limits<double>::infinity();
    a.note = "position is on land or an obstacle";
    return a;
  }
  a.value = vf.ValueAt(lon, lat, t);
  const bool reach = m.kind == "reach";
  if (reach) {
    const double d = GreatCircleDistanceM(lon, lat, m.target.lon_deg, m.target.lat_deg);
    a.in_target = d <= m.target.radius_m;
    a.reachable = a.in_target || a.value <= 0;
    if (a.reachable) {
      a.ttr_s = a.in_target ? 0.0 : std::max(0.0, vf.t_end() + a.value - t);
      a.arrival_unix_s = t + *a.ttr_s;
      a.closest_approach_m = 0.0;
    } else {
      a.closest_approach_m = a.value * (m.gap_speed_mps > 0 ? m.gap_speed_mps : m.u_max_mps);
    }
  }
  if (a.in_target) {
    a.note = "inside the target: no thrust needed";
    return a;
  }
  const MetricGradient g = vf.GradientAt(lon, lat, t);
  const double norm = std::hypot(g.east_per_m, g.north_per_m);
  a.gradient_norm_per_m = norm;
  // J changes by less than 1e-9 of its scale per metre: the direction is numerical noise.
  const double scale = std::max(1.0, std::abs(a.value)) * 1e-12;
  if (!(norm > scale)) {
    a.note = "value gradient is numerically zero: every heading is equally good";
    return a;
  }
  const double sign = m.objective == Objective::kMinimize ? -1.0 : 1.0;
  const double ue = sign * g.east_per_m / norm, un = sign * g.north_per_m / norm;
  a.heading_deg = NormalizeBearingDeg(std::atan2(ue, un) * 180.0 / 3.14159265358979323846);
  a.thrust_fraction = 1.0;
  return a;
}

}  // namespace hh
