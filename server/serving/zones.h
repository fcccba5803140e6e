// Forbidden zones (hitchhike.v1.Zone): their GeoJSON geometry as polygons, and the checks the API
// applies to them.
//
// Contract:
// - ParseZoneGeometry reads an RFC 7946 Polygon or MultiPolygon geometry object (other types,
//   missing or non-array coordinates, non-numeric or fewer than two numbers per position are
//   INVALID_ARGUMENT naming the polygon, ring and position), then checks and normalises every
//   ring with NormalizePolygon (planning/geo/polygon.h: closed, >= 4 positions, no
//   self-intersection, latitude in [-90, 90], the antimeridian rule). A third number in a
//   position (altitude) is ignored. At most kMaxZonePositions positions in all, and
//   kMaxZonePolygons polygons.
#ifndef HITCHHIKE_SERVER_SERVING_ZONES_H_
#define HITCHHIKE_SERVER_SERVING_ZONES_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "google/protobuf/struct.pb.h"
#include "server/planning/geo/polygon.h"

namespace hh::serving {

inline constexpr int kMaxZonePositions = 10000;
inline constexpr int kMaxZonePolygons = 100;
inline constexpr int kMaxMissionZones = 100;

// `what` names the zone in messages ("zone operators/acme/zones/z1").
absl::StatusOr<std::vector<Polygon>> ParseZoneGeometry(const std::string& what,
                                                       const google::protobuf::Struct& geometry);

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_ZONES_H_
