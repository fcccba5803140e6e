// The grid a mission is solved on: the part of the forecast that can matter, at a spacing that
// resolves the target. Used by `plan`, the server, the evaluation and what-ifs alike.
//
// Contract:
// - The box is the operating area when one is given; otherwise the speed bound: no point
//   farther than (max|v| + u_max) * horizon + radius from the target centre (great circle) can
//   reach the disk within the horizon. The box is clipped to the forecast and snapped outward to
//   forecast nodes.
// - The spacing is the forecast's, divided by the smallest integer factor (1 included) at which
//   the target radius spans at least min_target_cells cells in both directions; never coarser
//   than the forecast. Forecast nodes stay nodes of the planning grid.
// - The refinement is capped so that the planning grid has at most max_nodes nodes; `note` then
//   says the target is under-resolved.
#ifndef HITCHHIKE_SERVER_PLANNING_FLOW_PLANNING_GRID_H_
#define HITCHHIKE_SERVER_PLANNING_FLOW_PLANNING_GRID_H_

#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh {

struct PlanningGridOptions {
  // Target radius in cells of the planning grid (docs/numerics.md: below about 1.5 cells a
  // jet narrower than the target is not resolved).
  double min_target_cells = 2.0;
  std::optional<LonLatBox> operating_area;
  double max_nodes = 4e6;
};

struct PlanningGrid {
  LonLatGrid grid;
  int refine = 1;      // forecast spacing / planning spacing
  double bound_m = 0;  // speed-bound radius used for the box (0 with an operating area)
  std::string note;    // one line for value files and provenance
};

absl::StatusOr<PlanningGrid> ChoosePlanningGrid(const FlowField& flow, double target_lon_deg,
                                                double target_lat_deg, double radius_m,
                                                double u_max_mps, double horizon_s,
                                                const PlanningGridOptions& options = {});

// ChoosePlanningGrid, then the flow on that grid (RegridFlow).
struct PlanningFlow {
  PlanningGrid plan;
  FlowField flow;
};
absl::StatusOr<PlanningFlow> PlanningFlowFor(const FlowField& flow, double target_lon_deg,
                                             double target_lat_deg, double radius_m,
                                             double u_max_mps, double horizon_s,
                                             const PlanningGridOptions& options = {});

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_FLOW_PLANNING_GRID_H_
