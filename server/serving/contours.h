// Marching-squares contours of a gridded scalar field as GeoJSON MultiLineString coordinates,
// shared by the TTR isochrones (isochrones.h) and the risk-map contours (ExportRiskMap).
//
// Contract: AddContourSegments appends to `lines` one two-point LineString per cell edge
// crossing of `level` (unjoined segments), [lon, lat] in degrees with lon wrapped to
// [-180, 180]; a segment that crosses the antimeridian is split there into two. Cells with a NaN
// corner are skipped; a saddle is resolved by the mean of the four corners. `field` holds one
// value per node of `g` (row-major, LonLatGrid::index).
#ifndef HITCHHIKE_SERVER_SERVING_CONTOURS_H_
#define HITCHHIKE_SERVER_SERVING_CONTOURS_H_

#include <vector>

#include "google/protobuf/struct.pb.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh::serving {

void AddContourSegments(const LonLatGrid& g, const std::vector<double>& field, double level,
                        google::protobuf::ListValue* lines);

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_CONTOURS_H_
