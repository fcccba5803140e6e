// PlanningService.GetStrandingRisk on a real Backend and Api (serving/api_risk.cc): a coast
// downstream of the start strands the floating vessel and not the one that follows its
// mission's heading away from it; answers are deterministic, carry provenance, and bad input is
// refused.
#include <gtest/gtest.h>

#include <cmath>

#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/serving/api.h"
#include "server/serving/names.h"
#include "server/serving/risk_cache.h"
#include "server/serving/wire/sbd.h"
#include "tests/serving_test_util.h"
#include "tests/temp_dir.h"
#include "tests/test_util.h"

namespace hh::serving {
namespace {

namespace v1 = hitchhike::v1;
using test::kT0;

constexpr char kMission[] = "operators/acme/missions/m1";
constexpr double kStartLon = -87.6, kStartLat = 25.0;
constexpr double kCoastLon = -87.0;  // land east of here

class StrandingRiskTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::FreshTestDir("risk");
    // 0.3 m/s east over 90..86 W, 24..26 N for 96 h; land from 87 W east. The mission's target
    // lies 1.9 deg west, so its heading (0.5 m/s) points away from the coast.
    auto grid = LonLatGrid::FromBounds(-90, -86, 24, 26, 81, 41);
    ASSERT_TRUE(grid.ok());
    auto flow = SampleFlow(UniformFlow(0.3, 0), *grid, EvenTimes(kT0, 96 * 3600.0, 3 * 3600.0));
    ASSERT_TRUE(flow.ok());
    const absl::Status opened = test_rig::Open(
        dir_, *flow, BackendOptions{}, &rig_,
        test_rig::LandBox{
            .lon_min_deg = kCoastLon, .lon_max_deg = -86, .lat_min_deg = 24, .lat_max_deg = 26});
    ASSERT_TRUE(opened.ok()) << opened;
    v1::Mission m;
    ASSERT_TRUE(rig_.api
                    ->CreateMission(acme_,
                                    test_rig::MissionRequest("operators/acme", "m1", -89.5, 25.0,
                                                             15000, 0.5, v1::Mission::NAVIGATION),
                                    &m)
                    .ok());
    rig_.backend->WaitIdle();
  }

  absl::StatusOr<v1::StrandingRisk> Risk(v1::StrandingRiskRequest::Policy policy,
                                         double horizon_hours = 0, double lon = kStartLon) {
    v1::StrandingRiskRequest r;
    r.set_mission(kMission);
    r.mutable_position()->set_lon_deg(lon);
    r.mutable_position()->set_lat_deg(kStartLat);
    *r.mutable_time() = FromUnixSeconds(kT0 + 3600);
    r.set_policy(policy);
    r.set_horizon_hours(horizon_hours);
    v1::StrandingRisk out;
    absl::Status s = rig_.api->GetStrandingRisk(acme_, r, &out);
    if (!s.ok()) return s;
    return out;
  }

  std::string dir_;
  test_rig::Rig rig_;
  Caller acme_{"k1", "acme", false};
  Caller other_{"k2", "other", false};
};

TEST_F(StrandingRiskTest, FloatingStrandsOnTheCoastAndTheMissionHeadingEscapes) {
  auto floating = Risk(v1::StrandingRiskRequest::FLOATING);
  ASSERT_TRUE(floating.ok()) << floating.status();
  EXPECT_FALSE(floating->already_stranded());
  EXPECT_EQ(floating->members(), 64);
  EXPECT_EQ(floating->policy(), "floating");
  EXPECT_DOUBLE_EQ(floating->horizon_hours(), 72);
  // The forecast track drifts 0.6 deg at 0.3 m/s into the coast: about 62 h (the last cell's
  // bilinear fade adds (L / u) ln 2 to the 0.55 deg at full speed).
  ASSERT_TRUE(floating->has_forecast_time_to_strand_s());
  const double m_per_deg = GreatCircleDistanceM(0, kStartLat, 1, kStartLat);
  const double exact_s = 0.55 * m_per_deg / 0.3 + 0.05 * m_per_deg / 0.3 * std::log(2.0);
  EXPECT_NEAR(floating->forecast_time_to_strand_s(), exact_s, 1200);
  EXPECT_GT(floating->probability(), 0.5);
  EXPECT_LE(floating->probability_low(), floating->probability());
  EXPECT_GE(floating->probability_high(), floating->probability());
  ASSERT_TRUE(floating->has_nearest_obstacle_km());
  EXPECT_NEAR(floating->nearest_obstacle_km(), 0.6 * m_per_deg / 1000, 0.5);
  EXPECT_NEAR(floating->nearest_obstacle_bearing_deg(), 90, 1);
  EXPECT_FALSE(floating->provenance().forecast_id().empty());
  EXPECT_NE(floating->error_model().find("rmse=0.2"), std::string::npos);

  auto steering = Risk(v1::StrandingRiskRequest::CLOSED_LOOP);
  ASSERT_TRUE(steering.ok()) << steering.status();
  EXPECT_EQ(steering->policy(), "closed-loop");
  EXPECT_FALSE(steering->has_forecast_time_to_strand_s());
  EXPECT_LT(steering->probability(), 0.1);
  EXPECT_LT(steering->probability(), floating->probability());
  // The default policy is the closed loop.
  auto by_default = Risk(v1::StrandingRiskRequest::POLICY_UNSPECIFIED);
  ASSERT_TRUE(by_default.ok());
  EXPECT_EQ(by_default->policy(), "closed-loop");
}

TEST_F(StrandingRiskTest, RepeatedPollsAgree) {
  auto a = Risk(v1::StrandingRiskRequest::FLOATING, 48);
  auto b = Risk(v1::StrandingRiskRequest::FLOATING, 48);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->stranded_members(), b->stranded_members());
  EXPECT_EQ(a->time_to_strand_p50_s(), b->time_to_strand_p50_s());
  EXPECT_EQ(a->probability(), b->probability());
}

TEST_F(StrandingRiskTest, RepeatedInputsAreServedFromTheCacheAndNewOnesAreNot) {
  auto a = Risk(v1::StrandingRiskRequest::FLOATING, 48);
  auto b = Risk(v1::StrandingRiskRequest::FLOATING, 48);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_FALSE(a->cached());
  EXPECT_TRUE(b->cached());
  EXPECT_EQ(b->probability(), a->probability());
  EXPECT_EQ(b->risk_level(), a->risk_level());
  EXPECT_FALSE(b->provenance().forecast_id().empty());  // the cache keeps no provenance
  // Another position, horizon or policy is another answer.
  auto moved = Risk(v1::StrandingRiskRequest::FLOATING, 48, kStartLon - 0.1);
  auto longer = Risk(v1::StrandingRiskRequest::FLOATING, 60);
  auto steered = Risk(v1::StrandingRiskRequest::CLOSED_LOOP, 48);
  ASSERT_TRUE(moved.ok() && longer.ok() && steered.ok());
  EXPECT_FALSE(moved->cached());
  EXPECT_FALSE(longer->cached());
  EXPECT_FALSE(steered->cached());
}

// risk_level's thresholds on three answers whose numbers the other tests pin down: the floating
// track strands (HIGH), the mission's heading escapes with a small probability (LOW), a start
// on land is already stranded (HIGH).
TEST_F(StrandingRiskTest, RiskLevelFollowsTheThresholds) {
  auto floating = Risk(v1::StrandingRiskRequest::FLOATING);
  auto steering = Risk(v1::StrandingRiskRequest::CLOSED_LOOP);
  auto land = Risk(v1::StrandingRiskRequest::FLOATING, 0, -86.5);
  ASSERT_TRUE(floating.ok() && steering.ok() && land.ok());
  EXPECT_EQ(floating->risk_level(), v1::StrandingRisk::HIGH);
  EXPECT_EQ(land->risk_level(), v1::StrandingRisk::HIGH);
  const v1::StrandingRisk::Level want =
      steering->probability() >= 0.05 ? v1::StrandingRisk::ELEVATED : v1::StrandingRisk::LOW;
  EXPECT_EQ(steering->risk_level(), want);
}

// A vessel's heading schedule carries its stranding risk, in the response and in the SBD
// message (version 2): a vessel whose thrust (0.05 m/s, its target 0.6 deg west, so that the
// planning box holds the start) cannot beat the current onto the coast reads HIGH,
// one that can reads its closed-loop level; omit_risk gives a version-1 message without it.
TEST_F(StrandingRiskTest, VesselSchedulesCarryTheRiskLevelOverSbd) {
  v1::Mission weak;
  ASSERT_TRUE(rig_.api
                  ->CreateMission(acme_,
                                  test_rig::MissionRequest("operators/acme", "weak", -88.2, 25.0,
                                                           15000, 0.05, v1::Mission::NAVIGATION),
                                  &weak)
                  .ok());
  rig_.backend->WaitIdle();
  auto schedule_of = [&](const std::string& id, const std::string& mission, bool omit) {
    v1::RegisterVesselRequest reg;
    reg.set_parent("operators/acme");
    reg.set_vessel_id(id);
    reg.set_mission(mission);
    v1::Vessel v;
    const absl::Status registered = rig_.api->RegisterVessel(acme_, reg, &v);
    EXPECT_TRUE(registered.ok()) << registered;
    v1::ReportPositionRequest rep;
    rep.set_name("operators/acme/vessels/" + id);
    rep.mutable_position()->set_lon_deg(kStartLon);
    rep.mutable_position()->set_lat_deg(kStartLat);
    *rep.mutable_time() = FromUnixSeconds(kT0 + 1800);
    v1::ReportPositionResponse rr;
    const absl::Status reported = rig_.api->ReportPosition(acme_, rep, &rr);
    EXPECT_TRUE(reported.ok()) << reported;
    v1::HeadingScheduleRequest q;
    q.set_vessel("operators/acme/vessels/" + id);
    q.set_omit_risk(omit);
    v1::HeadingSchedule s;
    const absl::Status st = rig_.api->GetHeadingSchedule(acme_, q, &s);
    EXPECT_TRUE(st.ok()) << st;
    return s;
  };
  const v1::HeadingSchedule doomed = schedule_of("doomed", "operators/acme/missions/weak", false);
  ASSERT_TRUE(doomed.has_risk());
  EXPECT_EQ(doomed.risk().risk_level(), v1::StrandingRisk::HIGH);
  EXPECT_TRUE(doomed.risk().has_forecast_time_to_strand_s());
  EXPECT_EQ(doomed.risk().policy(), "closed-loop");
  auto msg = wire::DecodeHeadingSchedule(doomed.sbd_message());
  ASSERT_TRUE(msg.ok()) << msg.status();
  EXPECT_EQ(static_cast<uint8_t>(doomed.sbd_message()[0]), wire::kScheduleRiskVersion);
  EXPECT_EQ(msg->risk, wire::RiskLevel::kHigh);
  // Its thrust (0.05 m/s) against 0.3 m/s onto a coast 0.6 deg away: 0.25 m/s x 95 h is 86 km,
  // so no control keeps it off the coast until the value function's end.
  ASSERT_TRUE(doomed.has_inevitable());
  EXPECT_TRUE(doomed.inevitable());
  EXPECT_TRUE(doomed.risk().inevitable());

  const v1::HeadingSchedule safe = schedule_of("safe", kMission, false);
  ASSERT_TRUE(safe.has_risk());
  EXPECT_NE(safe.risk().risk_level(), v1::StrandingRisk::HIGH);
  ASSERT_TRUE(safe.has_inevitable());
  EXPECT_FALSE(safe.inevitable());  // 0.5 m/s beats the current
  auto safe_msg = wire::DecodeHeadingSchedule(safe.sbd_message());
  ASSERT_TRUE(safe_msg.ok());
  EXPECT_EQ(static_cast<int>(safe_msg->risk), static_cast<int>(safe.risk().risk_level()));

  const v1::HeadingSchedule quiet = schedule_of("quiet", "operators/acme/missions/weak", true);
  EXPECT_FALSE(quiet.has_risk());
  EXPECT_EQ(static_cast<uint8_t>(quiet.sbd_message()[0]), wire::kSbdFormatVersion);
  EXPECT_EQ(wire::DecodeHeadingSchedule(quiet.sbd_message())->risk, wire::RiskLevel::kNotAssessed);
}

// BatchGetStrandingRisk: every vessel of the operator when none is listed, in name order, each
// with its own answer or its own error; a listed vessel of another operator, a duplicate or too
// many names refuse the whole call.
TEST_F(StrandingRiskTest, BatchAnswersEveryVesselOrSaysWhyNot) {
  for (const std::string id : {"b", "a", "c"}) {
    v1::RegisterVesselRequest reg;
    reg.set_parent("operators/acme");
    reg.set_vessel_id(id);
    reg.set_mission(kMission);
    v1::Vessel v;
    ASSERT_TRUE(rig_.api->RegisterVessel(acme_, reg, &v).ok());
    if (id == "c") continue;  // no fix: its entry says so
    v1::ReportPositionRequest rep;
    rep.set_name("operators/acme/vessels/" + id);
    rep.mutable_position()->set_lon_deg(kStartLon);
    rep.mutable_position()->set_lat_deg(kStartLat);
    *rep.mutable_time() = FromUnixSeconds(kT0 + 1800);
    v1::ReportPositionResponse rr;
    ASSERT_TRUE(rig_.api->ReportPosition(acme_, rep, &rr).ok());
  }
  v1::BatchStrandingRiskRequest r;
  r.set_parent("operators/acme");
  r.set_policy(v1::StrandingRiskRequest::FLOATING);
  r.set_horizon_hours(48);
  v1::BatchStrandingRiskResponse out;
  ASSERT_TRUE(rig_.api->BatchGetStrandingRisk(acme_, r, &out).ok());
  ASSERT_EQ(out.results_size(), 3);
  EXPECT_EQ(out.results(0).vessel(), "operators/acme/vessels/a");
  EXPECT_EQ(out.results(1).vessel(), "operators/acme/vessels/b");
  EXPECT_EQ(out.results(2).vessel(), "operators/acme/vessels/c");
  for (int k = 0; k < 2; ++k) {
    ASSERT_TRUE(out.results(k).has_risk()) << out.results(k).error_message();
    EXPECT_EQ(out.results(k).error_code(), 0);
    EXPECT_EQ(out.results(k).risk().policy(), "floating");
    EXPECT_DOUBLE_EQ(out.results(k).risk().horizon_hours(), 48);
  }
  // The same start as a single call: the same answer.
  v1::StrandingRiskRequest one;
  one.set_vessel("operators/acme/vessels/a");
  one.set_policy(v1::StrandingRiskRequest::FLOATING);
  one.set_horizon_hours(48);
  v1::StrandingRisk single;
  ASSERT_TRUE(rig_.api->GetStrandingRisk(acme_, one, &single).ok());
  EXPECT_EQ(single.probability(), out.results(0).risk().probability());
  EXPECT_FALSE(out.results(2).has_risk());
  EXPECT_EQ(out.results(2).error_code(), static_cast<int>(absl::StatusCode::kFailedPrecondition));
  EXPECT_NE(out.results(2).error_message().find("no position"), std::string::npos);

  v1::BatchStrandingRiskRequest listed = r;
  listed.add_vessels("operators/acme/vessels/b");
  v1::BatchStrandingRiskResponse just_b;
  ASSERT_TRUE(rig_.api->BatchGetStrandingRisk(acme_, listed, &just_b).ok());
  ASSERT_EQ(just_b.results_size(), 1);
  EXPECT_EQ(just_b.results(0).vessel(), "operators/acme/vessels/b");
  listed.add_vessels("operators/acme/vessels/b");
  EXPECT_EQ(rig_.api->BatchGetStrandingRisk(acme_, listed, &just_b).code(),
            absl::StatusCode::kInvalidArgument);
  v1::BatchStrandingRiskRequest foreign = r;
  foreign.add_vessels("operators/other/vessels/x");
  EXPECT_EQ(rig_.api->BatchGetStrandingRisk(acme_, foreign, &just_b).code(),
            absl::StatusCode::kPermissionDenied);
  v1::BatchStrandingRiskRequest many = r;
  for (int k = 0; k < 101; ++k) many.add_vessels("operators/acme/vessels/v" + std::to_string(k));
  const absl::Status too_many = rig_.api->BatchGetStrandingRisk(acme_, many, &just_b);
  EXPECT_EQ(too_many.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(too_many.message().find("--max-risk-batch"), std::string::npos);
}

TEST(RiskCache, KeepsTheMostRecentlyUsedAnswers) {
  RiskCache cache(2);
  v1::StrandingRisk a, b, c;
  a.set_probability(0.1);
  b.set_probability(0.2);
  c.set_probability(0.3);
  cache.Put("a", a);
  cache.Put("b", b);
  ASSERT_TRUE(cache.Get("a").has_value());  // a is now the most recent: b goes first
  cache.Put("c", c);
  EXPECT_EQ(cache.size(), 2u);
  EXPECT_FALSE(cache.Get("b").has_value());
  EXPECT_DOUBLE_EQ(cache.Get("a")->probability(), 0.1);
  EXPECT_DOUBLE_EQ(cache.Get("c")->probability(), 0.3);
  cache.Put("a", c);  // a replaced in place
  EXPECT_DOUBLE_EQ(cache.Get("a")->probability(), 0.3);
  EXPECT_EQ(cache.size(), 2u);
  RiskCache none(0);
  none.Put("a", a);
  EXPECT_FALSE(none.Get("a").has_value());
}

TEST_F(StrandingRiskTest, OnLandBeyondTheForecastAndOtherTenantsAreAnswered) {
  auto land = Risk(v1::StrandingRiskRequest::FLOATING, 0, -86.5);
  ASSERT_TRUE(land.ok()) << land.status();
  EXPECT_TRUE(land->already_stranded());
  EXPECT_DOUBLE_EQ(land->probability(), 1.0);
  EXPECT_EQ(land->forecast_time_to_strand_s(), 0);

  auto far = Risk(v1::StrandingRiskRequest::FLOATING, 200);
  EXPECT_EQ(far.status().code(), absl::StatusCode::kOutOfRange) << far.status();
  EXPECT_NE(far.status().message().find("at most"), std::string::npos);

  v1::StrandingRiskRequest r;
  r.set_mission(kMission);
  r.mutable_position()->set_lon_deg(kStartLon);
  r.mutable_position()->set_lat_deg(kStartLat);
  r.set_members(100000);
  v1::StrandingRisk out;
  EXPECT_EQ(rig_.api->GetStrandingRisk(acme_, r, &out).code(), absl::StatusCode::kInvalidArgument);
  r.set_members(0);
  r.set_horizon_hours(-1);
  EXPECT_EQ(rig_.api->GetStrandingRisk(acme_, r, &out).code(), absl::StatusCode::kInvalidArgument);
  r.set_horizon_hours(0);
  EXPECT_EQ(rig_.api->GetStrandingRisk(other_, r, &out).code(),
            absl::StatusCode::kPermissionDenied);
}

}  // namespace
}  // namespace hh::serving
