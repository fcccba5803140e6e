// Cross-tenant requests for every RPC of the API that names a tenant's resource, shared by the
// Api-level test (serving_tenancy_test.cc) and the REST + gRPC end-to-end test
// (server_tenancy_e2e_test.cc). Both iterate over the server's method table and fail for a
// method that has neither a case here nor an entry in TenancyExempt(), so a new RPC cannot skip
// the tenancy tests.
//
// Setting: operators `victim` and `attacker` each own mission m1, vessel v1 (on their m1) and
// zone z1 (TenancyZoneGeometry(), away from m1's target);
// the attacker calls with its own key. Every case is built so that exactly one tenancy check
// stands between it and success (e.g. RegisterVessel into the victim's parent with the
// attacker's own mission, and into the attacker's parent with the victim's mission), so deleting
// that check changes the answer from PERMISSION_DENIED to something else. Run both ways with
// operator ids that are prefixes of each other ("acme", "acme2"), so a name check that forgets
// the trailing "/" of "operators/{op}/" fails too.
#ifndef HITCHHIKE_TESTS_TENANCY_CASES_H_
#define HITCHHIKE_TESTS_TENANCY_CASES_H_

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "google/protobuf/message.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "hitchhike/v1/forecast.pb.h"
#include "hitchhike/v1/map.pb.h"
#include "hitchhike/v1/mission.pb.h"
#include "hitchhike/v1/operations.pb.h"
#include "hitchhike/v1/planning.pb.h"
#include "hitchhike/v1/vessel.pb.h"
#include "hitchhike/v1/zone.pb.h"
#include "server/serving/wire/sbd.h"

namespace hh::test {

struct TenancyNames {
  std::string victim, attacker;  // operator ids
  uint32_t victim_sbd_handle = 0;
  std::string victim_operation;  // a solve operation of the victim's m1 ("operations/...")
  double fix_time_unix_s = 0;    // a valid fix time (within the future margin)
};

struct CrossTenantCase {
  std::string method;  // full gRPC name, "/hitchhike.v1.X/Y"
  std::string what;    // which check it exercises
  std::shared_ptr<google::protobuf::Message> request;
};

// The zone z1 of both operators (and the geometry of the UpdateZone case): a box off m1's target.
inline constexpr char kTenancyZoneJson[] =
    R"({"type":"Polygon","coordinates":[[[-126.5,46.5],[-126.3,46.5],[-126.3,46.7],)"
    R"([-126.5,46.7],[-126.5,46.5]]]})";
inline google::protobuf::Struct TenancyZoneGeometry() {
  google::protobuf::Struct g;
  (void)google::protobuf::util::JsonStringToMessage(kTenancyZoneJson, &g);
  return g;
}

// Methods that name no tenant resource, with the reason.
inline std::map<std::string, std::string> TenancyExempt() {
  return {
      {"/hitchhike.v1.ForecastService/ListForecasts", "forecasts are shared by every operator"},
      {"/hitchhike.v1.ForecastService/GetForecast", "forecasts are shared by every operator"},
      {"/hitchhike.v1.SessionService/GetCaller", "names no resource: the caller's own key"},
      {"/hitchhike.v1.ForecastService/ImportForecast",
       "names no tenant resource; admin-only (tested in serving_api_test)"},
  };
}

inline std::vector<CrossTenantCase> CrossTenantCases(const TenancyNames& n) {
  namespace v1 = ::hitchhike::v1;
  const std::string vp = absl::StrCat("operators/", n.victim);
  const std::string ap = absl::StrCat("operators/", n.attacker);
  const std::string vm = vp + "/missions/m1", am = ap + "/missions/m1";
  const std::string vv = vp + "/vessels/v1";
  std::vector<CrossTenantCase> out;
  auto add = [&](const std::string& service, const std::string& method, const std::string& what,
                 std::shared_ptr<google::protobuf::Message> req) {
    out.push_back({absl::StrCat("/hitchhike.v1.", service, "/", method), what, std::move(req)});
  };
  auto pos = [](v1::LonLat* p) {
    p->set_lon_deg(-125.5);
    p->set_lat_deg(47.5);
  };
  const int64_t t = static_cast<int64_t>(n.fix_time_unix_s);
  google::protobuf::Timestamp ts;
  ts.set_seconds(t);

  // MissionService.
  {
    auto r = std::make_shared<v1::CreateMissionRequest>();
    r->set_parent(vp);
    r->set_mission_id("intruder");
    pos(r->mutable_target());
    r->set_target_radius_m(5000);
    r->set_u_max_mps(0.5);
    r->set_objective(v1::Mission::NAVIGATION);
    add("MissionService", "CreateMission", "parent of the victim", r);
  }
  {
    auto r = std::make_shared<v1::GetMissionRequest>();
    r->set_name(vm);
    add("MissionService", "GetMission", "name of the victim's mission", r);
  }
  {
    auto r = std::make_shared<v1::ListMissionsRequest>();
    r->set_parent(vp);
    add("MissionService", "ListMissions", "parent of the victim", r);
  }
  {
    auto r = std::make_shared<v1::DeleteMissionRequest>();
    r->set_name(vm);
    add("MissionService", "DeleteMission", "name of the victim's mission", r);
  }
  // VesselService.
  {
    auto r = std::make_shared<v1::RegisterVesselRequest>();
    r->set_parent(vp);
    r->set_vessel_id("intruder");
    r->set_mission(am);
    add("VesselService", "RegisterVessel", "parent of the victim, attacker's own mission", r);
  }
  {
    auto r = std::make_shared<v1::RegisterVesselRequest>();
    r->set_parent(ap);
    r->set_vessel_id("intruder");
    r->set_mission(vm);
    add("VesselService", "RegisterVessel", "attacker's own parent, victim's mission", r);
  }
  {
    auto r = std::make_shared<v1::ReportPositionRequest>();
    r->set_name(vv);
    pos(r->mutable_position());
    *r->mutable_time() = ts;
    add("VesselService", "ReportPosition", "name of the victim's vessel", r);
  }
  wire::PositionReportMsg mo;
  mo.sequence = 4242;
  mo.vessel_handle = n.victim_sbd_handle;
  mo.fixes = {{t, -125.5, 47.5, std::nullopt}};
  const std::string sbd = wire::EncodePositionReport(mo).value_or("");
  {
    auto r = std::make_shared<v1::ReportPositionRequest>();
    r->set_parent(vp);
    r->set_sbd_message(sbd);
    add("VesselService", "ReportPosition", "SBD report under the victim's parent", r);
  }
  {
    auto r = std::make_shared<v1::ReportPositionRequest>();
    r->set_parent(ap);
    r->set_sbd_message(sbd);
    add("VesselService", "ReportPosition", "SBD report of the victim's handle, own parent", r);
  }
  {
    auto r = std::make_shared<v1::GetVesselRequest>();
    r->set_name(vv);
    add("VesselService", "GetVessel", "name of the victim's vessel", r);
  }
  {
    auto r = std::make_shared<v1::ListVesselsRequest>();
    r->set_parent(vp);
    add("VesselService", "ListVessels", "parent of the victim", r);
  }
  {
    auto r = std::make_shared<v1::RetractFixRequest>();
    r->set_name(vv);
    *r->mutable_time() = ts;
    add("VesselService", "RetractFix", "name of the victim's vessel", r);
  }
  {
    auto r = std::make_shared<v1::DeleteVesselRequest>();
    r->set_name(vv);
    add("VesselService", "DeleteVessel", "name of the victim's vessel", r);
  }
  // PlanningService.
  {
    auto r = std::make_shared<v1::ComputeHeadingRequest>();
    r->set_mission(vm);
    pos(r->mutable_position());
    add("PlanningService", "ComputeHeading", "the victim's mission", r);
  }
  {
    auto r = std::make_shared<v1::ComputeHeadingRequest>();
    r->set_vessel(vv);
    add("PlanningService", "ComputeHeading", "the victim's vessel", r);
  }
  {
    auto r = std::make_shared<v1::TimeToReachRequest>();
    r->set_mission(vm);
    pos(r->mutable_position());
    add("PlanningService", "GetTimeToReach", "the victim's mission", r);
  }
  {
    auto r = std::make_shared<v1::ExportValueRequest>();
    r->set_mission(vm);
    add("PlanningService", "ExportValue", "the victim's mission", r);
  }
  {
    auto r = std::make_shared<v1::ExportRiskMapRequest>();
    r->set_mission(vm);
    add("PlanningService", "ExportRiskMap", "the victim's mission", r);
  }
  {
    auto r = std::make_shared<v1::HeadingScheduleRequest>();
    r->set_vessel(vv);
    add("PlanningService", "GetHeadingSchedule", "the victim's vessel", r);
  }
  {
    auto r = std::make_shared<v1::HeadingScheduleRequest>();
    r->set_mission(vm);
    pos(r->mutable_position());
    add("PlanningService", "GetHeadingSchedule", "the victim's mission", r);
  }
  {
    auto r = std::make_shared<v1::StrandingRiskRequest>();
    r->set_vessel(vv);
    add("PlanningService", "GetStrandingRisk", "the victim's vessel", r);
  }
  {
    auto r = std::make_shared<v1::StrandingRiskRequest>();
    r->set_mission(vm);
    pos(r->mutable_position());
    add("PlanningService", "GetStrandingRisk", "the victim's mission", r);
  }
  {
    auto r = std::make_shared<v1::BatchStrandingRiskRequest>();
    r->set_parent(vp);
    add("PlanningService", "BatchGetStrandingRisk", "parent of the victim, every vessel", r);
  }
  {
    auto r = std::make_shared<v1::BatchStrandingRiskRequest>();
    r->set_parent(ap);
    r->add_vessels(vv);
    add("PlanningService", "BatchGetStrandingRisk", "attacker's own parent, victim's vessel", r);
  }
  {
    auto r = std::make_shared<v1::CreateWhatIfRequest>();
    r->set_mission(vm);
    add("PlanningService", "CreateWhatIf", "the victim's mission", r);
  }
  {
    auto r = std::make_shared<v1::CreateMissionRequest>();
    r->set_parent(ap);
    r->set_mission_id("intruder");
    pos(r->mutable_target());
    r->set_target_radius_m(5000);
    r->set_u_max_mps(0.5);
    r->add_zones(vp + "/zones/z1");
    add("MissionService", "CreateMission", "attacker's own parent, victim's zone", r);
  }
  // ZoneService.
  const std::string vz = vp + "/zones/z1";
  {
    auto r = std::make_shared<v1::CreateZoneRequest>();
    r->set_parent(vp);
    r->set_zone_id("intruder");
    *r->mutable_zone()->mutable_geometry() = TenancyZoneGeometry();
    add("ZoneService", "CreateZone", "parent of the victim", r);
  }
  {
    auto r = std::make_shared<v1::GetZoneRequest>();
    r->set_name(vz);
    add("ZoneService", "GetZone", "name of the victim's zone", r);
  }
  {
    auto r = std::make_shared<v1::ListZonesRequest>();
    r->set_parent(vp);
    add("ZoneService", "ListZones", "parent of the victim", r);
  }
  {
    auto r = std::make_shared<v1::UpdateZoneRequest>();
    r->mutable_zone()->set_name(vz);
    *r->mutable_zone()->mutable_geometry() = TenancyZoneGeometry();
    add("ZoneService", "UpdateZone", "name of the victim's zone", r);
  }
  {
    auto r = std::make_shared<v1::DeleteZoneRequest>();
    r->set_name(vz);
    add("ZoneService", "DeleteZone", "name of the victim's zone", r);
  }
  // OperationsService.
  {
    auto r = std::make_shared<v1::GetOperationRequest>();
    r->set_name(n.victim_operation);
    add("OperationsService", "GetOperation", "a solve operation of the victim's mission", r);
  }
  {
    auto r = std::make_shared<v1::ListOperationsRequest>();
    r->set_mission(vm);
    add("OperationsService", "ListOperations", "the victim's mission", r);
  }
  {
    auto r = std::make_shared<v1::CancelOperationRequest>();
    r->set_name(n.victim_operation);
    add("OperationsService", "CancelOperation", "a solve operation of the victim's mission", r);
  }
  // MapService (map.proto).
  {
    auto r = std::make_shared<v1::LandOutlineRequest>();
    r->set_mission(vm);
    add("MapService", "GetLandOutline", "the victim's mission", r);
  }
  {
    auto r = std::make_shared<v1::CurrentFieldRequest>();
    r->set_mission(vm);
    add("MapService", "GetCurrentField", "the victim's mission", r);
  }
  return out;
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_TENANCY_CASES_H_
