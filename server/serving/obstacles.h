// MissionObstacles: what a mission's plans avoid besides the forecast's land, resolved from the
// mission's settings (Mission.min_depth_m, safety_margin_km) and the server's default, and
// applied to a forecast's flow before it is solved on or tracked on.
//
// Contract:
// - ResolveObstacles: a mission's min_depth_m wins over the server's default
//   (hitchhiked --obstacles-min-depth-m; < 0 = the imported bathymetry's setting, or land only
//   when no bathymetry is imported). A depth > 0 without an imported bathymetry is
//   FAILED_PRECONDITION; 0 is land only (the bathymetry's land too, when one is imported).
// - Zones: every zone the mission lists, at its current version, from the fleet's zones; one that
//   no longer exists is skipped (and named as deleted in Describe()).
// - ApplyObstacles adds, in order, the depth obstacles (bathy/data_dir_obstacles.h), the zones
//   rasterised conservatively onto the flow's grid (planning/geo/polygon.h: a node whose cell
//   touches a zone; RegridFlow keeps that true on any finer planning grid) and then the margin:
//   every node whose exact great-circle distance to an obstacle node (land included;
//   bathy/distance.h) is at most margin_km. It never removes an obstacle.
// - Key() is equal for two resolutions exactly when ApplyObstacles makes the same mask on any
//   flow; Describe() says the same in words for answers ("land + depth < 150 m (...) + 5 km
//   margin").
// - CheckObstacleSettings: INVALID_ARGUMENT for a negative, non-finite or absurd depth
//   (> 11 000 m) or margin (> 500 km).
#ifndef HITCHHIKE_SERVER_SERVING_OBSTACLES_H_
#define HITCHHIKE_SERVER_SERVING_OBSTACLES_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "hitchhike/v1/mission.pb.h"
#include "hitchhike/v1/zone.pb.h"
#include "server/planning/flow/flow_field.h"
#include "server/serving/immutable_maps.h"

namespace hh::serving {

inline constexpr double kMaxMinDepthM = 11000;
inline constexpr double kMaxSafetyMarginKm = 500;

struct MissionObstacles {
  // < 0: no depth obstacles (land only); >= 0: water shallower than this is an obstacle.
  double min_depth_m = -1;
  // Where min_depth_m came from: "mission", "server default", "imported bathymetry setting",
  // "no bathymetry imported".
  std::string depth_source;
  double margin_km = 0;
  struct ZoneRef {
    std::string name;
    std::shared_ptr<const hitchhike::v1::Zone> zone;  // null: deleted
  };
  std::vector<ZoneRef> zones;

  std::string Key() const;
  std::string Describe() const;
};

absl::Status CheckObstacleSettings(std::optional<double> min_depth_m, double safety_margin_km);

// `imported_min_depth_m`: ImportedMinDepthM(data_dir) (bathy/data_dir_obstacles.h).
absl::StatusOr<MissionObstacles> ResolveObstacles(const hitchhike::v1::Mission& m,
                                                  std::optional<double> imported_min_depth_m,
                                                  double server_min_depth_m,
                                                  const NamedMap<hitchhike::v1::Zone>& zones);

absl::Status ApplyObstacles(const std::string& data_dir, const MissionObstacles& o,
                            FlowField* flow);

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_OBSTACLES_H_
