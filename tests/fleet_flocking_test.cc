// LISIC and the fleet baselines (issue 16 §1, §6): two vessels pushed apart below R_com / 2 and
// pulled together above it, with c1 against the closed-form slope of the potential; the
// hysteresis keeps an edge until R_com and re-adds it only below R_com - eps; the edge state
// expires after the gap; stale and duplicate input; c1 stays finite for any gradient; the
// reactive baseline's modes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "server/planning/fleet/flocking.h"
#include "server/planning/fleet/reactive.h"
#include "server/planning/geo/sphere.h"

namespace hh::fleet {
namespace {

constexpr double kT = 1.8e9;

// Two vessels on the equator, B `d_m` east of A, both with zero performance thrust.
std::vector<FleetVesselInput> Pair(double d_m, double thrust = 0) {
  double lon, lat;
  DestinationPoint(0, 0, 90, d_m, &lon, &lat);
  return {
      FleetVesselInput{.id = "a", .perf_thrust_fraction = thrust},
      FleetVesselInput{.id = "b", .lon_deg = lon, .lat_deg = lat, .perf_thrust_fraction = thrust}};
}

// The closed-form slope of the connected potential, per km: -kappa R (R - 2d) / (d (R - d))^2.
double Slope(double d_km, double r_km = 9, double kappa = 2) {
  return -kappa * r_km * (r_km - 2 * d_km) / std::pow(d_km * (r_km - d_km), 2);
}

TEST(Lisic, TwoVesselsArePushedApartBelowHalfRangeAndPulledTogetherAbove) {
  FlockingOptions o;
  for (double d_m : {500.0, 2000.0, 4000.0}) {
    auto ans = LisicHeadings(Pair(d_m), kT, o, nullptr);
    ASSERT_TRUE(ans.ok()) << ans.status();
    EXPECT_NEAR(ans->vessels[0].heading_deg, 270, 1e-6) << d_m;  // a steers west, away from b
    EXPECT_NEAR(ans->vessels[1].heading_deg, 90, 1e-6) << d_m;
    // u_perf = 0, rho = |u_perf| = 0: c1 = logistic(|psi'|), thrust = c1.
    const double a = std::fabs(Slope(d_m / 1000));
    EXPECT_NEAR(ans->vessels[0].c1, 1 / (1 + std::exp(-a)), 1e-9) << d_m;
    EXPECT_NEAR(ans->vessels[0].thrust_fraction, ans->vessels[0].c1, 1e-12);
  }
  for (double d_m : {5000.0, 7000.0, 8900.0}) {
    auto ans = LisicHeadings(Pair(d_m), kT, o, nullptr);
    ASSERT_TRUE(ans.ok()) << ans.status();
    EXPECT_NEAR(ans->vessels[0].heading_deg, 90, 1e-6) << d_m;  // towards b
    EXPECT_NEAR(ans->vessels[1].heading_deg, 270, 1e-6) << d_m;
    EXPECT_NEAR(ans->vessels[0].c1, 1 / (1 + std::exp(-Slope(d_m / 1000))), 1e-9) << d_m;
  }
  EXPECT_NEAR(ConnectedSlopePerKm(4500, o), 0.0, 1e-15);
  EXPECT_NEAR(ConnectedPotential(4500, o), 2 * 9 / (4.5 * 4.5), 1e-12);
  EXPECT_NEAR(DisconnectedPotential(9700, o), 1.0, 1e-12);  // sqrt(9.7 - 9 + 0.3)
  EXPECT_NEAR(DisconnectedSlopePerKm(9700, o), 0.5, 1e-12);
}

TEST(Lisic, FixedRhoSetsTheBlendAtHalfWhereTheGradientEqualsIt) {
  // c1 = e^a / (e^a + e^rho) = 1/2 at a = rho: the safety and performance controls then weigh
  // the same, so with u_perf due north at full thrust and u_safe due west the heading is 315.
  FlockingOptions o;
  o.rho = std::fabs(Slope(2.0));
  auto ans = LisicHeadings(Pair(2000, 1.0), kT, o, nullptr);
  ASSERT_TRUE(ans.ok()) << ans.status();
  EXPECT_NEAR(ans->vessels[0].c1, 0.5, 1e-9);
  EXPECT_NEAR(ans->vessels[0].heading_deg, 315, 1e-6);
  EXPECT_NEAR(ans->vessels[0].thrust_fraction, std::sqrt(0.5), 1e-9);
  EXPECT_EQ(ans->vessels[0].perf_heading_deg, 0);
  EXPECT_EQ(ans->vessels[0].perf_thrust_fraction, 1.0);
}

TEST(Lisic, HysteresisKeepsAnEdgeUntilRangeAndReAddsItOnlyBelowRangeMinusEps) {
  FlockingOptions o;
  o.rho = 0;
  EdgeState state;
  auto step = [&](double d_m, double t) {
    auto ans = LisicHeadings(Pair(d_m), t, o, &state);
    EXPECT_TRUE(ans.ok()) << ans.status();
    EXPECT_EQ(state.updated_unix_s, t);
    return state.connected.at({"a", "b"});
  };
  EXPECT_TRUE(step(8000, kT));
  EXPECT_TRUE(step(8950, kT + 600));    // in (R - eps, R): kept
  EXPECT_FALSE(step(9001, kT + 1200));  // at R: dropped
  EXPECT_FALSE(step(8800, kT + 1800));  // back in (R - eps, R): still disconnected
  // ... and pulled by the disconnected potential: |psi'| = 1 / (2 sqrt(8.8 - 9 + 0.3)).
  auto ans = LisicHeadings(Pair(8800), kT + 1800, o, &state);
  EXPECT_NEAR(ans->vessels[0].c1, 1 / (1 + std::exp(-1 / (2 * std::sqrt(0.1)))), 1e-9);
  EXPECT_NEAR(ans->vessels[0].heading_deg, 90, 1e-6);
  EXPECT_TRUE(ans->vessels[0].at_risk_with.empty());  // not connected: no connectivity risk
  EXPECT_TRUE(step(8690, kT + 2400));                 // below R - eps: connected again
  // A fresh pair at 8800 m starts connected (within radio range) and is then at risk.
  EdgeState none;
  auto fresh = LisicHeadings(Pair(8800), kT, o, &none);
  EXPECT_TRUE(none.connected.at({"a", "b"}));
  EXPECT_NEAR(fresh->vessels[0].c1, 1 / (1 + std::exp(-Slope(8.8))), 1e-9);
  EXPECT_EQ(fresh->vessels[0].at_risk_with, std::vector<std::string>{"b"});
  EXPECT_TRUE(NextEdgeState(true, true, 8999.9, o));
  EXPECT_FALSE(NextEdgeState(true, true, 9000, o));
  EXPECT_FALSE(NextEdgeState(true, false, 8700, o));
  EXPECT_TRUE(NextEdgeState(true, false, 8699.9, o));
  EXPECT_TRUE(NextEdgeState(false, false, 8999.9, o));
}

TEST(Lisic, EdgeStateExpiresAfterTheGapAndRejectsAnEarlierQuery) {
  FlockingOptions o;
  EdgeState state;
  ASSERT_TRUE(LisicHeadings(Pair(9500), kT, o, &state).ok());
  ASSERT_TRUE(LisicHeadings(Pair(8800), kT + 3600, o, &state).ok());
  EXPECT_FALSE(state.connected.at({"a", "b"}));  // within the gap: hysteresis holds
  EXPECT_EQ(LisicHeadings(Pair(8800), kT, o, &state).status().code(),
            absl::StatusCode::kInvalidArgument);
  ASSERT_TRUE(LisicHeadings(Pair(8800), kT + 3600 + o.edge_state_max_age_s + 1, o, &state).ok());
  EXPECT_TRUE(state.connected.at({"a", "b"}));  // expired: starts afresh within range
}

TEST(Lisic, StalePositionsAreFlaggedAndExcluded) {
  FlockingOptions o;
  std::vector<FleetVesselInput> v = Pair(2000);
  auto alone = LisicHeadings(v, kT, o, nullptr);
  // A third vessel 300 m from a, but with a position 4 h old (the limit is 3 h).
  FleetVesselInput stale{.id = "c",
                         .lon_deg = -0.0027,
                         .lat_deg = 0,
                         .perf_heading_deg = 45,
                         .perf_thrust_fraction = 0.7,
                         .position_age_s = 4 * 3600};
  v.push_back(stale);
  EdgeState state;
  state.updated_unix_s = kT - 60;
  state.connected[{"a", "c"}] = true;
  state.connected[{"gone", "a"}] = true;
  auto ans = LisicHeadings(v, kT, o, &state);
  ASSERT_TRUE(ans.ok()) << ans.status();
  EXPECT_EQ(ans->fresh_vessels, 2);
  EXPECT_EQ(ans->vessels[0].heading_deg, alone->vessels[0].heading_deg);
  EXPECT_EQ(ans->vessels[0].c1, alone->vessels[0].c1);
  EXPECT_TRUE(ans->vessels[2].stale);
  EXPECT_EQ(ans->vessels[2].c1, 0);
  EXPECT_EQ(ans->vessels[2].heading_deg, 45);
  EXPECT_EQ(ans->vessels[2].thrust_fraction, 0.7);
  EXPECT_EQ(ans->closest.a, "a");
  EXPECT_EQ(ans->closest.b, "b");
  // The stale vessel's pair is kept as it was; the pair of a vessel not in the fleet is dropped.
  EXPECT_TRUE(state.connected.at({"a", "c"}));
  EXPECT_EQ(state.connected.count({"gone", "a"}), 0u);
  EXPECT_EQ(state.connected.size(), 2u);
}

TEST(Lisic, BadInputIsAClearError) {
  FlockingOptions o;
  std::vector<FleetVesselInput> v = Pair(2000);
  v[1].id = "a";
  auto dup = LisicHeadings(v, kT, o, nullptr);
  EXPECT_EQ(dup.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(dup.status().message().find("'a' appears more than once"), std::string::npos);
  v = Pair(2000);
  v[0].lat_deg = 91;
  EXPECT_EQ(LisicHeadings(v, kT, o, nullptr).status().code(), absl::StatusCode::kInvalidArgument);
  v = Pair(2000);
  v[0].perf_thrust_fraction = 1.5;
  EXPECT_EQ(LisicHeadings(v, kT, o, nullptr).status().code(), absl::StatusCode::kInvalidArgument);
  v = Pair(2000);
  v[0].position_age_s = std::nan("");
  EXPECT_EQ(LisicHeadings(v, kT, o, nullptr).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(LisicHeadings({}, kT, o, nullptr).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(LisicHeadings(Pair(2000), std::nan(""), o, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
  FlockingOptions bad;
  bad.epsilon_m = 0;
  EXPECT_EQ(LisicHeadings(Pair(2000), kT, bad, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(Lisic, BlendWeightIsStableForAnyGradient) {
  EXPECT_EQ(BlendWeight(1e308, 1), 1.0);
  EXPECT_EQ(BlendWeight(std::numeric_limits<double>::infinity(), 1), 1.0);
  EXPECT_EQ(BlendWeight(1e4, 3), 1.0);  // e^1e4 overflows; the logistic does not
  EXPECT_EQ(BlendWeight(-1e4, 3), 0.0);
  EXPECT_DOUBLE_EQ(BlendWeight(2.5, 2.5), 0.5);
  for (double a : {0.0, 0.3, 1.0, 4.0, 20.0}) {
    const double direct = std::exp(a) / (std::exp(a) + std::exp(1.0));
    EXPECT_NEAR(BlendWeight(a, 1.0), direct, 1e-15) << a;
    EXPECT_NEAR(BlendWeight(1 + a, 1) + BlendWeight(1 - a, 1), 1.0, 1e-15) << a;
  }
  // Vessels 1 cm apart (clipped gradient) and on the same spot stay finite.
  for (double d : {0.01, 0.0}) {
    auto ans = LisicHeadings(Pair(d), kT, FlockingOptions{}, nullptr);
    ASSERT_TRUE(ans.ok());
    EXPECT_TRUE(std::isfinite(ans->vessels[0].heading_deg));
    EXPECT_EQ(ans->vessels[0].c1, 1.0);
    EXPECT_NEAR(std::fabs(ans->vessels[0].heading_deg - ans->vessels[1].heading_deg), 180, 1e-6);
    EXPECT_EQ(ans->vessels[0].at_risk_with, std::vector<std::string>{"b"});
  }
}

TEST(Lisic, LoneAndIsolatedVessels) {
  FlockingOptions o;
  auto lone = LisicHeadings(
      {FleetVesselInput{.id = "x", .perf_heading_deg = 30, .perf_thrust_fraction = 0.6}}, kT, o,
      nullptr);
  ASSERT_TRUE(lone.ok());
  EXPECT_EQ(lone->vessels[0].c1, 0);
  EXPECT_EQ(lone->vessels[0].heading_deg, 30);
  EXPECT_EQ(lone->vessels[0].thrust_fraction, 0.6);
  EXPECT_FALSE(lone->vessels[0].isolated);
  EXPECT_EQ(lone->components, 1);
  // a-b 150 m apart (at risk of collision), c 20 km away (isolated).
  std::vector<FleetVesselInput> v = Pair(150);
  double lon, lat;
  DestinationPoint(0, 0, 0, 20000, &lon, &lat);
  v.push_back(FleetVesselInput{.id = "c", .lon_deg = lon, .lat_deg = lat});
  auto ans = LisicHeadings(v, kT, o, nullptr);
  ASSERT_TRUE(ans.ok());
  EXPECT_TRUE(ans->vessels[2].isolated);
  EXPECT_FALSE(ans->vessels[0].isolated);
  EXPECT_EQ(ans->components, 2);
  EXPECT_EQ(ans->lambda2, 0.0);
  EXPECT_NEAR(ans->closest.distance_m, 150, 1e-6);
  EXPECT_EQ(ans->vessels[0].at_risk_with, std::vector<std::string>{"b"});
  // c is pulled towards a and b (south) by the disconnected potential.
  EXPECT_NEAR(ans->vessels[2].heading_deg, 180, 0.5);
}

TEST(Reactive, ModesFollowTheNearestNeighbourThresholds) {
  ReactiveOptions o;
  const double u_max = 0.5;  // k1 / u_max = 0.5 thrust
  // 1 km: repel (g <= -8800^2), not achieve: maintain = repulsion + u_perf (0 here).
  auto near = ReactiveHeadings(Pair(1000), u_max, o);
  ASSERT_TRUE(near.ok()) << near.status();
  EXPECT_EQ(near->vessels[0].mode, "maintain");
  EXPECT_NEAR(near->vessels[0].heading_deg, 270, 1e-6);
  EXPECT_NEAR(near->vessels[0].thrust_fraction, 0.5, 1e-12);
  // 5 km: neutral: go to goal with u_perf.
  auto mid = ReactiveHeadings(Pair(5000, 0.8), u_max, o);
  EXPECT_EQ(mid->vessels[0].mode, "go-to-goal");
  EXPECT_EQ(mid->vessels[0].thrust_fraction, 0.8);
  // 8.9 km: attract (g >= -2000^2) and maintain: towards b plus u_perf due north (0.8).
  auto far = ReactiveHeadings(Pair(8900, 0.8), u_max, o);
  EXPECT_EQ(far->vessels[0].mode, "maintain");
  EXPECT_NEAR(far->vessels[0].heading_deg, std::atan2(0.5, 0.8) * 180 / M_PI, 1e-6);
  EXPECT_NEAR(far->vessels[0].thrust_fraction, std::hypot(0.5, 0.8), 1e-9);
  // 9.5 km: achieve connectivity: towards b alone, u_perf ignored.
  auto gone = ReactiveHeadings(Pair(9500, 0.8), u_max, o);
  EXPECT_EQ(gone->vessels[0].mode, "achieve");
  EXPECT_NEAR(gone->vessels[0].heading_deg, 90, 1e-6);
  EXPECT_NEAR(gone->vessels[0].thrust_fraction, 0.5, 1e-12);
  EXPECT_EQ(gone->components, 2);
  // The threshold distances: sqrt(R^2 - delta^2).
  auto edge = ReactiveHeadings(Pair(std::sqrt(81e6 - 8800.0 * 8800) - 1), u_max, o);
  EXPECT_NEAR(edge->vessels[0].heading_deg, 270, 1e-6);
  auto inside = ReactiveHeadings(Pair(std::sqrt(81e6 - 8800.0 * 8800) + 1), u_max, o);
  EXPECT_EQ(inside->vessels[0].mode, "go-to-goal");
}

TEST(Reactive, TwoNearestNeighboursCountAndUncoordinatedKeepsUPerf) {
  // a at the origin, b 1 km east (repel), c 8.9 km north (attract), d 30 km away (ignored).
  double be, bn, ce, cn, de, dn;
  DestinationPoint(0, 0, 90, 1000, &be, &bn);
  DestinationPoint(0, 0, 0, 8900, &ce, &cn);
  DestinationPoint(0, 0, 225, 30000, &de, &dn);
  std::vector<FleetVesselInput> v = {{.id = "a"},
                                     {.id = "b", .lon_deg = be, .lat_deg = bn},
                                     {.id = "c", .lon_deg = ce, .lat_deg = cn},
                                     {.id = "d", .lon_deg = de, .lat_deg = dn}};
  auto ans = ReactiveHeadings(v, 0.25, ReactiveOptions{});  // k1 / u_max = 1
  ASSERT_TRUE(ans.ok());
  EXPECT_EQ(ans->vessels[0].mode, "maintain");
  EXPECT_NEAR(ans->vessels[0].heading_deg, 315, 1e-3);  // west (from b) + north (to c)
  EXPECT_EQ(ans->vessels[0].thrust_fraction, 1.0);      // sqrt(2) clipped
  auto un = UncoordinatedHeadings(v, 9000, 3600);
  ASSERT_TRUE(un.ok());
  for (const auto& a : un->vessels) EXPECT_EQ(a.thrust_fraction, 0);
  EXPECT_EQ(un->components, 2);
  EXPECT_TRUE(un->vessels[3].isolated);
  EXPECT_EQ(ReactiveHeadings(v, 0, ReactiveOptions{}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace hh::fleet
