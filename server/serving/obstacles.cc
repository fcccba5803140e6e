#include "server/serving/obstacles.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "server/ingest/bathy/data_dir_obstacles.h"
#include "server/ingest/bathy/distance.h"
#include "server/planning/geo/polygon.h"
#include "server/serving/zones.h"

namespace hh::serving {

namespace {

std::string ZoneId(const std::string& name) { return name.substr(name.rfind('/') + 1); }

}  // namespace

std::string MissionObstacles::Key() const {
  std::string key =
      absl::StrFormat("depth=%.17g;margin=%.17g", min_depth_m < 0 ? -1.0 : min_depth_m, margin_km);
  for (const ZoneRef& z : zones) {
    if (z.zone) absl::StrAppend(&key, ";", z.name, "@", z.zone->version());
  }
  return key;
}

std::string MissionObstacles::Describe() const {
  std::string s = "land";
  if (min_depth_m > 0) {
    absl::StrAppend(&s, absl::StrFormat(" + depth < %g m (%s)", min_depth_m, depth_source));
  } else if (min_depth_m == 0) {
    absl::StrAppend(&s, " (bathymetry land included; ", depth_source, ")");
  } else {
    absl::StrAppend(&s, " only (", depth_source, ")");
  }
  std::vector<std::string> applied, deleted;
  for (const ZoneRef& z : zones) {
    if (z.zone) {
      applied.push_back(absl::StrCat(ZoneId(z.name), " v", z.zone->version()));
    } else {
      deleted.push_back(ZoneId(z.name));
    }
  }
  if (!applied.empty()) {
    absl::StrAppend(&s, applied.size() == 1 ? " + zone " : " + zones ",
                    absl::StrJoin(applied, ", "));
  }
  if (margin_km > 0) absl::StrAppend(&s, absl::StrFormat(" + %g km margin", margin_km));
  if (!deleted.empty()) {
    absl::StrAppend(&s, " (deleted, not applied: ", absl::StrJoin(deleted, ", "), ")");
  }
  return s;
}

absl::Status CheckObstacleSettings(std::optional<double> min_depth_m, double safety_margin_km) {
  if (min_depth_m &&
      (!std::isfinite(*min_depth_m) || *min_depth_m < 0 || *min_depth_m > kMaxMinDepthM)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "min_depth_m must be in [0, %g] m (0 = land only), got %g", kMaxMinDepthM, *min_depth_m));
  }
  if (!std::isfinite(safety_margin_km) || safety_margin_km < 0 ||
      safety_margin_km > kMaxSafetyMarginKm) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "safety_margin_km must be in [0, %g] km, got %g", kMaxSafetyMarginKm, safety_margin_km));
  }
  return absl::OkStatus();
}

absl::StatusOr<MissionObstacles> ResolveObstacles(const hitchhike::v1::Mission& m,
                                                  std::optional<double> imported,
                                                  double server_min_depth_m,
                                                  const NamedMap<hitchhike::v1::Zone>& zones) {
  MissionObstacles o;
  o.margin_km = m.safety_margin_km();
  for (const std::string& z : m.zones()) o.zones.push_back({z, zones.Get(z)});
  double depth = server_min_depth_m;
  o.depth_source = "server default";
  if (m.has_min_depth_m()) {
    depth = m.min_depth_m();
    o.depth_source = "mission";
  }
  if (depth < 0) {
    if (imported) {
      depth = *imported;
      o.depth_source = "imported bathymetry setting";
    } else {
      o.depth_source = "no bathymetry imported";
    }
  } else if (!imported) {
    if (depth > 0) {
      return absl::FailedPreconditionError(absl::StrFormat(
          "a depth threshold of %g m (%s) needs a bathymetry: run `hitchhike bathymetry import` "
          "on the server's data directory first, or set min_depth_m 0 (land only)",
          depth, o.depth_source));
    }
    depth = -1;  // 0 without a bathymetry: the forecast's land only
    o.depth_source = absl::StrCat(o.depth_source, ", no bathymetry imported");
  }
  o.min_depth_m = depth;
  return o;
}

absl::Status ApplyObstacles(const std::string& data_dir, const MissionObstacles& o,
                            FlowField* flow) {
  if (o.min_depth_m >= 0) {
    if (absl::Status s = ApplyDataDirObstacles(data_dir, o.min_depth_m, flow); !s.ok()) return s;
  }
  std::vector<Polygon> polygons;
  for (const MissionObstacles::ZoneRef& z : o.zones) {
    if (!z.zone) continue;
    auto p = ParseZoneGeometry("zone " + z.name, z.zone->geometry());
    if (!p.ok()) return p.status();
    polygons.insert(polygons.end(), p->begin(), p->end());
  }
  if (!polygons.empty()) {
    if (absl::Status s = flow->AddObstacles(RasterisePolygons(polygons, flow->grid())); !s.ok()) {
      return s;
    }
  }
  if (o.margin_km > 0) {
    const std::vector<float> d_km = DistanceToObstacleKm(flow->grid(), flow->land_mask());
    std::vector<uint8_t> near(d_km.size(), 0);
    for (size_t n = 0; n < d_km.size(); ++n) near[n] = d_km[n] <= o.margin_km ? 1 : 0;
    if (absl::Status s = flow->AddObstacles(near); !s.ok()) return s;
  }
  return absl::OkStatus();
}

}  // namespace hh::serving
