// Regional stranding-risk maps at the API: floating answers from a mission's map (RiskFromMap,
// for GetStrandingRisk) and PlanningService.ExportRiskMap (CF NetCDF, or GeoJSON contours of one
// start and horizon).
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "server/ingest/netcdf/netcdf_risk_map.h"
#include "server/planning/common/time_util.h"
#include "server/serving/api.h"
#include "server/serving/api_internal.h"
#include "server/serving/contours.h"
#include "server/serving/names.h"
#include "server/sim/stats.h"
#include "server/sim/stranding.h"

namespace hh::serving {

namespace v1 = hitchhike::v1;
using api_internal::Finite;

absl::StatusOr<v1::StrandingRisk> Api::RiskFromMap(const Start& start, const MissionValue& mv,
                                                   double hours) {
  if (!mv.risk_map) {
    return absl::NotFoundError(absl::StrFormat(
        "mission %s has no regional risk map yet (maps are computed after each solve; "
        "--risk-map-members)",
        mv.mission));
  }
  const RiskMap& map = *mv.risk_map;
  const FlowField& flow = *mv.flow;
  v1::StrandingRisk out;
  out.set_source("regional-map");
  out.set_policy("floating");
  out.set_horizon_hours(hours);
  out.set_members(map.members);
  out.set_error_model(map.error_model);
  out.set_error_rmse_mps(map.error_rmse_mps);
  if (auto near = sim::FindNearestObstacle(flow, start.lon_deg, start.lat_deg)) {
    out.set_nearest_obstacle_km(near->distance_m / 1000);
    out.set_nearest_obstacle_bearing_deg(near->bearing_deg);
  }
  if (flow.IsLandAt(start.lon_deg, start.lat_deg)) {
    out.set_already_stranded(true);
    out.set_forecast_time_to_strand_s(0);
    out.set_probability(1);
    if (auto ci = sim::WilsonInterval(map.members, map.members); ci.ok()) {
      out.set_probability_low(ci->lo);
      out.set_probability_high(ci->hi);
    }
    out.set_stranded_members(map.members);
    out.set_time_to_strand_p10_s(0);
    out.set_time_to_strand_p50_s(0);
    out.set_time_to_strand_p90_s(0);
    return out;
  }
  auto a = LookupRisk(map, start.lon_deg, start.lat_deg, start.t_unix_s, hours * 3600);
  if (!a.ok()) return a.status();
  auto forecast_tts = sim::ForecastTimeToStrand(
      flow, sim::ThrustPolicy(), start.lon_deg, start.lat_deg, start.t_unix_s,
      sim::StrandingOptions{.members = 1, .horizon_s = hours * 3600, .dt_s = map.dt_s});
  if (!forecast_tts.ok()) return forecast_tts.status();
  if (*forecast_tts) out.set_forecast_time_to_strand_s(**forecast_tts);
  out.set_probability(a->probability);
  // The interval of the map's own count: the interpolated probability as a fraction of members.
  const int k = static_cast<int>(std::lround(a->probability * map.members));
  const auto ci = sim::WilsonInterval(k, map.members);
  if (ci.ok()) {
    out.set_probability_low(ci->lo);
    out.set_probability_high(ci->hi);
  }
  out.set_stranded_members(k);
  out.set_left_domain_members(static_cast<int>(std::lround(a->left_domain_fraction * map.members)));
  const double horizon_s = hours * 3600;
  auto quantile = [horizon_s](double q, void (v1::StrandingRisk::*set)(double),
                              v1::StrandingRisk* r) {
    if (std::isfinite(q) && q <= horizon_s) (r->*set)(q);
  };
  quantile(a->time_to_strand_p10_s, &v1::StrandingRisk::set_time_to_strand_p10_s, &out);
  quantile(a->time_to_strand_p50_s, &v1::StrandingRisk::set_time_to_strand_p50_s, &out);
  quantile(a->time_to_strand_p90_s, &v1::StrandingRisk::set_time_to_strand_p90_s, &out);
  out.mutable_risk_map_cell()->set_lon_deg(a->cell_lon_deg);
  out.mutable_risk_map_cell()->set_lat_deg(a->cell_lat_deg);
  *out.mutable_risk_map_start() = FromUnixSeconds(a->start_unix_s);
  return out;
}

namespace {

void FillInfo(const RiskMap& m, v1::RiskMapInfo* info) {
  for (double h : m.horizons_s) info->add_horizon_hours(h / 3600);
  for (double t : m.starts_unix_s) *info->add_starts() = FromUnixSeconds(t);
  info->set_spacing_deg(m.grid.dlon_deg);
  info->set_members(m.members);
  info->set_error_model(m.error_model);
  info->set_forecast_id(m.forecast_id);
  *info->mutable_forecast_end() = FromUnixSeconds(m.forecast_end_unix_s);
  info->mutable_south_west()->set_lon_deg(m.grid.lon0_deg);
  info->mutable_south_west()->set_lat_deg(m.grid.lat0_deg);
  info->mutable_north_east()->set_lon_deg(m.grid.lon_max_deg());
  info->mutable_north_east()->set_lat_deg(m.grid.lat_max_deg());
}

// Contours of one start's probabilities at `levels`: a Feature per level with properties
// {"probability", "horizon_hours", "start_time"}.
absl::StatusOr<std::string> RiskContoursGeoJson(const RiskMap& m, int s, int h,
                                                const std::vector<double>& levels) {
  using google::protobuf::ListValue;
  using google::protobuf::Struct;
  const size_t n = m.grid.size();
  std::vector<double> p(n, std::numeric_limits<double>::quiet_NaN());
  for (size_t q = 0; q < n; ++q) {
    if (!m.obstacle[q]) p[q] = m.probability[m.ProbabilityIndex(s, h, q)];
  }
  Struct fc;
  (*fc.mutable_fields())["type"].set_string_value("FeatureCollection");
  ListValue* features = (*fc.mutable_fields())["features"].mutable_list_value();
  for (double level : levels) {
    Struct feature;
    (*feature.mutable_fields())["type"].set_string_value("Feature");
    Struct* props = (*feature.mutable_fields())["properties"].mutable_struct_value();
    (*props->mutable_fields())["probability"].set_number_value(level);
    (*props->mutable_fields())["horizon_hours"].set_number_value(m.horizons_s[h] / 3600);
    (*props->mutable_fields())["start_time"].set_string_value(FormatRfc3339(m.starts_unix_s[s]));
    Struct* geom = (*feature.mutable_fields())["geometry"].mutable_struct_value();
    (*geom->mutable_fields())["type"].set_string_value("MultiLineString");
    AddContourSegments(m.grid, p, level,
                       (*geom->mutable_fields())["coordinates"].mutable_list_value());
    *features->add_values()->mutable_struct_value() = std::move(feature);
  }
  std::string out;
  auto st = google::protobuf::util::MessageToJsonString(fc, &out);
  if (!st.ok()) return absl::InternalError(std::string(st.message()));
  return out;
}

}  // namespace

absl::Status Api::ExportRiskMap(const Caller& c, const v1::ExportRiskMapRequest& r,
                                v1::ExportRiskMapResponse* out) {
  auto snap = backend_->snapshot();
  auto mv = ValueOf(c, *snap, r.mission());
  if (!mv.ok()) return mv.status();
  if (!(*mv)->risk_map) {
    return absl::NotFoundError(absl::StrFormat(
        "mission %s has no regional risk map yet: one is computed after each solve when the "
        "server runs with --risk-map-members > 0",
        r.mission()));
  }
  const RiskMap& m = *(*mv)->risk_map;
  if (r.format() == v1::ExportRiskMapRequest::GEOJSON) {
    const double hours = r.horizon_hours() == 0 ? 72 : r.horizon_hours();
    int h = -1;
    for (size_t k = 0; k < m.horizons_s.size(); ++k) {
      if (std::abs(m.horizons_s[k] / 3600 - hours) < 1e-6) h = static_cast<int>(k);
    }
    if (h < 0) {
      std::string have;
      for (double x : m.horizons_s) absl::StrAppend(&have, have.empty() ? "" : ", ", x / 3600);
      return absl::InvalidArgumentError(
          absl::StrFormat("horizon_hours %g is not one of the map's horizons (%s h)", hours, have));
    }
    const double t = r.has_time() ? ToUnixSeconds(r.time()) : m.starts_unix_s.front();
    if (!Finite(t)) return absl::InvalidArgumentError("time is not a valid timestamp");
    int s = 0;
    for (size_t k = 1; k < m.starts_unix_s.size(); ++k) {
      if (std::abs(m.starts_unix_s[k] - t) < std::abs(m.starts_unix_s[s] - t)) {
        s = static_cast<int>(k);
      }
    }
    std::vector<double> levels = {0.01, 0.05, 0.2, 0.5};
    if (r.levels_size() > 0) {
      levels.clear();
      for (int k = 0; k < r.levels_size(); ++k) levels.push_back(r.levels(k));
    }
    if (levels.size() > 32) return absl::InvalidArgumentError("at most 32 levels");
    for (double l : levels) {
      if (!(l > 0 && l < 1)) {
        return absl::InvalidArgumentError(
            absl::StrFormat("levels must lie strictly between 0 and 1, got %g", l));
      }
    }
    auto json = RiskContoursGeoJson(m, s, h, levels);
    if (!json.ok()) return json.status();
    out->set_content_type("application/geo+json");
    out->set_data(*std::move(json));
  } else if (r.format() == v1::ExportRiskMapRequest::NETCDF ||
             r.format() == v1::ExportRiskMapRequest::FORMAT_UNSPECIFIED) {
    auto bytes = api_internal::ExportViaFile(
        backend_->options().data_dir, "risk.nc", [&](const std::string& path) {
          return WriteRiskMapNetcdf(m, path, backend_->Now(), {{"mission", r.mission()}});
        });
    if (!bytes.ok()) return bytes.status();
    out->set_data(*std::move(bytes));
    out->set_content_type("application/x-netcdf");
  } else {
    return absl::InvalidArgumentError("format must be NETCDF or GEOJSON");
  }
  FillInfo(m, out->mutable_map());
  *out->mutable_provenance() = MakeProvenance(**mv, *snap, backend_->Now());
  return absl::OkStatus();
}

}  // namespace hh::serving
