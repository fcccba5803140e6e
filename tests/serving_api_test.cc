// Api (transport-neutral RPC logic) on a real Backend: tenancy, pagination, satellite
// schedules (SBD MT encoding matches the JSON steps) and SBD position reports (dedupe).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "google/protobuf/empty.pb.h"
#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/planning/flow/analytic.h"
#include "server/serving/api.h"
#include "server/serving/names.h"
#include "server/serving/wire/sbd.h"
#include "tests/serving_test_util.h"
#include "tests/temp_dir.h"
#include "tests/test_util.h"

namespace hh::serving {
namespace {

namespace fs = std::filesystem;
namespace v1 = hitchhike::v1;
using test::kT0;

class ApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::FreshTestDir("api");
    // A uniform 0.1 m/s northward current over 90..86 W, 24..27 N for 72 h.
    auto grid = LonLatGrid::FromBounds(-90, -86, 24, 27, 81, 61);
    ASSERT_TRUE(grid.ok());
    auto flow = SampleFlow(UniformFlow(0, 0.1), *grid, EvenTimes(kT0, 72 * 3600.0, 3 * 3600.0));
    ASSERT_TRUE(flow.ok());
    test_rig::Rig rig;
    const absl::Status s = test_rig::Open(dir_, *flow, BackendOptions{}, &rig);
    ASSERT_TRUE(s.ok()) << s;
    backend_ = std::move(rig.backend);
    api_ = std::move(rig.api);
    const v1::CreateMissionRequest r = test_rig::MissionRequest(
        "operators/acme", "m1", -87.0, 25.5, 20000, 0.5, v1::Mission::NAVIGATION);
    v1::Mission m;
    ASSERT_TRUE(api_->CreateMission(acme_, r, &m).ok());
    backend_->WaitIdle();
  }

  // Registers operators/acme/vessels/v1 on mission m1.
  void RegisterV1(v1::Vessel* vessel) {
    v1::RegisterVesselRequest reg;
    reg.set_parent("operators/acme");
    reg.set_vessel_id("v1");
    reg.set_mission("operators/acme/missions/m1");
    ASSERT_TRUE(api_->RegisterVessel(acme_, reg, vessel).ok());
  }

  std::string dir_;
  std::unique_ptr<Backend> backend_;
  std::unique_ptr<Api> api_;
  Caller acme_{"k1", "acme", false};
  Caller other_{"k2", "other", false};
};

TEST_F(ApiTest, OtherTenantsGetTheSameDenialWhetherOrNotTheResourceExists) {
  v1::GetMissionRequest get;
  v1::Mission m;
  get.set_name("operators/acme/missions/m1");
  absl::Status exists = api_->GetMission(other_, get, &m);
  get.set_name("operators/acme/missions/nope");
  absl::Status missing = api_->GetMission(other_, get, &m);
  EXPECT_TRUE(absl::IsPermissionDenied(exists)) << exists;
  EXPECT_TRUE(absl::IsPermissionDenied(missing)) << missing;
  EXPECT_EQ(std::string(exists.message()).find("m1"), std::string(missing.message()).find("nope"));
  EXPECT_TRUE(api_->GetMission(acme_, get, &m).code() == absl::StatusCode::kNotFound);

  v1::ComputeHeadingRequest h;
  h.set_mission("operators/acme/missions/m1");
  h.mutable_position()->set_lon_deg(-88);
  h.mutable_position()->set_lat_deg(25);
  v1::HeadingAnswer a;
  EXPECT_TRUE(absl::IsPermissionDenied(api_->ComputeHeading(other_, h, &a)));
  ASSERT_TRUE(api_->ComputeHeading(acme_, h, &a).ok());  // time defaults to now
  EXPECT_TRUE(a.reachable());
  EXPECT_EQ(a.provenance().value_version(), 1);
  EXPECT_FALSE(a.provenance().stale());
  EXPECT_NEAR(a.provenance().age_s(), kT0 + 3600 - ToUnixSeconds(a.provenance().computed_time()),
              1e-6);

  v1::ListMissionsRequest list;
  list.set_parent("operators/acme");
  v1::ListMissionsResponse resp;
  EXPECT_TRUE(absl::IsPermissionDenied(api_->ListMissions(other_, list, &resp)));
}

TEST_F(ApiTest, ListsPaginateWithOpaqueTokens) {
  for (int i = 2; i <= 5; ++i) {
    const v1::CreateMissionRequest r =
        test_rig::MissionRequest("operators/acme", absl::StrCat("m", i), -87.0, 25.0, 5000, 0.5);
    v1::Mission m;
    ASSERT_TRUE(api_->CreateMission(acme_, r, &m).ok());
  }
  std::vector<std::string> names;
  std::string token;
  int pages = 0;
  do {
    v1::ListMissionsRequest list;
    list.set_parent("operators/acme");
    list.set_page_size(2);
    list.set_page_token(token);
    v1::ListMissionsResponse resp;
    ASSERT_TRUE(api_->ListMissions(acme_, list, &resp).ok());
    for (const auto& m : resp.missions()) names.push_back(m.name());
    token = resp.next_page_token();
    ++pages;
  } while (!token.empty());
  EXPECT_EQ(pages, 3);
  EXPECT_EQ(names.size(), 5u);
  v1::ListMissionsRequest bad;
  bad.set_parent("operators/acme");
  bad.set_page_token("garbage");
  v1::ListMissionsResponse resp;
  EXPECT_TRUE(absl::IsInvalidArgument(api_->ListMissions(acme_, bad, &resp)));
}

TEST_F(ApiTest, ScheduleSbdMessageMatchesTheStepsAndFits) {
  v1::Vessel vessel;
  ASSERT_NO_FATAL_FAILURE(RegisterV1(&vessel));
  v1::ReportPositionRequest rep;
  rep.set_name("operators/acme/vessels/v1");
  rep.mutable_position()->set_lon_deg(-88.5);
  rep.mutable_position()->set_lat_deg(25.0);
  *rep.mutable_time() = FromUnixSeconds(kT0 + 1800);
  v1::ReportPositionResponse rr;
  ASSERT_TRUE(api_->ReportPosition(acme_, rep, &rr).ok());

  v1::HeadingScheduleRequest q;
  q.set_vessel("operators/acme/vessels/v1");
  q.set_horizon_s(48 * 1800.0);
  q.set_step_s(1800);
  v1::HeadingSchedule s;
  ASSERT_TRUE(api_->GetHeadingSchedule(acme_, q, &s).ok());
  ASSERT_EQ(s.steps_size(), 48);
  EXPECT_LE(s.sbd_message().size(), wire::kSbdMtMaxBytes);
  EXPECT_EQ(s.sequence(), 1u);
  auto msg = wire::DecodeHeadingSchedule(s.sbd_message());
  ASSERT_TRUE(msg.ok()) << msg.status();
  EXPECT_EQ(msg->vessel_handle, vessel.sbd_handle());
  EXPECT_EQ(msg->sequence, 1u);
  EXPECT_EQ(msg->start_unix_s, static_cast<int64_t>(kT0 + 1800));
  EXPECT_EQ(msg->step_s, 1800u);
  ASSERT_EQ(msg->steps.size(), 48u);
  for (int k = 0; k < 48; ++k) {
    EXPECT_LE(std::abs(std::remainder(msg->steps[k].heading_deg - s.steps(k).heading_deg(), 360)),
              wire::kHeadingQuantumDeg / 2 + 1e-9);
    EXPECT_NEAR(msg->steps[k].thrust_fraction, s.steps(k).thrust_fraction(),
                wire::kThrustQuantum / 2 + 1e-9);
  }
  // Still water would point due east; the northward current pushes the optimal heading south
  // of east while the vessel is south-west of the target... here the target is north-east and
  // the current helps: the first heading is between north and east.
  EXPECT_GT(s.steps(0).heading_deg(), 0);
  EXPECT_LT(s.steps(0).heading_deg(), 90);
  // The predicted track moves towards the target.
  EXPECT_GT(s.steps(10).predicted_position().lon_deg(), -88.5);
  // A second schedule gets the next sequence number.
  ASSERT_TRUE(api_->GetHeadingSchedule(acme_, q, &s).ok());
  EXPECT_EQ(s.sequence(), 2u);
}

TEST_F(ApiTest, SbdPositionReportsAreStoredOnceAndRetriesAreDuplicates) {
  v1::Vessel vessel;
  ASSERT_NO_FATAL_FAILURE(RegisterV1(&vessel));
  wire::PositionReportMsg mo;
  mo.sequence = 7;
  mo.vessel_handle = vessel.sbd_handle();
  mo.fixes = {{static_cast<int64_t>(kT0 + 600), -88.0, 25.0, 0.3},
              {static_cast<int64_t>(kT0 + 1200), -87.9, 25.1, std::nullopt}};
  auto bytes = wire::EncodePositionReport(mo);
  ASSERT_TRUE(bytes.ok());
  v1::ReportPositionRequest rep;
  rep.set_parent("operators/acme");
  rep.set_sbd_message(*bytes);
  v1::ReportPositionResponse r1, r2;
  ASSERT_TRUE(api_->ReportPosition(acme_, rep, &r1).ok());
  EXPECT_FALSE(r1.duplicate());
  EXPECT_EQ(r1.fixes_accepted(), 2);
  EXPECT_NEAR(r1.vessel().last_position().lon_deg(), -87.9, 1e-6);
  EXPECT_EQ(ToUnixSeconds(r1.vessel().last_position_time()), kT0 + 1200);
  ASSERT_TRUE(api_->ReportPosition(acme_, rep, &r2).ok());
  EXPECT_TRUE(r2.duplicate());
  EXPECT_EQ(r2.fixes_accepted(), 0);
  // Another operator cannot report for this vessel, and garbage is a clear error.
  rep.set_parent("operators/other");
  EXPECT_TRUE(absl::IsPermissionDenied(api_->ReportPosition(other_, rep, &r2)));
  rep.set_parent("operators/acme");
  rep.set_sbd_message("garbage");
  EXPECT_TRUE(absl::IsInvalidArgument(api_->ReportPosition(acme_, rep, &r2)));
}

TEST_F(ApiTest, TimeToReachWindowIsTheDurationVersusStartCurve) {
  v1::TimeToReachRequest q;
  q.set_mission("operators/acme/missions/m1");
  q.mutable_position()->set_lon_deg(-87.8);
  q.mutable_position()->set_lat_deg(25.2);
  *q.mutable_time() = FromUnixSeconds(kT0);
  *q.mutable_window_start() = FromUnixSeconds(kT0);
  *q.mutable_window_end() = FromUnixSeconds(kT0 + 12 * 3600);
  v1::TimeToReachResponse r;
  ASSERT_TRUE(api_->GetTimeToReach(acme_, q, &r).ok());
  ASSERT_EQ(r.window_size(), 13);
  // A steady current: TTR does not depend on the start time, and arrival = start + TTR.
  for (const v1::TtrSample& s : r.window()) {
    ASSERT_TRUE(s.reachable());
    EXPECT_NEAR(s.ttr_s(), r.window(0).ttr_s(), 0.01 * r.window(0).ttr_s());
    EXPECT_NEAR(ToUnixSeconds(s.arrival_time()), ToUnixSeconds(s.start_time()) + s.ttr_s(), 1e-3);
  }
  EXPECT_DOUBLE_EQ(r.window(0).ttr_s(), r.answer().ttr_s());
  q.set_window_step_s(1);
  *q.mutable_window_end() = FromUnixSeconds(kT0 + 48 * 3600);
  EXPECT_TRUE(absl::IsInvalidArgument(api_->GetTimeToReach(acme_, q, &r)));  // too many starts
  *q.mutable_time() = FromUnixSeconds(kT0 + 100 * 3600);
  EXPECT_TRUE(absl::IsOutOfRange(api_->GetTimeToReach(acme_, q, &r)));
}

TEST_F(ApiTest, MissionStateExplainsPendingAndCarriesTheAnswerProvenance) {
  v1::GetMissionRequest get;
  get.set_name("operators/acme/missions/m1");
  v1::Mission m;
  ASSERT_TRUE(api_->GetMission(acme_, get, &m).ok());
  EXPECT_EQ(m.value_state(), v1::Mission::READY);
  EXPECT_EQ(m.value_provenance().value_version(), 1);
  EXPECT_FALSE(m.value_provenance().stale());
  // The test clock stands still at kT0 + 1 h: computed then, so zero age.
  EXPECT_EQ(ToUnixSeconds(m.value_provenance().computed_time()), kT0 + 3600);
  EXPECT_EQ(m.value_provenance().age_s(), 0);
  // A target outside every catalogued forecast: PENDING, with the reason.
  const v1::CreateMissionRequest r =
      test_rig::MissionRequest("operators/acme", "far", -60, 10, 5000, 0.5);
  v1::Mission far;
  ASSERT_TRUE(api_->CreateMission(acme_, r, &far).ok());
  EXPECT_EQ(far.value_state(), v1::Mission::PENDING);
  EXPECT_NE(far.value_error().find("no catalogued forecast covers"), std::string::npos)
      << far.value_error();
}

v1::ReportPositionRequest Fix(const std::string& vessel, double lon, double t_unix_s) {
  v1::ReportPositionRequest rep;
  rep.set_name(vessel);
  rep.mutable_position()->set_lon_deg(lon);
  rep.mutable_position()->set_lat_deg(25.0);
  *rep.mutable_time() = FromUnixSeconds(t_unix_s);
  return rep;
}

// "now" is kT0 + 3600 (the fixture's clock); the margin is the default 600 s.
TEST_F(ApiTest, FutureAndUnsetFixTimesAreRefusedAndNeverPinTheVessel) {
  v1::Vessel vessel;
  ASSERT_NO_FATAL_FAILURE(RegisterV1(&vessel));
  const std::string v = vessel.name();
  v1::ReportPositionResponse r;
  ASSERT_TRUE(api_->ReportPosition(acme_, Fix(v, -88.5, kT0 + 1800), &r).ok());
  EXPECT_EQ(r.fixes_accepted(), 1);
  // Within the margin: accepted; just past it, or years ahead: refused, nothing changes.
  ASSERT_TRUE(api_->ReportPosition(acme_, Fix(v, -88.4, kT0 + 3600 + 600), &r).ok());
  EXPECT_EQ(r.fixes_accepted(), 1);
  for (double t : {kT0 + 3600 + 601, 1893456000.0 /* 2030 */, 253402300799.0 /* 9999 */}) {
    const absl::Status s = api_->ReportPosition(acme_, Fix(v, -80, t), &r);
    EXPECT_TRUE(absl::IsInvalidArgument(s)) << t << ": " << s;
    EXPECT_NE(s.message().find("ahead of the server's clock"), std::string::npos) << s;
  }
  // Unix 0 is not "now".
  const absl::Status zero = api_->ReportPosition(acme_, Fix(v, -80, 0), &r);
  EXPECT_TRUE(absl::IsInvalidArgument(zero)) << zero;
  v1::GetVesselRequest g;
  g.set_name(v);
  v1::Vessel got;
  ASSERT_TRUE(api_->GetVessel(acme_, g, &got).ok());
  EXPECT_EQ(ToUnixSeconds(got.last_position_time()), kT0 + 4200);
  EXPECT_EQ(got.recent_fixes_size(), 2);
  // A real fix after the refused ones is the newest... and a late older one is kept but not last.
  ASSERT_TRUE(api_->ReportPosition(acme_, Fix(v, -88.3, kT0 + 1900), &r).ok());
  EXPECT_EQ(r.fixes_accepted(), 1);
  EXPECT_EQ(ToUnixSeconds(r.vessel().last_position_time()), kT0 + 4200);
  // The same time again is a duplicate: dropped, not counted.
  ASSERT_TRUE(api_->ReportPosition(acme_, Fix(v, -70, kT0 + 1900), &r).ok());
  EXPECT_EQ(r.fixes_accepted(), 0);
  EXPECT_EQ(r.vessel().recent_fixes_size(), 3);
}

TEST_F(ApiTest, ReportPositionAnswersWithThePlanGetVesselShows) {
  v1::Vessel vessel;
  ASSERT_NO_FATAL_FAILURE(RegisterV1(&vessel));
  v1::ReportPositionResponse r;
  ASSERT_TRUE(api_->ReportPosition(acme_, Fix(vessel.name(), -87.3, kT0 + 1800), &r).ok());
  v1::GetVesselRequest g;
  g.set_name(vessel.name());
  v1::Vessel got;
  ASSERT_TRUE(api_->GetVessel(acme_, g, &got).ok());
  EXPECT_TRUE(got.reachable()) << got.ShortDebugString();
  EXPECT_GT(got.heading_deg(), 0);  // north-east of the start, with a northward current
  EXPECT_EQ(r.vessel().SerializeAsString(), got.SerializeAsString())
      << r.vessel().ShortDebugString() << "\nvs\n"
      << got.ShortDebugString();
}

TEST_F(ApiTest, SbdFixesFollowTheSameTimeRules) {
  v1::Vessel vessel;
  ASSERT_NO_FATAL_FAILURE(RegisterV1(&vessel));
  wire::PositionReportMsg mo;
  mo.sequence = 9;
  mo.vessel_handle = vessel.sbd_handle();
  mo.fixes = {{static_cast<int64_t>(kT0 + 1200), -88.0, 25.0, std::nullopt},
              {static_cast<int64_t>(kT0 + 3600 + 7200), -80.0, 20.0, std::nullopt},  // future
              {0, -81.0, 21.0, std::nullopt},                                        // unset
              {static_cast<int64_t>(kT0 + 600), -88.1, 25.0, std::nullopt}};         // late
  auto bytes = wire::EncodePositionReport(mo);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  v1::ReportPositionRequest rep;
  rep.set_parent("operators/acme");
  rep.set_sbd_message(*bytes);
  v1::ReportPositionResponse r;
  ASSERT_TRUE(api_->ReportPosition(acme_, rep, &r).ok());
  EXPECT_EQ(r.fixes_accepted(), 2);
  EXPECT_EQ(r.fixes_refused(), 2);
  EXPECT_EQ(ToUnixSeconds(r.vessel().last_position_time()), kT0 + 1200);
  ASSERT_EQ(r.vessel().recent_fixes_size(), 2);
  EXPECT_EQ(ToUnixSeconds(r.vessel().recent_fixes(1).time()), kT0 + 600);
  // A retry is a duplicate.
  ASSERT_TRUE(api_->ReportPosition(acme_, rep, &r).ok());
  EXPECT_TRUE(r.duplicate());
  EXPECT_EQ(r.fixes_accepted(), 0);
  // Only refused fixes: INVALID_ARGUMENT.
  mo.sequence = 10;
  mo.fixes = {{static_cast<int64_t>(kT0 + 3600 + 7200), -80.0, 20.0, std::nullopt}};
  rep.set_sbd_message(*wire::EncodePositionReport(mo));
  EXPECT_TRUE(absl::IsInvalidArgument(api_->ReportPosition(acme_, rep, &r)));
}

TEST_F(ApiTest, RetractFixFallsBackAndDeleteVesselRemovesIt) {
  v1::Vessel vessel;
  ASSERT_NO_FATAL_FAILURE(RegisterV1(&vessel));
  const std::string v = vessel.name();
  v1::ReportPositionResponse r;
  ASSERT_TRUE(api_->ReportPosition(acme_, Fix(v, -87.3, kT0 + 1200), &r).ok());
  ASSERT_TRUE(api_->ReportPosition(acme_, Fix(v, -87.2, kT0 + 1800), &r).ok());
  v1::RetractFixRequest rf;
  rf.set_name(v);
  *rf.mutable_time() = FromUnixSeconds(kT0 + 1800);
  v1::Vessel after;
  ASSERT_TRUE(api_->RetractFix(acme_, rf, &after).ok());
  EXPECT_EQ(ToUnixSeconds(after.last_position_time()), kT0 + 1200);
  EXPECT_NEAR(after.last_position().lon_deg(), -87.3, 1e-9);
  // Answered with the plan at the fallback fix.
  EXPECT_TRUE(after.reachable()) << after.ShortDebugString();
  EXPECT_TRUE(absl::IsNotFound(api_->RetractFix(acme_, rf, &after)));
  rf.clear_time();
  EXPECT_TRUE(absl::IsInvalidArgument(api_->RetractFix(acme_, rf, &after)));

  v1::DeleteVesselRequest del;
  del.set_name(v);
  google::protobuf::Empty empty;
  ASSERT_TRUE(api_->DeleteVessel(acme_, del, &empty).ok());
  v1::GetVesselRequest g;
  g.set_name(v);
  EXPECT_TRUE(absl::IsNotFound(api_->GetVessel(acme_, g, &after)));
  EXPECT_TRUE(absl::IsNotFound(api_->DeleteVessel(acme_, del, &empty)));
  // Its SBD handle no longer names a vessel.
  wire::PositionReportMsg mo;
  mo.sequence = 1;
  mo.vessel_handle = vessel.sbd_handle();
  mo.fixes = {{static_cast<int64_t>(kT0 + 2000), -88.0, 25.0, std::nullopt}};
  v1::ReportPositionRequest rep;
  rep.set_parent("operators/acme");
  rep.set_sbd_message(*wire::EncodePositionReport(mo));
  EXPECT_TRUE(absl::IsPermissionDenied(api_->ReportPosition(acme_, rep, &r)));
}

TEST_F(ApiTest, AnExplicitEpochTimeIsNotNow) {
  v1::ComputeHeadingRequest h;
  h.set_mission("operators/acme/missions/m1");
  h.mutable_position()->set_lon_deg(-88);
  h.mutable_position()->set_lat_deg(25);
  v1::HeadingAnswer a;
  ASSERT_TRUE(api_->ComputeHeading(acme_, h, &a).ok());  // absent: now
  h.mutable_time();                                      // present, 1970-01-01T00:00:00Z
  EXPECT_TRUE(absl::IsOutOfRange(api_->ComputeHeading(acme_, h, &a)));
}

TEST_F(ApiTest, OnlyTheCanonicalPageTokenIsAccepted) {
  for (int i = 2; i <= 3; ++i) {
    const v1::CreateMissionRequest r =
        test_rig::MissionRequest("operators/acme", absl::StrCat("m", i), -87.0, 25.0, 5000, 0.5);
    v1::Mission m;
    ASSERT_TRUE(api_->CreateMission(acme_, r, &m).ok());
  }
  v1::ListMissionsRequest list;
  list.set_parent("operators/acme");
  list.set_page_size(1);
  v1::ListMissionsResponse resp;
  ASSERT_TRUE(api_->ListMissions(acme_, list, &resp).ok());
  EXPECT_EQ(resp.next_page_token(), "o1");
  list.set_page_token("o1");
  EXPECT_TRUE(api_->ListMissions(acme_, list, &resp).ok());
  for (const char* forged : {"o0", "o+0", "o+1", "o01", "o 1", "o1 ", "o-1", "o", "o4", "O1",
                             "o18446744073709551617", "o0x1"}) {
    list.set_page_token(forged);
    EXPECT_TRUE(absl::IsInvalidArgument(api_->ListMissions(acme_, list, &resp))) << forged;
  }
}

TEST_F(ApiTest, EchoedInputIsTruncated) {
  v1::CreateMissionRequest r;
  r.set_parent("operators/acme");
  r.set_mission_id(std::string(1 << 20, 'x'));
  v1::Mission m;
  absl::Status s = api_->CreateMission(acme_, r, &m);
  EXPECT_TRUE(absl::IsInvalidArgument(s));
  EXPECT_LT(s.message().size(), 600u) << s.message().size();
  EXPECT_NE(s.message().find("... (1048576 bytes)"), std::string::npos);
  v1::GetVesselRequest g;
  g.set_name("operators/acme/vessels/" + std::string(10000, 'y'));
  v1::Vessel v;
  s = api_->GetVessel(acme_, g, &v);
  EXPECT_TRUE(absl::IsInvalidArgument(s));
  EXPECT_LT(s.message().size(), 600u);
  v1::GetOperationRequest op;
  op.set_name(std::string(10000, 'z'));
  v1::Operation o;
  s = api_->GetOperation(acme_, op, &o);
  EXPECT_TRUE(absl::IsPermissionDenied(s));
  EXPECT_LT(s.message().size(), 600u);
}

}  // namespace
}  // namespace hh::serving
