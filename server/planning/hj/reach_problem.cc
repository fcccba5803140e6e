#include "server/planning/hj/reach_problem.h"

#include <cmath>

#include "absl/strings/str_format.h"
#include "server/planning/common/time_util.h"
#include "server/planning/geo/sphere.h"

namespace hh {

absl::StatusOr<HjProblem> MakeReachProblem(const FlowField& flow, const TargetDisk& target,
                                           double u_max_mps, double t_start, double horizon_s) {
  const LonLatGrid& g = flow.grid();
  if (!(u_max_mps > 0) || !std::isfinite(u_max_mps)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("u_max must be a positive speed in m/s, got %g", u_max_mps));
  }
  if (!(target.radius_m > 0) || !std::isfinite(target.radius_m)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("target radius must be positive, got %g m", target.radius_m));
  }
  if (!(horizon_s > 0) || !std::isfinite(horizon_s)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("horizon must be positive, got %g s", horizon_s));
  }
  if (!g.Contains(target.lon_deg, target.lat_deg)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("target (%g, %g) is outside the grid [%g, %g] x [%g, %g]", target.lon_deg,
                        target.lat_deg, g.lon0_deg, g.lon_max_deg(), g.lat0_deg, g.lat_max_deg()));
  }
  const double t_end = t_start + horizon_s;
  if (flow.num_times() > 1 && (!flow.CoversTime(t_start) || !flow.CoversTime(t_end))) {
    return absl::OutOfRangeError(absl::StrFormat(
        "the currents cover %s .. %s, but the plan needs %s .. %s",
        FormatRfc3339(flow.times_unix_s().front()), FormatRfc3339(flow.times_unix_s().back()),
        FormatRfc3339(t_start), FormatRfc3339(t_end)));
  }
  HjProblem p;
  p.kind = "reach";
  p.objective = Objective::kMinimize;
  p.u_max_mps = u_max_mps;
  p.gap_speed_mps = u_max_mps + flow.max_speed_mps();
  p.t_start_unix_s = t_start;
  p.t_end_unix_s = t_end;
  p.target = target;
  p.obstacle = flow.land_mask();
  p.terminal_value.assign(g.size(), 0.0);
  p.frozen.assign(g.size(), 0);
  p.frozen_running_cost = -1.0;
  p.target_sdf_m.assign(g.size(), 0.0);
  p.local_target_band = true;
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      const size_t c = g.index(i, j);
      const double d =
          GreatCircleDistanceM(g.lon_deg(i), g.lat_deg(j), target.lon_deg, target.lat_deg);
      const double outside = d - target.radius_m;
      p.target_sdf_m[c] = outside;
      if (outside <= 0) p.frozen[c] = 1;
      p.terminal_value[c] = std::max(0.0, outside) / p.gap_speed_mps;
    }
  }
  if (flow.IsLandAt(target.lon_deg, target.lat_deg)) {
    return absl::InvalidArgumentError(absl::StrFormat("target (%g, %g) is on land or an obstacle",
                                                      target.lon_deg, target.lat_deg));
  }
  return p;
}

absl::StatusOr<HjProblem> MakeFixedTimeReachProblem(const FlowField& flow, const TargetDisk& target,
                                                    double u_max_mps, double t_start_unix_s,
                                                    double horizon_s) {
  auto p = MakeReachProblem(flow, target, u_max_mps, t_start_unix_s, horizon_s);
  if (!p.ok()) return p.status();
  p->kind = "running-cost";
  p->terminal_value = std::move(p->target_sdf_m);
  p->target_sdf_m.clear();
  p->frozen.clear();
  p->local_target_band = false;
  return p;
}

}  // namespace hh
