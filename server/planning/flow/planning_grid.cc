#include "server/planning/flow/planning_grid.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"

namespace hh {

absl::StatusOr<PlanningGrid> ChoosePlanningGrid(const FlowField& flow, double lon_t, double lat_t,
                                                double radius_m, double u_max_mps, double horizon_s,
                                                const PlanningGridOptions& o) {
  const LonLatGrid& g = flow.grid();
  if (!g.Contains(lon_t, lat_t)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("target (%g, %g) is outside the forecast grid [%g, %g] x [%g, %g]", lon_t,
                        lat_t, g.lon0_deg, g.lon_max_deg(), g.lat0_deg, g.lat_max_deg()));
  }
  if (!(radius_m > 0) || !(u_max_mps > 0) || !(horizon_s > 0) || !(o.min_target_cells > 0)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "planning grid needs a positive radius, u_max, horizon and min_target_cells (got %g m, "
        "%g m/s, %g s, %g)",
        radius_m, u_max_mps, horizon_s, o.min_target_cells));
  }
  const double m_per_deg = LonLatGrid::north_m_per_deg();
  PlanningGrid out;
  // Fractional node bounds of the box in the forecast grid.
  double x0, x1, y0, y1;
  if (o.operating_area.has_value()) {
    const LonLatBox& b = *o.operating_area;
    if (!(b.lon_max_deg > b.lon_min_deg) || !(b.lat_max_deg > b.lat_min_deg)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("operating area [%g, %g] x [%g, %g] is empty", b.lon_min_deg,
                          b.lon_max_deg, b.lat_min_deg, b.lat_max_deg));
    }
    const double xt = g.FracLon(lon_t);
    x0 = xt - (lon_t - b.lon_min_deg) / g.dlon_deg;
    x1 = xt + (b.lon_max_deg - lon_t) / g.dlon_deg;
    y0 = g.FracLat(b.lat_min_deg);
    y1 = g.FracLat(b.lat_max_deg);
  } else {
    // Two cells of margin beyond the bound keep the stencils off the box edge where it matters.
    out.bound_m = (flow.max_speed_mps() + u_max_mps) * horizon_s + radius_m;
    const double reach_lat_deg = out.bound_m / m_per_deg + 2 * g.dlat_deg;
    const double pole_lat = std::min(89.0, std::abs(lat_t) + reach_lat_deg);
    const double cos_min = g.cos_lat_at(pole_lat);
    const double reach_lon_deg =
        std::min(360.0, out.bound_m / (m_per_deg * cos_min)) + 2 * g.dlon_deg;
    const double xt = g.FracLon(lon_t), yt = g.FracLat(lat_t);
    x0 = xt - reach_lon_deg / g.dlon_deg;
    x1 = xt + reach_lon_deg / g.dlon_deg;
    y0 = yt - reach_lat_deg / g.dlat_deg;
    y1 = yt + reach_lat_deg / g.dlat_deg;
  }
  const int i0 = std::clamp(static_cast<int>(std::floor(x0 + 1e-9)), 0, g.nlon - 2);
  const int i1 = std::clamp(static_cast<int>(std::ceil(x1 - 1e-9)), i0 + 1, g.nlon - 1);
  const int j0 = std::clamp(static_cast<int>(std::floor(y0 + 1e-9)), 0, g.nlat - 2);
  const int j1 = std::clamp(static_cast<int>(std::ceil(y1 - 1e-9)), j0 + 1, g.nlat - 1);
  // Cells the radius spans at the forecast spacing (the coarser direction decides).
  const double dx_m = g.dlon_deg * m_per_deg * g.cos_lat_at(lat_t);
  const double dy_m = g.dlat_deg * m_per_deg;
  const double cells = radius_m / std::max(dx_m, dy_m);
  int refine = std::max(1, static_cast<int>(std::ceil(o.min_target_cells / cells - 1e-9)));
  auto nodes = [&](int f) {
    return (static_cast<double>(i1 - i0) * f + 1) * (static_cast<double>(j1 - j0) * f + 1);
  };
  const int wanted = refine;
  while (refine > 1 && nodes(refine) > o.max_nodes) --refine;
  auto grid =
      LonLatGrid::Create(g.lon_deg(i0), g.lat_deg(j0), g.dlon_deg / refine, g.dlat_deg / refine,
                         (i1 - i0) * refine + 1, (j1 - j0) * refine + 1, g.metric);
  if (!grid.ok()) return grid.status();
  out.grid = *grid;
  out.refine = refine;
  out.note = absl::StrFormat(
      "box %.4f..%.4f E, %.4f..%.4f N (%s), %d x %d nodes at %.5f x %.5f deg (forecast "
      "spacing / %d), target radius %.2f cells",
      out.grid.lon0_deg, out.grid.lon_max_deg(), out.grid.lat0_deg, out.grid.lat_max_deg(),
      o.operating_area ? "operating area"
                       : absl::StrFormat("speed bound %.0f km", out.bound_m / 1e3).c_str(),
      out.grid.nlon, out.grid.nlat, out.grid.dlon_deg, out.grid.dlat_deg, refine, cells * refine);
  if (refine < wanted) {
    absl::StrAppendFormat(&out.note, "; under-resolved: %d-fold refinement would exceed %.0f nodes",
                          wanted, o.max_nodes);
  }
  return out;
}

absl::StatusOr<PlanningFlow> PlanningFlowFor(const FlowField& flow, double lon_t, double lat_t,
                                             double radius_m, double u_max_mps, double horizon_s,
                                             const PlanningGridOptions& o) {
  auto plan = ChoosePlanningGrid(flow, lon_t, lat_t, radius_m, u_max_mps, horizon_s, o);
  if (!plan.ok()) return plan.status();
  auto f = RegridFlow(flow, plan->grid);
  if (!f.ok()) return f.status();
  return PlanningFlow{*std::move(plan), *std::move(f)};
}

}  // namespace hh
