// Steady forecasts in the server (issue 12 §5): a forecast with one time step (a daily mean) is
// solved over BackendOptions::steady_horizon_s from its time, answers at any time inside that
// horizon match the constant-current closed form, the provenance says "steady", and a what-if on
// it runs for as long as its t_max instead of leaving the truth's time span after one step.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/serving/api.h"
#include "server/serving/names.h"
#include "tests/serving_test_util.h"
#include "tests/temp_dir.h"
#include "tests/test_util.h"

namespace hh::serving {
namespace {

namespace v1 = hitchhike::v1;
using test::kT0;

constexpr char kMission[] = "operators/acme/missions/m1";
constexpr double kTargetLon = -88.0, kTargetLat = 25.5, kRadiusM = 15000;
constexpr double kUMax = 0.5, kNorthMps = 0.1;
constexpr double kSteadyHorizonS = 48 * 3600.0;
constexpr double kOffsetM = 55000;  // the start, due south of the target centre

class SteadyForecastTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::FreshTestDir("steady");
    BackendOptions o;
    o.steady_horizon_s = kSteadyHorizonS;
    o.whatif.idle_class = false;  // see serving_whatif_test
    // One time step: 0.1 m/s northward over 90..86 W, 23..27 N.
    auto grid = LonLatGrid::FromBounds(-90, -86, 23, 27, 81, 81);
    ASSERT_TRUE(grid.ok());
    auto f = SampleFlow(UniformFlow(0, kNorthMps), *grid, {kT0});
    ASSERT_TRUE(f.ok()) << f.status();
    ASSERT_EQ(f->num_times(), 1);
    test_rig::Rig rig;
    const absl::Status s = test_rig::Open(dir_, *f, o, &rig);
    ASSERT_TRUE(s.ok()) << s;
    backend_ = std::move(rig.backend);
    api_ = std::move(rig.api);
    const v1::CreateMissionRequest r = test_rig::MissionRequest(
        "operators/acme", "m1", kTargetLon, kTargetLat, kRadiusM, kUMax, v1::Mission::NAVIGATION);
    v1::Mission m;
    ASSERT_TRUE(api_->CreateMission(acme_, r, &m).ok());
    backend_->WaitIdle();
    DestinationPoint(kTargetLon, kTargetLat, 180, kOffsetM, &start_lon_, &start_lat_);
  }

  absl::StatusOr<v1::TimeToReachResponse> Ttr(double t_unix_s) {
    v1::TimeToReachRequest q;
    q.set_mission(kMission);
    q.mutable_position()->set_lon_deg(start_lon_);
    q.mutable_position()->set_lat_deg(start_lat_);
    *q.mutable_time() = FromUnixSeconds(t_unix_s);
    v1::TimeToReachResponse out;
    absl::Status s = api_->GetTimeToReach(acme_, q, &out);
    if (!s.ok()) return s;
    return out;
  }

  // Straight north at u_max + the current: (offset - radius) / (u_max + v).
  static double ExactTtrS() {
    return test::ConstantCurrentTtr(0, kOffsetM, kRadiusM, kUMax, 0, kNorthMps);
  }

  std::string dir_;
  std::unique_ptr<Backend> backend_;
  std::unique_ptr<Api> api_;
  Caller acme_{"k1", "acme", false};
  double start_lon_ = 0, start_lat_ = 0;
};

TEST_F(SteadyForecastTest, SolvedOverTheSteadyHorizonAndSaysSo) {
  v1::GetMissionRequest g;
  g.set_name(kMission);
  v1::Mission m;
  ASSERT_TRUE(api_->GetMission(acme_, g, &m).ok());
  ASSERT_EQ(m.value_state(), v1::Mission::READY) << m.value_error();
  EXPECT_TRUE(m.value_provenance().steady_currents());
  EXPECT_FALSE(m.value_provenance().planning_grid().empty());

  const double exact = ExactTtrS();
  ASSERT_NEAR(exact, (kOffsetM - kRadiusM) / (kUMax + kNorthMps), 1.0);
  // At the forecast's own time, and a day later (past its only step, inside the horizon).
  for (double t : {kT0, kT0 + 24 * 3600.0}) {
    auto a = Ttr(t);
    ASSERT_TRUE(a.ok()) << a.status();
    ASSERT_TRUE(a->answer().reachable()) << a->DebugString();
    EXPECT_NEAR(a->answer().ttr_s(), exact, 0.03 * exact) << "t = " << t - kT0;
    EXPECT_TRUE(a->provenance().steady_currents());
    EXPECT_FALSE(a->provenance().stale()) << a->provenance().stale_reason();
  }
  // Past the steady horizon the answer is stale (the value function ends there).
  auto late = Ttr(kT0 + kSteadyHorizonS + 3600);
  if (late.ok()) {
    EXPECT_TRUE(late->provenance().stale());
  } else {
    EXPECT_TRUE(absl::IsOutOfRange(late.status())) << late.status();
  }
}

TEST_F(SteadyForecastTest, WhatIfRunsPastTheOnlyStepAndArrivesOnTime) {
  v1::CreateWhatIfRequest r;
  r.set_mission(kMission);
  v1::WhatIfStart* s = r.add_starts();
  s->set_lon_deg(start_lon_);
  s->set_lat_deg(start_lat_);
  *s->mutable_start_time() = FromUnixSeconds(kT0 + 30 * 3600.0);  // a day after the step
  r.set_controller("mtr");
  r.set_t_max_hours(40);
  v1::Operation op;
  ASSERT_TRUE(api_->CreateWhatIf(acme_, r, &op).ok());
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!op.done() && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    v1::GetOperationRequest g;
    g.set_name(op.name());
    ASSERT_TRUE(api_->GetOperation(acme_, g, &op).ok());
  }
  ASSERT_TRUE(op.done()) << "what-if not done after 120 s";
  ASSERT_TRUE(op.has_response()) << op.DebugString();
  v1::WhatIfResult res;
  ASSERT_TRUE(op.response().UnpackTo(&res));
  EXPECT_TRUE(res.truth_steady());
  ASSERT_EQ(res.runs_size(), 1);
  ASSERT_EQ(res.runs(0).status(), "success") << res.runs(0).DebugString();
  EXPECT_NEAR(res.runs(0).duration_hours() * 3600, ExactTtrS(), 0.03 * ExactTtrS());
}

}  // namespace
}  // namespace hh::serving
