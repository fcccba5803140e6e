// Map layers of a FlowField for dashboards (api_map.cc serves them): the obstacle mask as boxes,
// and the currents block-averaged onto a coarser grid. Pure functions, no I/O.
//
// Contract:
// - ObstacleBoxes covers every obstacle node of flow.land_mask() (land and the obstacles added
//   to it) with boxes of half a cell around each node, on the mask coarsened by `stride` nodes
//   per side (a coarse cell is an obstacle when any node of its block is); runs of obstacle
//   cells along a row are one box, and runs with the same ends in consecutive rows merge into
//   one. Boxes never overlap. FitObstacleBoxes doubles the stride from 1 until at most
//   max_boxes remain (a single box over the whole grid always fits; max_boxes < 1 is
//   INVALID_ARGUMENT).
// - StridedCurrents averages u, v at time t (linear between slices, held outside them) over the
//   water nodes of each stride × stride block of nodes (the last block of a row or column may be
//   smaller); a block of obstacle nodes only is land with u = v = 0. Point positions are the mean
//   lon/lat of their block. stride < 1 is INVALID_ARGUMENT.
#ifndef HITCHHIKE_SERVER_SERVING_MAP_LAYERS_H_
#define HITCHHIKE_SERVER_SERVING_MAP_LAYERS_H_

#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"

namespace hh::serving {

struct LonLatRect {
  double west_deg = 0, south_deg = 0, east_deg = 0, north_deg = 0;
};

struct ObstacleBoxes {
  int stride = 1;
  std::vector<LonLatRect> boxes;
  int obstacle_nodes = 0;  // On the solve's own grid.
};

ObstacleBoxes BoxObstacles(const FlowField& flow, int stride);
absl::StatusOr<ObstacleBoxes> FitObstacleBoxes(const FlowField& flow, int max_boxes);

struct StridedField {
  int stride = 1;
  std::vector<double> lon_deg, lat_deg;  // nx and ny block centres
  std::vector<float> u_mps, v_mps;       // ny * nx, row-major by latitude
  std::vector<bool> land;
  double max_speed_mps = 0;
};

// Blocks per side for `stride` nodes per side on n nodes.
inline int Blocks(int n, int stride) { return (n + stride - 1) / stride; }

absl::StatusOr<StridedField> StridedCurrents(const FlowField& flow, double t_unix_s, int stride);

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_MAP_LAYERS_H_
