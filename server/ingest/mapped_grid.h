// 2-D longitude/latitude that a file does not store as such: computed from a CF grid_mapping
// (projection.h) over 1-D projection_x/y_coordinate or rotated grid_longitude/grid_latitude axes,
// or POP's ULONG/ULAT (ULON) found by name and converted from radians when their units say so.
// The result feeds the curvilinear reader (curvilinear.h) as if the file had 2-D lon/lat.
//
// Contract:
// - ComputedCoords returns nullopt when the file's own 2-D lon/lat (Find2dCoord, in degrees) can
//   be used, or when u has neither a grid_mapping nor POP coordinates: the caller goes on as
//   before.
// - With a grid_mapping and no 2-D lon/lat: the mapping must be supported (kSupportedMappings),
//   else UNSUPPORTED naming the supported ones and the fixes (add 2-D lon/lat, or regrid first);
//   u's x and y dimensions are found by their coordinates' standard_name
//   (projection_x/y_coordinate, grid_longitude/latitude) or axis (X/Y); projected axes must have
//   length units (m or km, UNKNOWN_UNITS otherwise), rotated axes degrees (or radians).
// - A 1-D axis that decreases along its index sets flip_x / flip_y: CF x_/y_ components point to
//   increasing x/y, so along the index they change sign.
// - Failures are IngestError statuses; nothing throws.
#ifndef HITCHHIKE_SERVER_INGEST_MAPPED_GRID_H_
#define HITCHHIKE_SERVER_INGEST_MAPPED_GRID_H_

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"

namespace hh::ingest {

struct Coords2d {
  std::vector<int> dims;         // {y dimension, x dimension} of u
  std::vector<double> lon, lat;  // degrees, ny * nx, lon[j * nx + i]; NaN: no position
  bool flip_x = false, flip_y = false;
  std::string mapping;  // grid_mapping_name ("" for POP coordinates)
  std::vector<std::pair<std::string, std::string>> meta;  // e.g. "ingest.grid_mapping"
};

absl::StatusOr<std::optional<Coords2d>> ComputedCoords(int ncid, const std::string& path, int uid);

// True when dimension `dimid` has a 1-D projected or rotated axis (the axes ComputedCoords
// reads: projection_x/y_coordinate, grid_longitude/latitude, axis X/Y, or x/y/rlon/rlat/xc/yc)
// whose values decrease along the index. For files with such axes beside their own 2-D lon/lat:
// CF x_/y_ components point to increasing x/y there too.
bool DecreasingProjectedAxis(int ncid, int dimid);

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_MAPPED_GRID_H_
