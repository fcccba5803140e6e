// Heading controllers (issue 5 §2): HJ + waypoint tracking and the classic fixed-terminal-time HJ
// closed loop, against closed forms on the sphere: straight-line time in still water, the
// constant-current time-to-reach, the crab angle of the vector triangle; a current highway where
// naive-to-target times out and both succeed; re-planning when the forecast was wrong; the factory;
// the constant control.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/sim/controller_factory.h"
#include "server/sim/controllers.h"
#include "server/sim/simulator.h"
#include "tests/sim_test_util.h"
#include "tests/test_util.h"

namespace hh::sim {
namespace {

using test::kT0;
using test::Sampled;

// The controllers' behaviour here does not hinge on the nested TTR caps (hj_nested_caps_test has
// them), which cost up to 2.5x per solve on these small boxes.
SolverOptions Fast() {
  SolverOptions o;
  o.nested_ttr_caps = false;
  o.scheme = SpatialScheme::kWeno3;
  o.time_scheme = TimeScheme::kRk3;
  o.output_interval_s = 1800;
  return o;
}

ControllerConfig FastConfig() {
  ControllerConfig c;
  c.solver = Fast();
  return c;
}

// Still water on a 2 x 2 deg box near 25 N; the target 80 km away at bearing 50 deg.
struct StillWater {
  StillWater() {
    truth = Sampled(ZeroFlow(), -1, 1, 24, 26, 0.05, 100);
    m.start_lon_deg = -0.4;
    m.start_lat_deg = 24.7;
    m.start_unix_s = kT0;
    DestinationPoint(m.start_lon_deg, m.start_lat_deg, 50, 80000, &m.target.lon_deg,
                     &m.target.lat_deg);
    m.target.radius_m = 10000;
    m.u_max_mps = 0.5;
    m.t_max_s = 60 * 3600;
    edge_m =
        GreatCircleDistanceM(m.start_lon_deg, m.start_lat_deg, m.target.lon_deg, m.target.lat_deg) -
        m.target.radius_m;
    straight_s = edge_m / m.u_max_mps;  // 70 km at 0.5 m/s: 38.9 h
  }
  std::shared_ptr<const FlowField> truth;
  Mission m;
  double edge_m = 0, straight_s = 0;
};

// Uniform 0.3 m/s east on the same box; the target (10 km) 80 km due north of the start, u_max
// 0.5 m/s: the constant-current TTR is the optimum (crab into the current).
struct CrossCurrent {
  CrossCurrent() {
    truth = Sampled(UniformFlow(0.3, 0), -1, 1, 24, 26, 0.05, 100);
    m.start_lon_deg = -0.2;
    m.start_lat_deg = 24.6;
    m.start_unix_s = kT0;
    DestinationPoint(m.start_lon_deg, m.start_lat_deg, 0, 80000, &m.target.lon_deg,
                     &m.target.lat_deg);
    m.target.radius_m = 10000;
    m.u_max_mps = 0.5;
  }
  std::shared_ptr<const FlowField> truth;
  Mission m;
};

double PathLengthM(const std::vector<Waypoint>& p) {
  double len = 0;
  for (size_t k = 1; k < p.size(); ++k) {
    len += GreatCircleDistanceM(p[k - 1].lon_deg, p[k - 1].lat_deg, p[k].lon_deg, p[k].lat_deg);
  }
  return len;
}

TEST(CrabHeading, GroundVelocityPointsAtTheBearing) {
  // Closed form: 0.3 m/s east, 0.5 m/s thrust, due north: sin(crab) = -0.3 / 0.5.
  auto h = CrabHeadingDeg(0, 0.3, 0, 0.5);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(*h, 360 - std::asin(0.6) * kRadToDeg, 1e-9);
  // Any current slower than the thrust is feasible for every bearing; the ground velocity
  // c + u points along the bearing and the thrust has magnitude u_max by construction.
  const double currents[][2] = {{0.3, 0}, {0.2, -0.35}, {-0.1, 0.4}, {0, 0}, {-0.45, -0.1}};
  for (const auto& c : currents) {
    for (double b = 0; b < 360; b += 7.5) {
      auto hd = CrabHeadingDeg(b, c[0], c[1], 0.5);
      ASSERT_TRUE(hd.has_value()) << b;
      const double ge = c[0] + 0.5 * std::sin(*hd * kDegToRad);
      const double gn = c[1] + 0.5 * std::cos(*hd * kDegToRad);
      EXPECT_GT(std::hypot(ge, gn), 0);
      EXPECT_LT(test::AngleDiffDeg(std::atan2(ge, gn) * kRadToDeg, b), 1e-6)
          << b << " " << c[0] << "," << c[1];
    }
  }
  // A cross-current above the thrust, or a head current the thrust cannot stem: no solution.
  EXPECT_FALSE(CrabHeadingDeg(0, 0.6, 0, 0.5).has_value());
  EXPECT_FALSE(CrabHeadingDeg(0, 0, -0.8, 0.5).has_value());
  EXPECT_FALSE(CrabHeadingDeg(90, 0.1, 0, 0).has_value());
  // A following current faster than the thrust still works (ground speed > 0).
  auto fast = CrabHeadingDeg(90, 0.8, 0.2, 0.5);
  ASSERT_TRUE(fast.has_value());
  const double gn = 0.2 + 0.5 * std::cos(*fast * kDegToRad);
  EXPECT_NEAR(gn, 0, 1e-12);
}

TEST(ConstantController, HoldsItsControlAndInStillWaterCoversThrustTimesSpeed) {
  StillWater w;
  ConstantController c(Control{90, 0.5});
  EXPECT_EQ(c.name(), "constant");
  for (const VesselState& s : {VesselState{-0.4, 24.7, kT0}, VesselState{0.3, 25.5, kT0 + 1e5}}) {
    const Control got = c.Decide(s, w.m);
    EXPECT_EQ(got.heading_deg, 90);
    EXPECT_EQ(got.thrust_fraction, 0.5);
  }
  // Due east at 0.5 * 0.5 m/s for 10 h, towards a target it never reaches: 9 km along 24.7 N.
  Mission m = w.m;
  m.target = TargetDisk{m.start_lon_deg + 180, -m.start_lat_deg, 1.0};
  m.t_max_s = 10 * 3600;
  TruthSource src(w.truth);
  auto r = Simulate(m, *w.truth, src, c);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->status, Status::kTimeout);
  const TrackSample& end = r->track.back();
  EXPECT_NEAR(end.lat_deg, m.start_lat_deg, 1e-6);
  EXPECT_GT(end.lon_deg, m.start_lon_deg);
  EXPECT_NEAR(GreatCircleDistanceM(m.start_lon_deg, m.start_lat_deg, end.lon_deg, end.lat_deg),
              0.25 * 10 * 3600, 0.005 * 9000);
}

TEST(Controllers, StillWaterWaypointAndClassicArriveInStraightLineTime) {
  StillWater w;
  TruthSource src(w.truth);
  for (const char* name : {"waypoint", "classic"}) {
    auto c = MakeController(name, FastConfig());
    ASSERT_TRUE(c.ok()) << c.status();
    auto r = Simulate(w.m, *w.truth, src, **c);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->status, Status::kSuccess) << name;
    EXPECT_NEAR(r->arrival_unix_s - kT0, w.straight_s, 0.03 * w.straight_s) << name;
    // Daily cycles at 0 h and 24 h; arrival ~39 h.
    EXPECT_EQ(r->forecast_issues_seen.size(), 2u);
  }
}

TEST(Controllers, UniformCrossCurrentWaypointAndClassicCrabNaiveIsLate) {
  // 0.3 m/s east everywhere, target 80 km due north, u_max 0.5: the optimum is the constant-
  // current time-to-reach (crab into the current); naive aims at the centre and is swept east.
  CrossCurrent w;
  auto truth = w.truth;
  TruthSource src(truth);
  Mission m = w.m;
  m.t_max_s = 90 * 3600;
  const double ttr = test::ConstantCurrentTtr(0, 80000, 10000, 0.5, 0.3, 0);
  ASSERT_GT(ttr, 0);
  for (const char* name : {"waypoint", "classic"}) {
    auto c = MakeController(name, FastConfig());
    ASSERT_TRUE(c.ok());
    auto r = Simulate(m, *truth, src, **c);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->status, Status::kSuccess) << name;
    EXPECT_NEAR(r->arrival_unix_s - kT0, ttr, 0.03 * ttr) << name;
  }
  NaiveController naive;
  auto rn = Simulate(m, *truth, src, naive);
  ASSERT_TRUE(rn.ok());
  ASSERT_EQ(rn->status, Status::kSuccess);
  EXPECT_GT(rn->arrival_unix_s - kT0, 1.1 * ttr);
}

TEST(Controllers, InACurrentHighwayNaiveFailsWhereWaypointAndClassicSucceed) {
  // As in sim_simulator_test: an eastward 1 m/s highway between 0.2 and 0.4 N, the target 2 deg
  // east: straight at 0.5 m/s takes ~118 h > T_max = 100 h; riding the highway takes ~70 h.
  auto truth = test::HighwayTruth();
  TruthSource src(truth);
  const Mission m = test::HighwayMission();
  NaiveController naive;
  auto rn = Simulate(m, *truth, src, naive);
  ASSERT_TRUE(rn.ok());
  EXPECT_EQ(rn->status, Status::kTimeout);
  WaypointController waypoint(Fast());
  ClassicHjController classic(Fast());
  for (Controller* c : std::initializer_list<Controller*>{&waypoint, &classic}) {
    auto r = Simulate(m, *truth, src, *c);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->status, Status::kSuccess) << c->name();
    EXPECT_LT(r->arrival_unix_s - kT0, 90 * 3600.0) << c->name();
    double max_lat = 0;
    for (const auto& p : r->track) max_lat = std::max(max_lat, p.lat_deg);
    EXPECT_GT(max_lat, 0.2) << c->name();  // it rode the highway
  }
  EXPECT_EQ(waypoint.solves(), 3);  // one per daily cycle (0, 24, 48 h)
  EXPECT_EQ(classic.solves(), 2 * classic.plans());
  EXPECT_GE(classic.plans(), 3);
}

TEST(ClassicHj, EarliestArrivalAndFixedTimeValueInStillWater) {
  StillWater w;
  TruthSource src(w.truth);
  auto cycle = src.CycleIssuedAt(kT0);
  ASSERT_TRUE(cycle.ok());
  ClassicHjController c(Fast());
  ASSERT_TRUE(c.OnForecast(*cycle, w.m).ok());
  EXPECT_EQ(c.solves(), 2);
  // (a) T* = the straight-line time.
  const double t_star = c.planned_arrival_unix_s();
  EXPECT_NEAR(t_star - kT0, w.straight_s, 0.03 * w.straight_s);
  // (b) The fixed-terminal-time value function spans now .. T*; at T* it is the signed distance.
  const ValueFunction* vf = c.fixed_time_value();
  ASSERT_NE(vf, nullptr);
  EXPECT_EQ(vf->meta().kind, "running-cost");
  EXPECT_DOUBLE_EQ(vf->t_start(), kT0);
  EXPECT_DOUBLE_EQ(vf->t_end(), t_star);
  // Still water: J(x, t) = max(0, |x - c| - u_max (T* - t)) - r. At T* the zero level is the
  // disk's edge: negative at the centre (bilinear on the cone's tip is within a cell of -r),
  // positive a radius outside the edge.
  const TargetDisk& t = w.m.target;
  const double cell_m = 0.05 * kDegToRad * kEarthRadiusM;
  EXPECT_LT(vf->ValueAt(t.lon_deg, t.lat_deg, t_star), -t.radius_m + cell_m);
  double out_lon, out_lat;
  DestinationPoint(t.lon_deg, t.lat_deg, 230, 2 * t.radius_m, &out_lon, &out_lat);
  EXPECT_NEAR(vf->ValueAt(out_lon, out_lat, t_star), t.radius_m, 0.1 * t.radius_m);
  EXPECT_NEAR(vf->ValueAt(w.m.start_lon_deg, w.m.start_lat_deg, t_star), w.edge_m, 200);
  // Backward in time the start's value falls at u_max to zero at now (T* is its earliest
  // arrival); the centre stays at -r.
  EXPECT_NEAR(vf->ValueAt(w.m.start_lon_deg, w.m.start_lat_deg, kT0), 0, 0.03 * w.edge_m);
  const double mid_t = kT0 + 0.5 * (t_star - kT0);
  EXPECT_NEAR(vf->ValueAt(w.m.start_lon_deg, w.m.start_lat_deg, mid_t),
              w.edge_m - w.m.u_max_mps * (t_star - mid_t), 0.03 * w.edge_m);
  EXPECT_LT(vf->ValueAt(t.lon_deg, t.lat_deg, kT0), -t.radius_m + cell_m);
  // The heading at the start is the great-circle bearing to the target.
  Control first = c.Decide(VesselState{w.m.start_lon_deg, w.m.start_lat_deg, kT0}, w.m);
  EXPECT_LT(test::AngleDiffDeg(first.heading_deg, 50), 2.0) << first.heading_deg;
  EXPECT_EQ(first.thrust_fraction, 1.0);
}

TEST(ClassicHj, ReplansWhenTheForecastWasWrong) {
  // The forecast says still water; the truth has a 0.1 m/s head current (target due east):
  // ground speed 0.4 instead of 0.5, so the vessel misses every T* and re-plans.
  auto forecast = Sampled(ZeroFlow(), -1, 1, 24, 26, 0.05, 100);
  auto truth = Sampled(UniformFlow(-0.1, 0), -1, 1, 24, 26, 0.05, 100);
  TruthSource src(forecast);
  Mission m;
  m.start_lon_deg = -0.5;
  m.start_lat_deg = 25;
  m.start_unix_s = kT0;
  DestinationPoint(m.start_lon_deg, m.start_lat_deg, 90, 80000, &m.target.lon_deg,
                   &m.target.lat_deg);
  m.target.radius_m = 10000;
  m.u_max_mps = 0.5;
  m.t_max_s = 80 * 3600;
  SimOptions o;
  o.forecast_interval_s = 7 * 86400.0;  // one cycle: every later plan is a re-plan
  ClassicHjController c(Fast());
  auto r = Simulate(m, *truth, src, c, o);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->status, Status::kSuccess);
  EXPECT_EQ(r->forecast_issues_seen.size(), 1u);
  const double actual_s = 70000 / 0.4;  // 48.6 h, against 38.9 h planned at the start
  EXPECT_NEAR(r->arrival_unix_s - kT0, actual_s, 0.03 * actual_s);
  // T*1 = 70 km / 0.5 = 38.9 h is missed (56 km made good, 14 km left), so is the re-plan's
  // T*2 = 38.9 h + 14 km / 0.5 = 46.7 h (2.8 km left): at least three plans, T* >= 46.7 h.
  EXPECT_GE(c.plans(), 3);
  EXPECT_EQ(c.solves(), 2 * c.plans());
  EXPECT_GT(c.planned_arrival_unix_s() - kT0, 46 * 3600.0);
}

TEST(Waypoint, StillWaterPathIsTheGreatCircleIntoTheTarget) {
  StillWater w;
  TruthSource src(w.truth);
  auto cycle = src.CycleIssuedAt(kT0);
  ASSERT_TRUE(cycle.ok());
  WaypointController c(Fast());
  ASSERT_TRUE(c.OnForecast(*cycle, w.m).ok());
  EXPECT_EQ(c.solves(), 1);
  const auto& p = c.waypoints();
  ASSERT_GE(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p.front().lon_deg, w.m.start_lon_deg);
  EXPECT_DOUBLE_EQ(p.front().lat_deg, w.m.start_lat_deg);
  EXPECT_DOUBLE_EQ(p.front().t_unix_s, kT0);
  const TargetDisk& t = w.m.target;
  EXPECT_LE(GreatCircleDistanceM(p.back().lon_deg, p.back().lat_deg, t.lon_deg, t.lat_deg),
            t.radius_m);
  EXPECT_NEAR(PathLengthM(p), w.edge_m, 0.02 * w.edge_m);
  EXPECT_NEAR(p.back().t_unix_s - kT0, w.straight_s, 0.03 * w.straight_s);
  // Steering in still water: straight at the path, full thrust.
  Control first = c.Decide(VesselState{w.m.start_lon_deg, w.m.start_lat_deg, kT0}, w.m);
  EXPECT_LT(test::AngleDiffDeg(first.heading_deg, 50), 2.0) << first.heading_deg;
  EXPECT_EQ(first.thrust_fraction, 1.0);
}

TEST(Waypoint, SteersThroughAKnownCurrentAtTheLookaheadPoint) {
  // Uniform 0.3 m/s east, target 80 km due north. In a constant current the optimal thrust is
  // constant and points from the drifted start x0 + c T to the target centre (T = the constant-
  // current TTR); the path is the straight ground line, so steering at its lookahead point
  // through the known current must give that thrust heading.
  CrossCurrent w;
  auto truth = w.truth;
  TruthSource src(truth);
  Mission m = w.m;
  auto cycle = src.CycleIssuedAt(kT0);
  ASSERT_TRUE(cycle.ok());
  WaypointController c(Fast(), 3 * 3600.0);
  ASSERT_TRUE(c.OnForecast(*cycle, m).ok());
  const Control u = c.Decide(VesselState{m.start_lon_deg, m.start_lat_deg, kT0}, m);
  const double ttr = test::ConstantCurrentTtr(0, 80000, 10000, 0.5, 0.3, 0);
  const double optimal_deg = std::atan2(-0.3 * ttr, 80000) * kRadToDeg;  // ~ -32.5
  EXPECT_LT(test::AngleDiffDeg(u.heading_deg, optimal_deg), 1.0) << u.heading_deg;
  // Not the naive heading (due north) nor the centre-line crab asin(-0.3 / 0.5) = -36.9.
  EXPECT_GT(test::AngleDiffDeg(u.heading_deg, 0), 25);
  EXPECT_GT(test::AngleDiffDeg(u.heading_deg, -std::asin(0.6) * kRadToDeg), 3);
  EXPECT_EQ(u.thrust_fraction, 1.0);
  // The planned path ends inside the target at about the constant-current TTR, and is the
  // straight ground line: every waypoint is on the bearing from the start to its end.
  const auto& p = c.waypoints();
  ASSERT_GE(p.size(), 8u);
  EXPECT_LE(
      GreatCircleDistanceM(p.back().lon_deg, p.back().lat_deg, m.target.lon_deg, m.target.lat_deg),
      m.target.radius_m);
  EXPECT_NEAR(p.back().t_unix_s - kT0, ttr, 0.03 * ttr);
  const double line =
      InitialBearingDeg(p.front().lon_deg, p.front().lat_deg, p.back().lon_deg, p.back().lat_deg);
  for (size_t k = p.size() / 4; k < p.size(); k += p.size() / 4) {
    const double b =
        InitialBearingDeg(p.front().lon_deg, p.front().lat_deg, p[k].lon_deg, p[k].lat_deg);
    EXPECT_LT(test::AngleDiffDeg(b, line), 1.0) << k;
  }
  // Before a plan exists it falls back to naive.
  WaypointController fresh(Fast());
  const Control n = fresh.Decide(VesselState{m.start_lon_deg, m.start_lat_deg, kT0}, m);
  EXPECT_NEAR(n.heading_deg,
              NaiveController().Decide({m.start_lon_deg, m.start_lat_deg, kT0}, m).heading_deg,
              1e-12);
}

TEST(ControllerFactory, EveryNameConstructsAndUnknownIsInvalid) {
  for (const std::string& name : ControllerNames()) {
    auto c = MakeController(name);
    ASSERT_TRUE(c.ok()) << name << ": " << c.status();
    ASSERT_NE(*c, nullptr);
    EXPECT_EQ((*c)->name(), name);
  }
  EXPECT_EQ(ControllerNames().size(), 5u);
  auto bad = MakeController("dijkstra");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("waypoint"), std::string::npos);
}

TEST(SolveCache, ControllersOfOneMissionShareSolvesWithIdenticalTracks) {
  // The highway mission under mtr, waypoint and classic, with and without one shared cache:
  // the tracks are bit-identical, and each daily arrival is solved once for all three.
  auto truth = test::HighwayTruth();
  TruthSource src(truth);
  const Mission m = test::HighwayMission();
  ControllerConfig shared = FastConfig();
  shared.cache = std::make_shared<SolveCache>();
  int arrivals = 0;
  for (const char* name : {"mtr", "waypoint", "classic"}) {
    auto plain = MakeController(name, FastConfig());
    auto cached = MakeController(name, shared);
    ASSERT_TRUE(plain.ok() && cached.ok());
    auto a = Simulate(m, *truth, src, **plain);
    auto b = Simulate(m, *truth, src, **cached);
    ASSERT_TRUE(a.ok() && b.ok());
    ASSERT_EQ(a->track.size(), b->track.size()) << name;
    for (size_t k = 0; k < a->track.size(); ++k) {
      ASSERT_EQ(a->track[k].lon_deg, b->track[k].lon_deg) << name << " step " << k;
      ASSERT_EQ(a->track[k].lat_deg, b->track[k].lat_deg) << name << " step " << k;
    }
    arrivals = static_cast<int>(a->forecast_issues_seen.size());
  }
  ASSERT_GE(arrivals, 3);
  // mtr solved every arrival (misses); waypoint and classic's first solves of those arrivals hit.
  EXPECT_GE(shared.cache->hits(), 2 * arrivals);
  EXPECT_LE(shared.cache->misses(), arrivals + 8);
}

}  // namespace
}  // namespace hh::sim
