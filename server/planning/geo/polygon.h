// Lon/lat polygons with holes (forbidden zones): checks, containment and conservative
// rasterisation onto a LonLatGrid.
//
// Contract:
// - Edges are straight in lon/lat degrees (plate carree), not great circles.
// - NormalizePolygon checks every ring, in order, and fails with INVALID_ARGUMENT naming it
//   ("<what> ring K: ..."): at least 4 positions, finite coordinates, latitude in [-90, 90],
//   longitude in [-360, 360], closed (last position equal to the first), no repeated consecutive
//   position, no edge crossing or touching another edge of the same ring (self-intersection,
//   spikes included), every hole's positions inside the outer ring (ring 0).
// - Antimeridian rule: an edge always takes the short way round, |dlon| <= 180 deg. A ring whose
//   consecutive longitudes differ by more than 180 deg crosses the antimeridian there and is
//   unwrapped (the later positions moved by 360 deg), so 179 -> -179 is a 2 deg edge. A ring that
//   does not close after unwrapping goes round a pole and is refused. After normalisation the
//   outer ring's western-most longitude is in [-180, 180); holes are moved by multiples of 360 to
//   the outer ring's longitudes.
// - PolygonContains: the closed region (outer ring and its inside, minus the open insides of the
//   holes: the boundary of a hole belongs to the polygon); longitudes are compared modulo 360.
// - RasterisePolygons is conservative: node (i, j) is 1 exactly when its cell
//   [lon - dlon/2, lon + dlon/2] x [lat - dlat/2, lat + dlat/2] (closed, 1e-9 deg slack for the
//   rounding of node coordinates) touches a polygon's
//   closed region, i.e. the node is inside or an edge meets the cell (a polygon smaller than a
//   cell still marks it). Longitudes are compared modulo 360.
#ifndef HITCHHIKE_SERVER_PLANNING_GEO_POLYGON_H_
#define HITCHHIKE_SERVER_PLANNING_GEO_POLYGON_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh {

struct LonLatPoint {
  double lon_deg = 0;
  double lat_deg = 0;
};

// rings[0] is the outer ring, the others holes; each ring closed (first == last).
struct Polygon {
  std::vector<std::vector<LonLatPoint>> rings;
};

absl::Status NormalizePolygon(const std::string& what, Polygon* polygon);

bool PolygonContains(const Polygon& polygon, double lon_deg, double lat_deg);

// grid.size() bytes, 1 where a cell touches any of the (normalised) polygons.
std::vector<uint8_t> RasterisePolygons(const std::vector<Polygon>& polygons,
                                       const LonLatGrid& grid);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_GEO_POLYGON_H_
