// Api: the transport-neutral implementation of every RPC of hitchhike.v1, on top of Backend.
// The gRPC services (grpc_services.h) and the REST router (server/transport/rest/) both call it, so
// the two transports have the same semantics by construction. The methods are defined in api.cc
// and one api_*.cc per RPC family (api_internal.h lists them).
//
// Contract:
// - Every method takes the authenticated Caller and checks tenancy: a resource of another
//   operator gives PERMISSION_DENIED with the same message whether it exists or not. Only
//   admins import forecasts.
// - Bad input gives INVALID_ARGUMENT (malformed names, ids, numbers, missing fields),
//   OUT_OF_RANGE (positions outside the grid, times outside the value function), NOT_FOUND
//   (unknown resources of the caller's own operator), FAILED_PRECONDITION (no value function
//   yet). Every planning answer carries Provenance.
// - Position fixes need a time after the unix epoch and at most ApiLimits::max_fix_future_s
//   ahead of the backend's clock (INVALID_ARGUMENT; per fix for SBD reports, counted in
//   fixes_refused); request times default (to now, or a vessel's fix time) only when absent,
//   never because they equal 1970-01-01T00:00:00Z. ReportPosition and RetractFix answer with the
//   vessel as GetVessel shows it (plan included).
// - Reads (planning answers, missions, vessels, forecasts) read one ServingSnapshot from start
//   to end and take no lock (a swap mid-request is invisible); a write answers from the
//   snapshot its change published.
// - Find(full_method) returns a method by its full gRPC name ("/hitchhike.v1.X/Y"), called with
//   type-erased messages, for transports that work on descriptors.
#ifndef HITCHHIKE_SERVER_SERVING_API_H_
#define HITCHHIKE_SERVER_SERVING_API_H_

#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "absl/status/status.h"
#include "google/protobuf/message.h"
#include "hitchhike/v1/forecast.pb.h"
#include "hitchhike/v1/map.pb.h"
#include "hitchhike/v1/mission.pb.h"
#include "hitchhike/v1/operations.pb.h"
#include "hitchhike/v1/planning.pb.h"
#include "hitchhike/v1/session.pb.h"
#include "hitchhike/v1/vessel.pb.h"
#include "hitchhike/v1/zone.pb.h"
#include "server/serving/backend.h"
#include "server/serving/risk_cache.h"

namespace hh::serving {

struct Caller {
  std::string key_id;
  std::string operator_id;
  bool admin = false;
  // Server-side deadline (unix s; 0 = none): long loops give up with DEADLINE_EXCEEDED.
  double deadline_unix_s = 0;
};

struct ApiLimits {
  // Newest forecast older than this: answers are flagged stale.
  double stale_after_s = 36 * 3600.0;
  int max_page_size = 1000;
  int max_window_samples = 2000;
  // Server-side deadline of every request.
  double request_deadline_s = 10;
  int max_schedule_steps = 119;  // what one SBD MT message holds (wire::kMaxScheduleSteps)
  int64_t max_import_bytes = 512ll << 20;
  // Position fixes more than this far ahead of the server's clock are refused.
  double max_fix_future_s = 600;
  // Stranding risk: the largest ensemble, and the error model's RMSE (not yet calibrated on the
  // catalogue's forecast-against-analysis history).
  int max_risk_members = 256;
  double risk_error_rmse_mps = 0.2;
  // Most vessels in one BatchGetStrandingRisk.
  int max_risk_batch = 100;
  // Stranding-risk answers kept for repeated polls (RiskCache; 0: none).
  int risk_cache_entries = 4096;
  // MapService: most polygons in a land outline, most points in a strided current field.
  int max_land_polygons = 20000;
  int max_current_points = 20000;
};

class Api {
 public:
  Api(Backend* backend, ApiLimits limits);

  using Method = std::function<absl::Status(const Caller&, const google::protobuf::Message&,
                                            google::protobuf::Message*)>;
  // nullptr when unknown. Names look like "/hitchhike.v1.PlanningService/ComputeHeading".
  const Method* Find(const std::string& full_method) const;
  // Every full method name Find() knows.
  std::vector<std::string> MethodNames() const;

  absl::Status ListForecasts(const Caller& c, const hitchhike::v1::ListForecastsRequest& r,
                             hitchhike::v1::ListForecastsResponse* out);
  absl::Status GetForecast(const Caller& c, const hitchhike::v1::GetForecastRequest& r,
                           hitchhike::v1::Forecast* out);
  absl::Status ImportForecast(const Caller& c, const hitchhike::v1::ImportForecastRequest& r,
                              hitchhike::v1::Operation* out);

  absl::Status CreateMission(const Caller& c, const hitchhike::v1::CreateMissionRequest& r,
                             hitchhike::v1::Mission* out);
  absl::Status GetMission(const Caller& c, const hitchhike::v1::GetMissionRequest& r,
                          hitchhike::v1::Mission* out);
  absl::Status ListMissions(const Caller& c, const hitchhike::v1::ListMissionsRequest& r,
                            hitchhike::v1::ListMissionsResponse* out);
  absl::Status DeleteMission(const Caller& c, const hitchhike::v1::DeleteMissionRequest& r,
                             google::protobuf::Message* out);

  absl::Status RegisterVessel(const Caller& c, const hitchhike::v1::RegisterVesselRequest& r,
                              hitchhike::v1::Vessel* out);
  absl::Status ReportPosition(const Caller& c, const hitchhike::v1::ReportPositionRequest& r,
                              hitchhike::v1::ReportPositionResponse* out);
  absl::Status GetVessel(const Caller& c, const hitchhike::v1::GetVesselRequest& r,
                         hitchhike::v1::Vessel* out);
  absl::Status ListVessels(const Caller& c, const hitchhike::v1::ListVesselsRequest& r,
                           hitchhike::v1::ListVesselsResponse* out);
  absl::Status DeleteVessel(const Caller& c, const hitchhike::v1::DeleteVesselRequest& r,
                            google::protobuf::Message* out);
  // Removes one kept fix of a vessel (NOT_FOUND when it keeps none at that exact time).
  absl::Status RetractFix(const Caller& c, const hitchhike::v1::RetractFixRequest& r,
                          hitchhike::v1::Vessel* out);

  // Forbidden zones (api_zones.cc).
  absl::Status CreateZone(const Caller& c, const hitchhike::v1::CreateZoneRequest& r,
                          hitchhike::v1::Zone* out);
  absl::Status GetZone(const Caller& c, const hitchhike::v1::GetZoneRequest& r,
                       hitchhike::v1::Zone* out);
  absl::Status ListZones(const Caller& c, const hitchhike::v1::ListZonesRequest& r,
                         hitchhike::v1::ListZonesResponse* out);
  // FAILED_PRECONDITION when the new geometry covers the target of a mission listing the zone;
  // ABORTED when zone.version is set and stale.
  absl::Status UpdateZone(const Caller& c, const hitchhike::v1::UpdateZoneRequest& r,
                          hitchhike::v1::Zone* out);
  absl::Status DeleteZone(const Caller& c, const hitchhike::v1::DeleteZoneRequest& r,
                          google::protobuf::Message* out);

  absl::Status ComputeHeading(const Caller& c, const hitchhike::v1::ComputeHeadingRequest& r,
                              hitchhike::v1::HeadingAnswer* out);
  absl::Status GetTimeToReach(const Caller& c, const hitchhike::v1::TimeToReachRequest& r,
                              hitchhike::v1::TimeToReachResponse* out);
  absl::Status ExportValue(const Caller& c, const hitchhike::v1::ExportValueRequest& r,
                           hitchhike::v1::ExportValueResponse* out);
  // The mission's regional stranding-risk map (api_risk_map.cc).
  absl::Status ExportRiskMap(const Caller& c, const hitchhike::v1::ExportRiskMapRequest& r,
                             hitchhike::v1::ExportRiskMapResponse* out);
  absl::Status GetHeadingSchedule(const Caller& c, const hitchhike::v1::HeadingScheduleRequest& r,
                                  hitchhike::v1::HeadingSchedule* out);
  // Stranding risk of a vessel or of a mission's position (api_risk.cc).
  absl::Status GetStrandingRisk(const Caller& c, const hitchhike::v1::StrandingRiskRequest& r,
                                hitchhike::v1::StrandingRisk* out);
  // The same for many vessels of one operator; one vessel's failure is its entry's error.
  absl::Status BatchGetStrandingRisk(const Caller& c,
                                     const hitchhike::v1::BatchStrandingRiskRequest& r,
                                     hitchhike::v1::BatchStrandingRiskResponse* out);
  // A what-if operation on a mission the caller owns (whatif.h; per-operator and queue limits
  // give RESOURCE_EXHAUSTED).
  absl::Status CreateWhatIf(const Caller& c, const hitchhike::v1::CreateWhatIfRequest& r,
                            hitchhike::v1::Operation* out);

  // Map layers of a mission (api_map.cc): its obstacle outline as GeoJSON, and its forecast
  // currents block-averaged on the server (map_layers.h). Limits: ApiLimits::max_land_polygons
  // and max_current_points (INVALID_ARGUMENT beyond); times outside the forecast: OUT_OF_RANGE.
  absl::Status GetLandOutline(const Caller& c, const hitchhike::v1::LandOutlineRequest& r,
                              hitchhike::v1::LandOutline* out);
  absl::Status GetCurrentField(const Caller& c, const hitchhike::v1::CurrentFieldRequest& r,
                               hitchhike::v1::CurrentField* out);

  // The caller's operator and key id, the server's clock and staleness rule (api_map.cc).
  absl::Status GetCaller(const Caller& c, const hitchhike::v1::GetCallerRequest& r,
                         hitchhike::v1::CallerInfo* out);

  absl::Status GetOperation(const Caller& c, const hitchhike::v1::GetOperationRequest& r,
                            hitchhike::v1::Operation* out);
  absl::Status ListOperations(const Caller& c, const hitchhike::v1::ListOperationsRequest& r,
                              hitchhike::v1::ListOperationsResponse* out);
  absl::Status CancelOperation(const Caller& c, const hitchhike::v1::CancelOperationRequest& r,
                               hitchhike::v1::Operation* out);

 private:
  // The published value function of a mission the caller owns.
  absl::StatusOr<std::shared_ptr<const MissionValue>> ValueOf(const Caller& c,
                                                              const ServingSnapshot& snap,
                                                              const std::string& mission) const;
  absl::Status CheckOwner(const Caller& c, const std::string& field, const std::string& name,
                          const std::string& collection) const;
  // The mission's value_provenance as planning answers give it (stale flag included).
  void FillProvenance(const ServingSnapshot& snap, hitchhike::v1::Mission* m) const;
  // GetVessel and ComputeHeading on a snapshot the request already loaded.
  absl::Status GetVesselIn(const Caller& c, const ServingSnapshot& snap,
                           const hitchhike::v1::GetVesselRequest& r,
                           hitchhike::v1::Vessel* out) const;
  absl::Status ComputeHeadingIn(const Caller& c, const ServingSnapshot& snap,
                                const hitchhike::v1::ComputeHeadingRequest& r,
                                hitchhike::v1::HeadingAnswer* out) const;
  hitchhike::v1::Provenance MakeProvenance(const MissionValue& mv, const ServingSnapshot& snap,
                                           double now_s) const;
  absl::Status Answer(const MissionValue& mv, const ServingSnapshot& snap, double lon_deg,
                      double lat_deg, double t_unix_s, hitchhike::v1::HeadingAnswer* out) const;
  // (mission, lon, lat, t) of a vessel-or-position request.
  struct Start {
    std::string mission;
    std::string vessel;
    double lon_deg = 0, lat_deg = 0, t_unix_s = 0;
  };
  // `time` is null when the request has none (then: the fix time, or now).
  absl::StatusOr<Start> ResolveStart(const Caller& c, const ServingSnapshot& snap,
                                     const std::string& vessel, const std::string& mission,
                                     const hitchhike::v1::LonLat* position, bool has_position,
                                     const google::protobuf::Timestamp* time) const;
  // ValueOf(start.mission) for answers that integrate a track on its forecast: also
  // FAILED_PRECONDITION when that forecast is no longer stored, and the value function's
  // CheckQuery of the start.
  absl::StatusOr<std::shared_ptr<const MissionValue>> TrackableValueOf(const Caller& c,
                                                                       const ServingSnapshot& snap,
                                                                       const Start& start) const;
  // The stranding risk from `start` on mv's forecast (api_risk.cc), from the cache when the same
  // inputs were answered before; without provenance.
  absl::StatusOr<hitchhike::v1::StrandingRisk> RiskFrom(const Caller& c, const Start& start,
                                                        const MissionValue& mv, bool floating,
                                                        double hours, int members);
  // A floating answer from mv's regional risk map (api_risk_map.cc); NOT_FOUND, saying why, when
  // the map is missing or does not cover the start, its time or the horizon.
  absl::StatusOr<hitchhike::v1::StrandingRisk> RiskFromMap(const Start& start,
                                                           const MissionValue& mv, double hours);
  // INVALID_ARGUMENT for a fix time at or before the unix epoch or more than
  // limits_.max_fix_future_s ahead of now.
  absl::Status CheckFixTime(const std::string& what, double t_unix_s) const;

  // The zones a new mission lists: the caller's own (PERMISSION_DENIED), existing (NOT_FOUND),
  // distinct, at most kMaxMissionZones, none containing the target (INVALID_ARGUMENT).
  absl::Status CheckMissionZones(const Caller& c, const ServingSnapshot& snap,
                                 const google::protobuf::RepeatedPtrField<std::string>& zones,
                                 const hitchhike::v1::LonLat& target) const;

  // DEADLINE_EXCEEDED once the caller's deadline has passed.
  absl::Status CheckDeadline(const Caller& c) const;

  Backend* backend_;
  ApiLimits limits_;
  std::unique_ptr<RiskCache> risk_cache_;
  std::unordered_map<std::string, Method> methods_;
};

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_API_H_
