// Api (api.h): SessionService (session.proto): who the caller is; MapService (map.proto): a
// mission's obstacle outline as GeoJSON and its forecast currents downsampled on the server
// (map_layers.h), with the provenance of its value function.
#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "google/protobuf/struct.pb.h"
#include "server/planning/common/time_util.h"
#include "server/serving/api.h"
#include "server/serving/api_internal.h"
#include "server/serving/map_layers.h"
#include "server/serving/names.h"

namespace hh::serving {

namespace v1 = hitchhike::v1;
namespace pb = google::protobuf;

namespace {

constexpr int kDefaultLandPolygons = 4000;
constexpr int kDefaultCurrentPoints = 2500;

// The rectangle as a GeoJSON polygon's coordinates: one closed counter-clockwise ring.
void AddBox(const LonLatRect& r, pb::ListValue* polygons) {
  pb::ListValue* ring =
      polygons->add_values()->mutable_list_value()->add_values()->mutable_list_value();
  const double pts[5][2] = {{r.west_deg, r.south_deg},
                            {r.east_deg, r.south_deg},
                            {r.east_deg, r.north_deg},
                            {r.west_deg, r.north_deg},
                            {r.west_deg, r.south_deg}};
  for (const auto& p : pts) {
    pb::ListValue* xy = ring->add_values()->mutable_list_value();
    // Six decimals (0.1 m) keep the answer small and exact enough for any grid.
    xy->add_values()->set_number_value(std::round(p[0] * 1e6) / 1e6);
    xy->add_values()->set_number_value(std::round(p[1] * 1e6) / 1e6);
  }
}

absl::Status CheckLimit(const char* field, int requested, int def, int max, int* out) {
  if (requested < 0) return absl::InvalidArgumentError(absl::StrFormat("%s must be >= 0", field));
  if (requested > max) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s %d is more than this server's limit %d", field, requested, max));
  }
  *out = requested == 0 ? std::min(def, max) : requested;
  return absl::OkStatus();
}

}  // namespace

absl::Status Api::GetLandOutline(const Caller& c, const v1::LandOutlineRequest& r,
                                 v1::LandOutline* out) {
  int max_polygons = 0;
  if (absl::Status s = CheckLimit("max_polygons", r.max_polygons(), kDefaultLandPolygons,
                                  limits_.max_land_polygons, &max_polygons);
      !s.ok()) {
    return s;
  }
  auto snap = backend_->snapshot();
  auto mv = ValueOf(c, *snap, r.mission());
  if (!mv.ok()) return mv.status();
  if (!(*mv)->flow) {
    return absl::FailedPreconditionError(
        "the forecast of this value function is no longer stored; wait for the next solve");
  }
  const FlowField& flow = *(*mv)->flow;
  auto boxes = FitObstacleBoxes(flow, max_polygons);
  if (!boxes.ok()) return boxes.status();
  pb::Struct* fc = out->mutable_geojson();
  (*fc->mutable_fields())["type"].set_string_value("FeatureCollection");
  pb::Struct* feature = (*fc->mutable_fields())["features"]
                            .mutable_list_value()
                            ->add_values()
                            ->mutable_struct_value();
  (*feature->mutable_fields())["type"].set_string_value("Feature");
  pb::Struct* props = (*feature->mutable_fields())["properties"].mutable_struct_value();
  (*props->mutable_fields())["kind"].set_string_value("obstacles");
  (*props->mutable_fields())["stride"].set_number_value(boxes->stride);
  (*props->mutable_fields())["cells"].set_number_value(boxes->obstacle_nodes);
  pb::Struct* geom = (*feature->mutable_fields())["geometry"].mutable_struct_value();
  (*geom->mutable_fields())["type"].set_string_value("MultiPolygon");
  pb::ListValue* polygons = (*geom->mutable_fields())["coordinates"].mutable_list_value();
  for (const LonLatRect& box : boxes->boxes) AddBox(box, polygons);
  out->set_stride(boxes->stride);
  out->set_polygons(static_cast<int>(boxes->boxes.size()));
  const LonLatGrid& g = flow.grid();
  out->set_grid_deg(g.dlon_deg);
  const double hx = 0.5 * g.dlon_deg, hy = 0.5 * std::abs(g.dlat_deg);
  out->add_bbox_deg(g.lon0_deg - hx);
  out->add_bbox_deg(std::max(-90.0, std::min(g.lat0_deg, g.lat_max_deg()) - hy));
  out->add_bbox_deg(g.lon_max_deg() + hx);
  out->add_bbox_deg(std::min(90.0, std::max(g.lat0_deg, g.lat_max_deg()) + hy));
  *out->mutable_provenance() = MakeProvenance(**mv, *snap, backend_->Now());
  return absl::OkStatus();
}

absl::Status Api::GetCurrentField(const Caller& c, const v1::CurrentFieldRequest& r,
                                  v1::CurrentField* out) {
  int max_points = 0;
  if (absl::Status s = CheckLimit("max_points", r.max_points(), kDefaultCurrentPoints,
                                  limits_.max_current_points, &max_points);
      !s.ok()) {
    return s;
  }
  if (r.stride() < 0) return absl::InvalidArgumentError("stride must be >= 0");
  if (max_points < 1) return absl::InvalidArgumentError("max_points must be >= 1");
  auto snap = backend_->snapshot();
  auto mv = ValueOf(c, *snap, r.mission());
  if (!mv.ok()) return mv.status();
  if (!(*mv)->flow) {
    return absl::FailedPreconditionError(
        "the forecast of this value function is no longer stored; wait for the next solve");
  }
  const FlowField& flow = *(*mv)->flow;
  const ValueFunction& vf = (*mv)->vf;
  // The range a request may ask for: the forecast's times, or for a steady forecast the span it
  // was held over (the value function's).
  const double t0 = flow.steady() ? vf.t_start() : flow.times_unix_s().front();
  const double t1 = flow.steady() ? vf.t_end() : flow.times_unix_s().back();
  const double now = backend_->Now();
  double t = now >= t0 && now <= t1 ? now : t0;
  if (r.has_time()) {
    t = ToUnixSeconds(r.time());
    if (!(t >= t0 - 1e-6 && t <= t1 + 1e-6) && !flow.steady()) {
      return absl::OutOfRangeError(absl::StrFormat("time %s is outside the forecast's %s .. %s",
                                                   FormatRfc3339(t), FormatRfc3339(t0),
                                                   FormatRfc3339(t1)));
    }
  }
  const LonLatGrid& g = flow.grid();
  int stride = r.stride();
  auto points = [&](int s) {
    return static_cast<int64_t>(Blocks(g.nlon, s)) * static_cast<int64_t>(Blocks(g.nlat, s));
  };
  if (stride == 0) {
    stride = 1;
    while (points(stride) > max_points) ++stride;
  } else if (points(stride) > max_points) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "stride %d gives %d points, more than max_points %d (the grid is %d x %d nodes)", stride,
        points(stride), max_points, g.nlon, g.nlat));
  }
  auto field = StridedCurrents(flow, t, stride);
  if (!field.ok()) return field.status();
  *out->mutable_time() = FromUnixSeconds(t);
  *out->mutable_valid_start() = FromUnixSeconds(t0);
  *out->mutable_valid_end() = FromUnixSeconds(t1);
  out->set_stride(field->stride);
  out->mutable_lon_deg()->Add(field->lon_deg.begin(), field->lon_deg.end());
  out->mutable_lat_deg()->Add(field->lat_deg.begin(), field->lat_deg.end());
  // Three decimals (1 mm/s) keep the JSON answer short.
  for (float u : field->u_mps) out->add_u_mps(std::round(u * 1000.0f) / 1000.0f);
  for (float v : field->v_mps) out->add_v_mps(std::round(v * 1000.0f) / 1000.0f);
  for (bool l : field->land) out->add_land(l);
  out->set_max_speed_mps(field->max_speed_mps);
  *out->mutable_provenance() = MakeProvenance(**mv, *snap, now);
  return absl::OkStatus();
}

absl::Status Api::GetCaller(const Caller& c, const v1::GetCallerRequest&, v1::CallerInfo* out) {
  if (!c.operator_id.empty()) out->set_operator_(absl::StrCat("operators/", c.operator_id));
  out->set_key_id(c.key_id);
  out->set_admin(c.admin);
  *out->mutable_server_time() = FromUnixSeconds(backend_->Now());
  out->set_stale_after_s(limits_.stale_after_s);
  return absl::OkStatus();
}

}  // namespace hh::serving
