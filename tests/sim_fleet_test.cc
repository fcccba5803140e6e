// Multi-vessel closed loop (issue 16 §6): in still water with performance headings pointing
// apart, LISIC keeps the fleet connected and the uncoordinated baseline does not; on a collision
// course LISIC keeps the pair apart and uncoordinated does not; arrivals end the run; bad fleets
// are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/sim/controllers.h"
#include "server/sim/fleet_sim.h"
#include "tests/sim_test_util.h"
#include "tests/test_util.h"

namespace hh::sim {
namespace {

using test::kT0;

std::shared_ptr<const FlowField> StillWater() {
  return test::Sampled(UniformFlow(0, 0), -2, 2, -2, 2, 0.1, 60);
}

struct Fleet {
  std::vector<Mission> missions;
  std::vector<std::unique_ptr<Controller>> owned;
  std::vector<Controller*> policies;
};

// n vessels on a ring of radius_m around (0, 0), each steering `outward` (away from the centre)
// or inward at full thrust; the target is far away (never reached).
Fleet Ring(int n, double radius_m, bool outward, double hours) {
  Fleet f;
  for (int k = 0; k < n; ++k) {
    const double bearing = 360.0 * k / n;
    Mission m;
    DestinationPoint(0, 0, bearing, radius_m, &m.start_lon_deg, &m.start_lat_deg);
    m.start_unix_s = kT0;
    m.target = TargetDisk{1.9, 1.9, 1000};
    m.u_max_mps = 0.2;
    m.t_max_s = hours * 3600;
    f.missions.push_back(m);
    f.owned.push_back(std::make_unique<ConstantController>(
        Control{NormalizeBearingDeg(outward ? bearing : bearing + 180), 1.0}));
    f.policies.push_back(f.owned.back().get());
  }
  return f;
}

absl::StatusOr<FleetSimResult> RunFleet(const Fleet& f, Coordination c,
                                        std::shared_ptr<const FlowField> truth = StillWater()) {
  TruthSource src(truth);
  FleetSimOptions o;
  o.coordination = c;
  return SimulateFleet(f.missions, *truth, src, f.policies, o);
}

TEST(FleetSim, LisicKeepsAFleetSteeringApartConnectedAndUncoordinatedDoesNot) {
  // Six vessels 3 km from the centre (all pairs within 6 km), steering outward at 0.2 m/s for
  // 24 h: alone they end 20 km from the centre, far out of radio range of each other.
  Fleet f = Ring(6, 3000, /*outward=*/true, 24);
  auto un = RunFleet(f, Coordination::kUncoordinated);
  ASSERT_TRUE(un.ok()) << un.status();
  EXPECT_TRUE(un->disconnected);
  EXPECT_EQ(un->lambda2_min, 0.0);
  EXPECT_EQ(un->steps.back().isolated, 6);
  EXPECT_GT(un->ipm, 1.0);  // most of the day with every vessel isolated
  EXPECT_EQ(un->vessels[0].status, Status::kTimeout);
  EXPECT_NEAR(GreatCircleDistanceM(0, 0, un->vessels[0].track.back().lon_deg,
                                   un->vessels[0].track.back().lat_deg),
              3000 + 0.2 * 24 * 3600, 1.0);

  Fleet g = Ring(6, 3000, true, 24);
  auto li = RunFleet(g, Coordination::kLisic);
  ASSERT_TRUE(li.ok()) << li.status();
  EXPECT_FALSE(li->disconnected);
  EXPECT_FALSE(li->collision);
  EXPECT_GT(li->lambda2_min, 0.0);
  EXPECT_EQ(li->ipm, 0.0);
  for (const FleetStep& s : li->steps) {
    ASSERT_EQ(s.components, 1) << (s.t_unix_s - kT0) / 3600 << " h";
    ASSERT_GT(s.min_pair_m, 100);
  }
  EXPECT_EQ(li->steps.size(), 24u * 6 + 1);  // every 600 s step and the end
  EXPECT_DOUBLE_EQ(li->end_unix_s, kT0 + 24 * 3600);
}

TEST(FleetSim, LisicAvoidsTheCollisionThatUncoordinatedHas) {
  // Two vessels 5 km apart steering at each other (head on): without coordination they pass
  // through each other (sampled 40 m apart at the crossing); LISIC's repulsion holds them off.
  Fleet f = Ring(2, 2500, /*outward=*/false, 10);
  auto un = RunFleet(f, Coordination::kUncoordinated);
  ASSERT_TRUE(un.ok()) << un.status();
  EXPECT_TRUE(un->collision);
  EXPECT_LT(un->min_pair_m, 100);
  Fleet g = Ring(2, 2500, false, 10);
  auto li = RunFleet(g, Coordination::kLisic);
  ASSERT_TRUE(li.ok()) << li.status();
  EXPECT_FALSE(li->collision);
  EXPECT_GT(li->min_pair_m, 1000);  // |psi'| = rho = 1 near 1.3 km: the blend's balance point
  EXPECT_FALSE(li->disconnected);
  auto re = RunFleet(g, Coordination::kReactive);
  ASSERT_TRUE(re.ok()) << re.status();
  EXPECT_FALSE(re->collision);  // repelled below 1887 m
}

TEST(FleetSim, ArrivalsEndTheRunAndTheFlockCentreDistanceIsRecorded) {
  // Two vessels 1 km apart, 10 km south of a 1 km target's centre and 0.0045 deg (x = 500 m) off
  // its axis, steering north at 0.2 m/s: both enter the disk after
  // (10 km - sqrt(1 km^2 - x^2)) / 0.2 m/s.
  Fleet f;
  for (double dlon : {-0.0045, 0.0045}) {
    Mission m;
    m.start_lon_deg = dlon;
    m.start_lat_deg = 0;
    m.start_unix_s = kT0;
    DestinationPoint(0, 0, 0, 10000, &m.target.lon_deg, &m.target.lat_deg);
    m.target.lon_deg = 0;
    m.target.radius_m = 1000;
    m.u_max_mps = 0.2;
    m.t_max_s = 30 * 3600;
    f.missions.push_back(m);
    f.owned.push_back(std::make_unique<ConstantController>(Control{0, 1}));
    f.policies.push_back(f.owned.back().get());
  }
  auto r = RunFleet(f, Coordination::kUncoordinated);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->arrived, 2);
  for (const Result& v : r->vessels) {
    EXPECT_EQ(v.status, Status::kSuccess);
    const double x = 0.0045 * kDegToRad * kEarthRadiusM;
    EXPECT_NEAR(v.arrival_unix_s - kT0, (10000 - std::sqrt(1e6 - x * x)) / 0.2, 5.0);
  }
  EXPECT_LT(r->end_unix_s, kT0 + 13 * 3600);
  EXPECT_NEAR(r->steps[0].centre_to_target_m, 9000, 1.0);
  EXPECT_EQ(r->d_min_m, 0.0);
  EXPECT_FALSE(r->disconnected);
}

TEST(FleetSim, AnArrivedVesselFloatsInTheFleet) {
  // Vessel 0 starts 3.1 km north of vessel 1, both steering north at 0.2 m/s: 0 arrives about
  // 4.3 h earlier, then has no performance thrust left and floats (in still water: stays where it
  // entered the target) while 1 keeps going.
  Fleet f;
  for (double lat_m : {3100.0, 0.0}) {
    Mission m;
    DestinationPoint(0, 0, 0, lat_m, &m.start_lon_deg, &m.start_lat_deg);
    m.start_unix_s = kT0;
    DestinationPoint(0, 0, 0, 10000, &m.target.lon_deg, &m.target.lat_deg);
    m.target.radius_m = 1000;
    m.u_max_mps = 0.2;
    m.t_max_s = 30 * 3600;
    f.missions.push_back(m);
    f.owned.push_back(std::make_unique<ConstantController>(Control{0, 1}));
    f.policies.push_back(f.owned.back().get());
  }
  auto r = RunFleet(f, Coordination::kUncoordinated);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->arrived, 2);
  const Result& first = r->vessels[0];
  EXPECT_NEAR(first.arrival_unix_s - kT0, 5900 / 0.2, 5.0);
  EXPECT_NEAR(r->vessels[1].arrival_unix_s - kT0, 9000 / 0.2, 5.0);
  int held = 0;
  const TrackSample* entered = nullptr;
  for (const TrackSample& s : first.track) {
    if (s.t_unix_s < first.arrival_unix_s) continue;
    if (entered == nullptr) entered = &s;
    EXPECT_EQ(s.lat_deg, entered->lat_deg);
    EXPECT_EQ(s.control.thrust_fraction, 0);
    ++held;
  }
  EXPECT_GT(held, 20);  // 4 h of 600 s steps
  // Vessel 1 ends in the target, within one step (120 m) past its edge.
  const double end_m = r->vessels[1].track.back().lat_deg * kDegToRad * kEarthRadiusM;
  EXPECT_GE(end_m, 9000 - 1);
  EXPECT_LE(end_m, 9000 + 0.2 * 600 + 1);
}

TEST(FleetSim, BadFleetsAreRefused) {
  Fleet f = Ring(3, 2000, true, 5);
  f.missions[1].start_unix_s += 600;
  EXPECT_EQ(RunFleet(f, Coordination::kLisic).status().code(), absl::StatusCode::kInvalidArgument);
  Fleet g = Ring(3, 2000, true, 5);
  g.policies.pop_back();
  EXPECT_EQ(RunFleet(g, Coordination::kLisic).status().code(), absl::StatusCode::kInvalidArgument);
  Fleet h = Ring(3, 2000, true, 5);
  h.missions[2].start_lon_deg = 50;
  EXPECT_EQ(RunFleet(h, Coordination::kLisic).status().code(), absl::StatusCode::kOutOfRange);
  EXPECT_EQ(ParseCoordination("flock").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(*ParseCoordination("reactive"), Coordination::kReactive);
}

}  // namespace
}  // namespace hh::sim
