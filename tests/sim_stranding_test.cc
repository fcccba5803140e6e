// Stranding risk (server/sim/stranding.h): a known probability, the forecast track's time to
// strand against the closed form, policies, a start on land, the nearest obstacle against brute
// force on the sphere, and the point perturbation against PerturbFlow's field.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "server/planning/geo/sphere.h"
#include "server/sim/ensemble.h"
#include "server/sim/stranding.h"
#include "server/sim/synth/random.h"

namespace hh::sim {
namespace {

constexpr double kT0 = 1704067200;  // 2024-01-01T00:00:00Z
constexpr double kStep = 0.05;
constexpr double kCoastLon = 1.0;  // land from here east
const double kMPerDeg = GreatCircleDistanceM(0, 0, 1, 0);

// Steady eastward current u0 on [-1, 1.5] x [-0.5, 0.5], land at lon >= kCoastLon.
FlowField Coast(double u0_mps) {
  auto g = LonLatGrid::Create(-1.0, -0.5, kStep, kStep, 51, 21);
  EXPECT_TRUE(g.ok());
  std::vector<float> u(g->size()), v(g->size(), 0.0f);
  for (int j = 0; j < g->nlat; ++j) {
    for (int i = 0; i < g->nlon; ++i) {
      const bool land = g->lon_deg(i) >= kCoastLon - 1e-9;
      u[g->index(i, j)] = land ? std::numeric_limits<float>::quiet_NaN() : float(u0_mps);
      if (land) v[g->index(i, j)] = std::numeric_limits<float>::quiet_NaN();
    }
  }
  auto f = FlowField::Create(*g, {kT0}, std::move(u), std::move(v));
  EXPECT_TRUE(f.ok()) << f.status();
  return *std::move(f);
}

// Member k drifts east at mean + sd * Z_k everywhere, Z_k standard normal from (seed, k).
ErrorModel NormalSpeed(double mean_mps, double sd_mps, uint64_t seed, int members) {
  std::vector<double> speed(members + 1, 0.0);
  for (int k = 1; k <= members; ++k) {
    synth::Rng rng(synth::MixSeed(seed, static_cast<uint64_t>(k)));
    speed[k] = mean_mps + sd_mps * rng.Normal();
  }
  return [speed](int member, double, double, double) { return Velocity{speed[member], 0}; };
}

double Phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

TEST(StrandingRisk, AKnownProbabilityFallsInsideItsIntervalInAtLeast95PercentOfSeeds) {
  // Still water; each member drifts at a constant N(mean, sd) speed toward the coast, so it
  // strands within H exactly when (mean + sd Z) H >= D, D the distance to where the nearest node
  // turns to land (half a cell before the coast).
  const FlowField still = Coast(0.0);
  const double mean = 0.35, sd = 0.13, horizon_s = 72 * 3600.0;
  const double d_m = (kCoastLon - 0.5 * kStep) * kMPerDeg;
  const double p_true = 1 - Phi((d_m / horizon_s - mean) / sd);
  ASSERT_GT(p_true, 0.2);
  ASSERT_LT(p_true, 0.4);
  const StrandingOptions o{.members = 64, .horizon_s = horizon_s, .dt_s = 600};
  int inside = 0, stranded = 0;
  const int seeds = 200;
  for (int s = 0; s < seeds; ++s) {
    auto r = EstimateStrandingRisk(still, nullptr, NormalSpeed(mean, sd, s, 64), 0.0, 0.0, kT0, o);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_FALSE(r->forecast_time_to_strand_s);  // still water: the forecast itself is safe
    EXPECT_EQ(r->members, 64);
    EXPECT_EQ(r->left_domain, 0);
    stranded += r->stranded;
    if (r->probability_ci95.lo <= p_true && p_true <= r->probability_ci95.hi) ++inside;
  }
  EXPECT_GE(inside, seeds * 95 / 100) << "p_true " << p_true;
  // The pooled estimate, 12 800 members: within 3 standard errors.
  const double pooled = double(stranded) / (seeds * 64);
  EXPECT_NEAR(pooled, p_true, 3 * std::sqrt(p_true * (1 - p_true) / (seeds * 64)));
}

TEST(StrandingRisk, ForecastTrackStrandsWhenTheClosedFormSays) {
  // Linear to the last water node, then the bilinear fade u = u0 (1 - s) over the last cell:
  // s(t) = 1 - exp(-t u0 / L), so the half-cell point (the nearest node turns land) takes
  // (L / u0) ln 2 more.
  const double u0 = 0.5, x0 = 0.0;
  const double last_water = kCoastLon - kStep;
  const double cell_m = kStep * kMPerDeg;
  const double exact_s = (last_water - x0) * kMPerDeg / u0 + cell_m / u0 * std::log(2.0);
  const StrandingOptions o{.members = 4, .horizon_s = 96 * 3600.0, .dt_s = 600};
  auto r = EstimateStrandingRisk(Coast(u0), nullptr, nullptr, x0, 0.0, kT0, o);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE(r->forecast_time_to_strand_s);
  EXPECT_GE(*r->forecast_time_to_strand_s, exact_s - 1);
  EXPECT_LE(*r->forecast_time_to_strand_s, exact_s + o.dt_s + 1);
  // No error model: every member is the forecast.
  EXPECT_EQ(r->stranded, 4);
  EXPECT_DOUBLE_EQ(r->probability, 1.0);
  ASSERT_TRUE(r->time_to_strand_p50_s);
  EXPECT_DOUBLE_EQ(*r->time_to_strand_p50_s, *r->forecast_time_to_strand_s);
  // A horizon shorter than that: safe, and every quantile is "beyond the horizon".
  StrandingOptions shorter = o;
  shorter.horizon_s = exact_s - 3600;
  auto s = EstimateStrandingRisk(Coast(u0), nullptr, nullptr, x0, 0.0, kT0, shorter);
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(s->forecast_time_to_strand_s);
  EXPECT_EQ(s->stranded, 0);
  EXPECT_FALSE(s->time_to_strand_p10_s);
  EXPECT_LT(s->probability_ci95.hi, 0.7);  // Wilson at 0 of 4
}

TEST(StrandingRisk, ThePolicyIsAppliedAtEveryStep) {
  // 0.05 m/s toward the coast: floating strands, 0.1 m/s of westward thrust escapes.
  const FlowField f = Coast(0.05);
  const StrandingOptions o{.members = 2, .horizon_s = 30 * 86400.0, .dt_s = 1800};
  auto floating = EstimateStrandingRisk(f, nullptr, nullptr, 0.5, 0.0, kT0, o);
  ASSERT_TRUE(floating.ok());
  EXPECT_TRUE(floating->forecast_time_to_strand_s);
  int calls = 0;
  ThrustPolicy west = [&calls](double, double, double) {
    ++calls;
    return Velocity{-0.1, 0};
  };
  StrandingOptions short_o = o;
  short_o.horizon_s = 10 * 86400.0;
  auto escaping = EstimateStrandingRisk(f, west, nullptr, 0.5, 0.0, kT0, short_o);
  ASSERT_TRUE(escaping.ok());
  EXPECT_FALSE(escaping->forecast_time_to_strand_s);
  EXPECT_EQ(escaping->stranded, 0);
  EXPECT_EQ(calls, 3 * 480);  // the forecast and two members, one call per 30-minute step
}

TEST(StrandingRisk, AStartOnLandIsAlreadyStrandedAndBadInputIsRefused) {
  const FlowField f = Coast(0.2);
  auto r = EstimateStrandingRisk(f, nullptr, nullptr, 1.2, 0.0, kT0, StrandingOptions{});
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->already_stranded);
  EXPECT_DOUBLE_EQ(r->probability, 1.0);
  EXPECT_EQ(*r->forecast_time_to_strand_s, 0);
  ASSERT_TRUE(r->nearest_obstacle_m);
  EXPECT_LT(*r->nearest_obstacle_m, 0.5 * kStep * kMPerDeg * 1.5);
  EXPECT_FALSE(EstimateStrandingRisk(f, nullptr, nullptr, 5.0, 0.0, kT0, {}).ok());
  EXPECT_FALSE(EstimateStrandingRisk(f, nullptr, nullptr, 0, 0, kT0, {.members = 0}).ok());
  EXPECT_FALSE(
      EstimateStrandingRisk(f, nullptr, nullptr, 0, 0, kT0, {.horizon_s = -1, .dt_s = 600}).ok());
  EXPECT_FALSE(EstimateStrandingRisk(f, nullptr, nullptr, std::nan(""), 0, kT0, {}).ok());
}

TEST(NearestObstacle, MatchesBruteForceOnTheSphereAtHighLatitude) {
  // Random islands on a 0.1 deg grid at 58-64 N, where a degree east is half a degree north.
  auto g = LonLatGrid::Create(10.0, 58.0, 0.1, 0.1, 81, 61);
  ASSERT_TRUE(g.ok());
  synth::Rng rng(7);
  std::vector<float> u(g->size(), 0.1f), v(g->size(), 0.0f);
  for (size_t q = 0; q < g->size(); ++q) {
    if (rng.Uniform() < 0.004) u[q] = v[q] = std::numeric_limits<float>::quiet_NaN();
  }
  auto f = FlowField::Create(*g, {kT0}, std::move(u), std::move(v));
  ASSERT_TRUE(f.ok());
  for (int n = 0; n < 200; ++n) {
    const double lon = rng.Uniform(10.0, 18.0), lat = rng.Uniform(58.0, 64.0);
    double best = std::numeric_limits<double>::infinity(), bearing = 0;
    for (int j = 0; j < g->nlat; ++j) {
      for (int i = 0; i < g->nlon; ++i) {
        if (!f->IsLandNode(i, j)) continue;
        const double d = GreatCircleDistanceM(lon, lat, g->lon_deg(i), g->lat_deg(j));
        if (d < best) {
          best = d;
          bearing = NormalizeBearingDeg(InitialBearingDeg(lon, lat, g->lon_deg(i), g->lat_deg(j)));
        }
      }
    }
    auto near = FindNearestObstacle(*f, lon, lat);
    ASSERT_TRUE(near);
    EXPECT_NEAR(near->distance_m, best, 1e-6) << lon << " " << lat;
    EXPECT_NEAR(near->bearing_deg, bearing, 1e-6);
  }
  EXPECT_FALSE(FindNearestObstacle(Coast(0.1), 0, 0) == std::nullopt);
  // A field without obstacles has no nearest one (the ring search covers the grid and stops).
  auto open = FlowField::Create(*g, {kT0}, std::vector<float>(g->size(), 0.1f),
                                std::vector<float>(g->size(), 0.0f));
  ASSERT_TRUE(open.ok());
  EXPECT_EQ(FindNearestObstacle(*open, 12.0, 60.0), std::nullopt);
}

TEST(PointPerturbation, SameModesAsPerturbFlowAndTheRmseItPromises) {
  // PerturbFlow's perturbation at a node is the point perturbation times one constant (the two
  // normalise differently), at every node and time; member 0 and rmse 0 are zero.
  auto g = LonLatGrid::Create(-80.0, 20.0, 0.25, 0.25, 41, 41);
  ASSERT_TRUE(g.ok());
  std::vector<double> times = {kT0, kT0 + 86400};
  std::vector<float> u(2 * g->size(), 0.0f), v(2 * g->size(), 0.0f);
  auto base = FlowField::Create(*g, times, std::move(u), std::move(v));
  ASSERT_TRUE(base.ok());
  auto pf = PerturbFlow(*base, 0.2, 11, 3);
  ASSERT_TRUE(pf.ok());
  const double lat0 = 0.5 * (g->lat_deg(0) + g->lat_max_deg());
  const PointPerturbation pp(0.2, 11, 3, g->lon0_deg, lat0, kT0);
  double ratio = 0;
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < g->nlat; j += 5) {
      for (int i = 0; i < g->nlon; i += 5) {
        const Velocity a = pp.At(g->lon_deg(i), g->lat_deg(j), times[k]);
        const double fu = pf->u_slice(k)[g->index(i, j)], fv = pf->v_slice(k)[g->index(i, j)];
        if (std::abs(a.u_mps) > 0.02) {
          if (ratio == 0) ratio = fu / a.u_mps;
          EXPECT_NEAR(fu, ratio * a.u_mps, 1e-5 + 1e-4 * std::abs(fu));
          EXPECT_NEAR(fv, ratio * a.v_mps, 1e-5 + 1e-4 * std::abs(fv));
        }
      }
    }
  }
  EXPECT_GT(ratio, 0.3);
  EXPECT_LT(ratio, 3.0);
  const PointPerturbation zero(0.2, 11, 0, 0, 0, kT0), none(0.0, 11, 3, 0, 0, kT0);
  EXPECT_EQ(zero.At(1, 1, kT0).u_mps, 0);
  EXPECT_EQ(none.At(1, 1, kT0).v_mps, 0);
  // The expected mean square over many members at one point is rmse^2.
  double ms = 0;
  const int members = 400;
  for (int m = 1; m <= members; ++m) {
    const Velocity a = PointPerturbation(0.2, 5, m, 0, 0, kT0).At(0.3, 0.2, kT0 + 3600);
    ms += a.u_mps * a.u_mps + a.v_mps * a.v_mps;
  }
  EXPECT_NEAR(std::sqrt(ms / members), 0.2, 0.02);
  // The error model built from it is deterministic.
  const ErrorModel e1 = FourierErrorModel(0.2, 9, 0, 0, kT0, 8),
                   e2 = FourierErrorModel(0.2, 9, 0, 0, kT0, 8);
  EXPECT_EQ(e1(5, 0.1, 0.1, kT0 + 60).u_mps, e2(5, 0.1, 0.1, kT0 + 60).u_mps);
  EXPECT_NE(e1(5, 0.1, 0.1, kT0 + 60).u_mps, e1(6, 0.1, 0.1, kT0 + 60).u_mps);
}

}  // namespace
}  // namespace hh::sim
