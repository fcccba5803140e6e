// Closed-loop simulator (issue 5 §1, §6): RK4 against the closed-form rhumb line on the sphere,
// a floating vessel in a rotation returns to its start, strands are caught on the first step
// into land, forecasts are never visible before their issue time; controllers in still water
// and in a constructed current highway where naive-to-target fails and MTR succeeds.
#include <gtest/gtest.h>

#include <cmath>

#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/sim/controllers.h"
#include "server/sim/simulator.h"
#include "tests/sim_test_util.h"
#include "tests/test_util.h"

namespace hh::sim {
namespace {

using test::kT0;
using test::Sampled;

class FixedController : public Controller {
 public:
  explicit FixedController(Control c) : c_(c) {}
  std::string name() const override { return "fixed"; }
  absl::Status OnForecast(const ForecastCycle&, const Mission&) override {
    return absl::OkStatus();
  }
  Control Decide(const VesselState&, const Mission&) override { return c_; }

 private:
  Control c_;
};

Mission FarMission(double lon, double lat, double hours) {
  Mission m;
  m.start_lon_deg = lon;
  m.start_lat_deg = lat;
  m.start_unix_s = kT0;
  m.target = TargetDisk{lon + 50, lat, 1000};  // never reached
  m.u_max_mps = 0.5;
  m.t_max_s = hours * 3600;
  return m;
}

TEST(Simulator, UniformCurrentAndFixedHeadingFollowTheRhumbLine) {
  // East current 0.3 m/s plus 0.5 m/s thrust due north: constant east/north velocity, so the
  // track is a loxodrome: lat(t) = lat0 + v t / R and
  // lon(t) = lon0 + (u / v) (ln tan(pi/4 + lat/2) - ln tan(pi/4 + lat0/2)).
  auto truth = Sampled(UniformFlow(0.3, 0), -10, 10, 40, 65, 0.5, 48);
  TruthSource src(truth);
  FixedController c({0.0, 1.0});
  const Mission m = FarMission(0, 45, 36);
  auto r = Simulate(m, *truth, src, c);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->status, Status::kTimeout);
  const auto& end = r->track.back();
  const double t = end.t_unix_s - kT0;
  EXPECT_DOUBLE_EQ(t, 36 * 3600.0);
  const double lat = 45 + 0.5 * t / kEarthRadiusM * kRadToDeg;
  auto merc = [](double phi_deg) { return std::log(std::tan(M_PI / 4 + phi_deg * kDegToRad / 2)); };
  const double lon = (0.3 / 0.5) * (merc(lat) - merc(45)) * kRadToDeg;
  EXPECT_NEAR(end.lat_deg, lat, 1e-6);
  EXPECT_NEAR(end.lon_deg, lon, 1e-5);
  // And it is not the great circle: the rhumb line to the same end point is longer.
  EXPECT_GT(std::hypot(end.lon_deg, end.lat_deg - 45), 0.5);
}

TEST(Simulator, FloatingInARotationReturnsToItsStart) {
  const double period_s = 24 * 3600.0;
  auto truth = Sampled(RigidRotationFlow(0, 30, 2 * M_PI / period_s), -1, 1, 29, 31, 0.02, 30);
  TruthSource src(truth);
  FloatingController c;
  Mission m = FarMission(0.2, 30, 24);  // ~19 km from the centre, 1.4 m/s
  auto r = Simulate(m, *truth, src, c);
  ASSERT_TRUE(r.ok()) << r.status();
  const auto& end = r->track.back();
  const double radius_m = GreatCircleDistanceM(0.2, 30, 0, 30);
  const double miss_m = GreatCircleDistanceM(end.lon_deg, end.lat_deg, 0.2, 30);
  EXPECT_LT(miss_m, 0.01 * radius_m) << miss_m;
  // Half way round it was on the far side.
  const auto& half = r->track[r->track.size() / 2];
  EXPECT_GT(GreatCircleDistanceM(half.lon_deg, half.lat_deg, 0.2, 30), 1.9 * radius_m);
}

TEST(Simulator, StrandIsDetectedOnTheFirstStepIntoLand) {
  // Still water with land east of 1.0 E; full thrust due east at 1 m/s, 600 m per step.
  auto g = LonLatGrid::FromBounds(0, 2, -1, 1, 101, 101);
  ASSERT_TRUE(g.ok());
  auto f = SampleFlow(ZeroFlow(), *g, EvenTimes(kT0, 48 * 3600, 3600));
  ASSERT_TRUE(f.ok());
  std::vector<uint8_t> land(g->size(), 0);
  for (int j = 0; j < g->nlat; ++j) {
    for (int i = 0; i < g->nlon; ++i) land[g->index(i, j)] = g->lon_deg(i) >= 1.0;
  }
  ASSERT_TRUE(f->AddObstacles(land).ok());
  auto truth = std::make_shared<const FlowField>(*std::move(f));
  TruthSource src(truth);
  FixedController c({90.0, 1.0});
  Mission m = FarMission(0.5, 0, 40);
  m.u_max_mps = 1.0;
  auto r = Simulate(m, *truth, src, c);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->status, Status::kStranded);
  ASSERT_GE(r->track.size(), 2u);
  const auto& last = r->track.back();
  const auto& before = r->track[r->track.size() - 2];
  EXPECT_TRUE(truth->IsLandAt(last.lon_deg, last.lat_deg));
  EXPECT_FALSE(truth->IsLandAt(before.lon_deg, before.lat_deg));
  for (size_t k = 0; k + 1 < r->track.size(); ++k) {
    EXPECT_FALSE(truth->IsLandAt(r->track[k].lon_deg, r->track[k].lat_deg)) << k;
  }
}

class RecordingController : public Controller {
 public:
  std::string name() const override { return "recording"; }
  absl::Status OnForecast(const ForecastCycle& c, const Mission&) override {
    latest_issue_ = c.issue_unix_s;
    deliveries_.push_back({c.issue_unix_s, now_});
    return absl::OkStatus();
  }
  Control Decide(const VesselState& s, const Mission&) override {
    now_ = s.t_unix_s;
    // The newest cycle it knows of was issued at or before now.
    EXPECT_LE(latest_issue_, s.t_unix_s + 1e-6);
    decisions_.push_back({s.t_unix_s, latest_issue_});
    return Control{};
  }
  std::vector<std::pair<double, double>> deliveries_, decisions_;
  double latest_issue_ = -1, now_ = 0;
};

TEST(Simulator, ForecastsAreNotVisibleBeforeTheyAreIssued) {
  auto truth = Sampled(ZeroFlow(), -1, 1, -1, 1, 0.1, 80);
  TruthSource src(truth);
  RecordingController c;
  Mission m = FarMission(0, 0, 60);
  m.start_unix_s = kT0 + 3 * 3600 + 300;  // 03:05Z
  SimOptions o;
  o.forecast_hour_utc = 12;
  auto r = Simulate(m, *truth, src, c, o);
  ASSERT_TRUE(r.ok()) << r.status();
  // Issued 12Z the day before (in time for the start), then 12Z of days 1, 2 and 3.
  ASSERT_EQ(r->forecast_issues_seen.size(), 4u);
  EXPECT_DOUBLE_EQ(r->forecast_issues_seen[0], kT0 - 12 * 3600);
  for (int d = 1; d < 4; ++d) {
    EXPECT_DOUBLE_EQ(r->forecast_issues_seen[d], kT0 + 12 * 3600 + (d - 1) * 86400.0);
  }
  for (const auto& [t, issue] : c.decisions_) {
    EXPECT_LE(issue, t);
    EXPECT_LT(t - issue, 86400 + 600) << "a cycle was held back";
  }
  // The decision at 11:55Z still uses the previous day's cycle; the one at 12:05Z the new one.
  for (const auto& [t, issue] : c.decisions_) {
    if (std::abs(t - (kT0 + 11 * 3600 + 55 * 60)) < 1) {
      EXPECT_DOUBLE_EQ(issue, kT0 - 12 * 3600);
    }
    if (std::abs(t - (kT0 + 12 * 3600 + 5 * 60)) < 1) {
      EXPECT_DOUBLE_EQ(issue, kT0 + 12 * 3600);
    }
  }
}

// A source that lacks every cycle after the first hands back the first one again: it is
// delivered once, not replanned on every day.
class OnlyFirstCycle : public ForecastSource {
 public:
  explicit OnlyFirstCycle(std::shared_ptr<const FlowField> f) : f_(std::move(f)) {}
  absl::StatusOr<ForecastCycle> CycleIssuedAt(double issue) override {
    if (first_ < 0) first_ = issue;
    return ForecastCycle{"the-only-cycle", first_, f_};
  }

 private:
  std::shared_ptr<const FlowField> f_;
  double first_ = -1;
};

TEST(Simulator, ACycleAlreadyDeliveredIsNotDeliveredAgain) {
  auto truth = Sampled(ZeroFlow(), -1, 1, -1, 1, 0.1, 80);
  OnlyFirstCycle src(truth);
  RecordingController c;
  auto r = Simulate(FarMission(0, 0, 60), *truth, src, c);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(c.deliveries_.size(), 1u);
  ASSERT_EQ(r->forecast_issues_seen.size(), 1u);
  EXPECT_DOUBLE_EQ(r->forecast_issues_seen[0], kT0);
}

TEST(Controllers, StillWaterEveryControllerButFloatingReachesAFeasibleTarget) {
  auto truth = Sampled(ZeroFlow(), -1, 1, -1, 1, 0.05, 100);
  TruthSource src(truth);
  Mission m;
  m.start_lon_deg = -0.5;
  m.start_lat_deg = -0.3;
  m.start_unix_s = kT0;
  m.target = TargetDisk{0.4, 0.3, 10000};
  m.u_max_mps = 0.5;
  m.t_max_s = 90 * 3600;  // the straight line takes ~ (120 km - 10 km) / 0.5 m/s = 61 h
  const double straight_s =
      (GreatCircleDistanceM(-0.5, -0.3, 0.4, 0.3) - m.target.radius_m) / m.u_max_mps;
  NaiveController naive;
  MtrController mtr;
  FloatingController floating;
  for (Controller* c : std::initializer_list<Controller*>{&naive, &mtr}) {
    auto r = Simulate(m, *truth, src, *c);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->status, Status::kSuccess) << c->name();
    EXPECT_NEAR(r->arrival_unix_s - kT0, straight_s, 0.03 * straight_s) << c->name();
  }
  auto r = Simulate(m, *truth, src, floating);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, Status::kTimeout);
  EXPECT_EQ(mtr.replans(), 3);  // one solve per daily cycle: issued 0 h, 24 h, 48 h; arrival ~61 h
}

TEST(Controllers, InACurrentHighwayNaiveFailsWhereMtrSucceeds) {
  // Still water except an eastward 1 m/s "highway" between 0.2 and 0.4 N. The target is 2 deg
  // east: straight at 0.5 m/s takes ~118 h > T_max = 100 h; riding the highway takes ~70 h.
  auto truth = test::HighwayTruth();
  TruthSource src(truth);
  const Mission m = test::HighwayMission();
  NaiveController naive;
  SolverOptions weno3;  // as the evaluation runs it (WENO5 costs 1.7x, 12x more under ASan)
  weno3.scheme = SpatialScheme::kWeno3;
  MtrController mtr(weno3);
  auto rn = Simulate(m, *truth, src, naive);
  auto rm = Simulate(m, *truth, src, mtr);
  ASSERT_TRUE(rn.ok() && rm.ok());
  EXPECT_EQ(rn->status, Status::kTimeout);
  EXPECT_EQ(rm->status, Status::kSuccess);
  EXPECT_LT(rm->arrival_unix_s - kT0, 90 * 3600.0);
  // MTR went up into the highway.
  double max_lat = 0;
  for (const auto& p : rm->track) max_lat = std::max(max_lat, p.lat_deg);
  EXPECT_GT(max_lat, 0.2);
}

TEST(Simulator, SameInputsSameTrackAndPersistenceForecastHoldsTheIssueField) {
  auto truth =
      Sampled(UniformOscillatingFlow(0.2, 0.1, 0.1, 0.05, 12 * 3600.0, kT0), -2, 2, -2, 2, 0.1, 80);
  PersistenceSource src(truth, 120 * 3600.0);
  auto a = Simulate(FarMission(0, 0, 24), *truth, src, *std::make_unique<NaiveController>());
  auto b = Simulate(FarMission(0, 0, 24), *truth, src, *std::make_unique<NaiveController>());
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->track.size(), b->track.size());
  for (size_t k = 0; k < a->track.size(); ++k) {
    EXPECT_EQ(a->track[k].lon_deg, b->track[k].lon_deg);
    EXPECT_EQ(a->track[k].lat_deg, b->track[k].lat_deg);
  }
  auto p = PersistenceForecast(*truth, kT0 + 3 * 3600, 48 * 3600);
  ASSERT_TRUE(p.ok());
  Velocity at_issue, later, truth_at_issue;
  ASSERT_TRUE(truth->Sample(0.3, 0.3, kT0 + 3 * 3600, &truth_at_issue));
  ASSERT_TRUE(p->Sample(0.3, 0.3, kT0 + 3 * 3600, &at_issue));
  ASSERT_TRUE(p->Sample(0.3, 0.3, kT0 + 40 * 3600, &later));
  EXPECT_NEAR(at_issue.u_mps, truth_at_issue.u_mps, 1e-6);
  EXPECT_NEAR(at_issue.u_mps, 0.3, 1e-6);  // 0.2 + 0.1 sin(pi/2)
  EXPECT_EQ(later.u_mps, at_issue.u_mps);
  EXPECT_EQ(later.v_mps, at_issue.v_mps);
}

}  // namespace
}  // namespace hh::sim
