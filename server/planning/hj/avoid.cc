#include "server/planning/hj/avoid.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_format.h"
#include "server/planning/hj/reach_problem.h"

namespace hh {

std::vector<double> AvoidClearanceM(const FlowField& flow,
                                    const std::vector<float>& dist_to_obstacle_km) {
  const LonLatGrid& g = flow.grid();
  std::vector<double> c(g.size(), 0.0);
  if (dist_to_obstacle_km.size() != g.size()) return {};
  for (int j = 0; j < g.nlat; ++j) {
    const double half_cell_m = 0.5 * std::min(g.dlat_deg * LonLatGrid::north_m_per_deg(),
                                              g.dlon_deg * g.east_m_per_deg(j));
    for (int i = 0; i < g.nlon; ++i) {
      const size_t q = g.index(i, j);
      c[q] = flow.land_mask()[q]
                 ? -half_cell_m
                 : std::min<double>(1e12, 1000.0 * dist_to_obstacle_km[q]) - half_cell_m;
    }
  }
  return c;
}

absl::StatusOr<ValueFunction> SolveAvoid(const FlowField& flow,
                                         const std::vector<double>& clearance_m, double u_max_mps,
                                         double t_start, double horizon_s,
                                         const SolverOptions& options) {
  const size_t n = flow.grid().size();
  if (clearance_m.size() != n) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "avoid solve: %d clearances for a grid of %d nodes", clearance_m.size(), n));
  }
  if (!(u_max_mps >= 0) || !(horizon_s > 0)) {
    return absl::InvalidArgumentError("avoid solve: u_max must be >= 0 and the horizon > 0");
  }
  if (!flow.CoversTime(t_start) || !flow.CoversTime(t_start + horizon_s)) {
    return absl::OutOfRangeError("avoid solve: the flow does not cover the horizon");
  }
  HjProblem p;
  p.kind = "avoid";
  p.objective = Objective::kMaximize;
  p.u_max_mps = u_max_mps;
  p.t_start_unix_s = t_start;
  p.t_end_unix_s = t_start + horizon_s;
  p.terminal_value = clearance_m;
  p.value_ceiling = clearance_m;
  p.obstacle.assign(n, 0);  // obstacles are nodes of zero current whose clearance is <= 0
  SolverOptions o = options;
  return SolveBackward(p, flow, o);
}

bool Inevitable(const ValueFunction& avoid, double lon_deg, double lat_deg, double t_unix_s) {
  if (!avoid.CheckQuery(lon_deg, lat_deg, t_unix_s).ok()) return false;
  return avoid.ValueAt(lon_deg, lat_deg, t_unix_s) <= 0;
}

}  // namespace hh
