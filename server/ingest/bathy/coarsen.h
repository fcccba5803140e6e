// Bathymetry onto a planning grid, and depth-threshold obstacles.
//
// Contract:
// - CoarsenShallowest is conservative (it never makes water out of shallows or land): planning
//   node (i, j) gets the maximum elevation over the bathymetry nodes inside its cell
//   [lon - dlon/2, lon + dlon/2] x [lat - dlat/2, lat + dlat/2] (closed, 1e-9 cell slack), and
//   never less than the bathymetry node nearest to it. When the planning grid is finer than the
//   bathymetry the cell may hold no node; the value is then max(bilinear, nearest node), so a
//   node is always at least as shallow as its nearest bathymetry node. Longitudes are compared
//   modulo 360 (a -180..180 planning grid works on 0-360 bathymetry); a bathymetry grid spanning
//   360 deg is periodic. A cell that touches a NaN (no-data) node is NaN, which ObstacleMask
//   treats as an obstacle. Fails if a planning node lies outside the bathymetry hull by more than
//   half a bathymetry cell.
// - ObstacleMask: 1 where the water is shallower than min_depth_m, i.e. elevation > -min_depth_m,
//   and always where elevation >= 0 (so min_depth_m = 0 is "land only") or NaN. Negative
//   min_depth_m is treated as 0.
// - AddBathymetryObstacles: coarsens onto flow->grid(), masks at min_depth_m and adds the result
//   to the flow's own land mask (a union: the forecast's land stays land).
#ifndef HITCHHIKE_SERVER_INGEST_BATHY_COARSEN_H_
#define HITCHHIKE_SERVER_INGEST_BATHY_COARSEN_H_

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/ingest/bathy/bathymetry.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh {

inline constexpr double kDefaultMinDepthM = 150.0;

absl::StatusOr<std::vector<float>> CoarsenShallowest(const Bathymetry& bathy,
                                                     const LonLatGrid& planning_grid);

std::vector<uint8_t> ObstacleMask(const std::vector<float>& elevation_m,
                                  double min_depth_m = kDefaultMinDepthM);

absl::Status AddBathymetryObstacles(FlowField* flow, const Bathymetry& bathy,
                                    double min_depth_m = kDefaultMinDepthM);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_INGEST_BATHY_COARSEN_H_
