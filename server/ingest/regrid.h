// Bilinear regridding from a curvilinear grid (2-D lon/lat on the same points as u/v) onto a
// regular LonLatGrid.
//
// Contract:
// - PlanRegrid takes node coordinates lon/lat (ny*nx, row-major, longitudes already unwrapped
//   into one continuous range) and builds a regular target grid covering their bounding box at
//   `grid_deg` spacing (0: the native spacing, `native_deg`: per source cell the spacing of its
//   nodes along longitude and along latitude, in degrees, from the cell's edge vectors; the finer
//   of the two medians, so the default is native resolution or finer in both directions).
// - Cells across the seam of the unwrapped longitudes (global or polar grids) are matched 360 deg
//   away; cells spanning more than 180 deg of longitude (around a pole) cover no target node.
// - Each target node inside a source cell gets the bilinear value of the cell's four corners at
//   the inverse-bilinear position (exact for linear fields on parallelogram cells). When `valid`
//   is given (ny*nx, 1 = usable), invalid nodes take no part: they neither widen the bounding box
//   nor enter the mean spacing, and cells with an invalid corner cover no target node. A target
//   node outside every source cell, or whose cell has a NaN corner, is NaN (land): land can grow by
//   up to one source cell, never shrink.
#ifndef HITCHHIKE_SERVER_INGEST_REGRID_H_
#define HITCHHIKE_SERVER_INGEST_REGRID_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh::ingest {

struct RegridPlan {
  LonLatGrid grid;
  double native_deg = 0;  // the source's native spacing (above)
  // Per target node: the four source indices (-1: no source cell) and weights.
  std::vector<int> src[4];
  std::vector<double> w[4];
};

absl::StatusOr<RegridPlan> PlanRegrid(const std::vector<double>& lon_deg,
                                      const std::vector<double>& lat_deg, int ny, int nx,
                                      double grid_deg, const std::vector<uint8_t>* valid = nullptr);

// dst has plan.grid.size() values; src has ny*nx values (NaN for land).
void ApplyRegrid(const RegridPlan& plan, const double* src, float* dst);

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_REGRID_H_
