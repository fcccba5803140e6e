// Isochrones of a reachability value function as RFC 7946 GeoJSON.
//
// Contract: the time-to-reach map at start time t (TTR = T + J(x, t) - t on reachable water
// nodes, J interpolated linearly between slices) is contoured by marching squares at
// interval, 2*interval, ... up to the largest TTR. Each level is one Feature with properties
// {"ttr_s", "ttr_hours"} and a MultiLineString of unjoined cell segments, [lon, lat] in
// degrees with lon in [-180, 180]; a segment that crosses the antimeridian is split there into
// two (one ending at +180, one starting at -180). Cells touching an obstacle or an unreachable
// node are skipped. Output JSON comes from google.protobuf.Struct via the JSON mapping.
#ifndef HITCHHIKE_SERVER_SERVING_ISOCHRONES_H_
#define HITCHHIKE_SERVER_SERVING_ISOCHRONES_H_

#include <functional>
#include <string>

#include "absl/status/statusor.h"
#include "server/planning/hj/value_function.h"

namespace hh::serving {

// `expired` (optional) is polled once per level; true gives DEADLINE_EXCEEDED.
absl::StatusOr<std::string> IsochronesGeoJson(const ValueFunction& vf, double t_unix_s,
                                              double interval_s,
                                              const std::function<bool()>& expired = nullptr);

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_ISOCHRONES_H_
