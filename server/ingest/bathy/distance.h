// Distance from every grid node to the nearest obstacle node, on the sphere.
//
// Contract: the result is EXACT for the discrete problem: for each node, the minimum haversine
// great-circle distance (GreatCircleDistanceM, R = 6 371 km) to any node whose mask is non-zero,
// in km (float32). Obstacle nodes get 0; with no obstacle at all every node gets +inf. Distances
// are between node centres (the sub-cell position of a coastline is not modelled). The grid is
// not treated as periodic in longitude, even if it spans 360 deg.
//
// Method: brute force with pruning, not a chamfer/Dijkstra approximation. For points on two
// fixed latitudes the great-circle distance grows with |dlon| (cos d = sin a sin b +
// cos a cos b cos dlon), so within one row only the nearest obstacle column on each side of the
// node can be closest; those are precomputed per row. Rows are visited in order of increasing
// |dlat|, and the search stops once the meridian distance R*|dlat| (a lower bound on any
// distance to that row) exceeds the best found. Cost O(nlon*nlat*rows visited).
#ifndef HITCHHIKE_SERVER_INGEST_BATHY_DISTANCE_H_
#define HITCHHIKE_SERVER_INGEST_BATHY_DISTANCE_H_

#include <cstdint>
#include <vector>

#include "server/planning/geo/lonlat_grid.h"

namespace hh {

// mask.size() must equal grid.size(); otherwise the result is empty.
std::vector<float> DistanceToObstacleKm(const LonLatGrid& grid, const std::vector<uint8_t>& mask);

// The same distance for one point anywhere (not only a node): the minimum haversine distance from
// (lon_deg, lat_deg) to any obstacle node, in km (double); +inf with no obstacle, NaN when
// mask.size() != grid.size(). Rows are visited in order of increasing |dlat| with the same
// meridian bound; every obstacle node of a visited row is tried. Cost O(nlon * rows visited).
double DistanceToObstacleKm(const LonLatGrid& grid, const std::vector<uint8_t>& mask,
                            double lon_deg, double lat_deg);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_INGEST_BATHY_DISTANCE_H_
