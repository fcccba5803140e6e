// The growth value function (issue 15 §2, §4) through the whole path: scalar inputs ->
// GrowthField -> running-cost HJ solve -> value, mass and heading, against closed forms:
// - a constant NGR g: J = g (T - t) exactly at every node, edges included, in a current that
//   crosses the edges; the mass m0 exp(J);
// - a spatially uniform, time-varying NGR: J = int l dt at every node (the edges do not leak);
// - circles of growth in still water (nutrients only inside a disk): J = g (T - d/u) - r T;
// - discount, stationary inside: (g - r) tau (1 - e^{-T/tau});
// - coarse -> fine with the forecast equal to the averages equals one fine solve over the whole
//   horizon, within interpolation error;
// - bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "server/planning/flow/analytic.h"
#include "server/planning/flow/scalar_field.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/growth/growth_field.h"
#include "server/planning/growth/ngr.h"
#include "server/planning/hj/growth_solve.h"

namespace hh {
namespace {

using growth::GrowthField;
using growth::GrowthFieldOptions;

constexpr double kT0 = 1718841600;  // 2024-06-20T00:00Z
constexpr double kDay = 86400;
constexpr double kFiOne = 219.8525;  // irradiance giving f_I = 1

ScalarField Field(const LonLatGrid& g, std::vector<double> times,
                  const std::function<float(double lon, double lat, double t)>& fn,
                  const char* name) {
  std::vector<float> v(times.size() * g.size());
  for (size_t k = 0; k < times.size(); ++k) {
    for (int j = 0; j < g.nlat; ++j) {
      for (int i = 0; i < g.nlon; ++i) {
        v[k * g.size() + g.index(i, j)] = fn(g.lon_deg(i), g.lat_deg(j), times[k]);
      }
    }
  }
  auto f = ScalarField::Create(g, std::move(times), std::move(v), name, "", name);
  EXPECT_TRUE(f.ok()) << f.status();
  return *f;
}

ScalarField Const(const LonLatGrid& g, float x, const char* name) {
  return Field(
      g, {kT0}, [x](double, double, double) { return x; }, name);
}

std::shared_ptr<const GrowthField> Build(const LonLatGrid& g, const ScalarField& temp,
                                         const ScalarField& no3, const ScalarField& po4,
                                         const ScalarField* light, double span_s,
                                         const FlowField* flow = nullptr) {
  GrowthFieldOptions o;
  o.species = *growth::SpeciesPreset("tropical");
  o.t_start_unix_s = kT0;
  o.t_end_unix_s = kT0 + span_s;
  if (flow != nullptr) o.land = flow->land_mask();
  auto f = GrowthField::Build(g, {&temp, &no3, &po4, light}, o);
  EXPECT_TRUE(f.ok()) << f.status();
  return f.ok() ? *f : nullptr;
}

// The NGR (per second) of the tropical preset at 22.5 C, NO3 2, PO4 0.1, f_I = 1 (per day
// 0.0394454: growth_ngr_test).
constexpr double kG = 0.0394454 / 86400;

TEST(GrowthSolve, ConstantNgrGivesExactValueAndMassEverywhere) {
  const LonLatGrid g = *LonLatGrid::Create(-2, -2, 0.1, 0.1, 41, 41);
  // A current that crosses the domain edges, oscillating in time.
  auto flow = SampleFlow(UniformOscillatingFlow(0.4, -0.2, 0.3, 0.2, 12 * 3600.0, kT0), g,
                         EvenTimes(kT0, 3 * kDay, 3600));
  ASSERT_TRUE(flow.ok()) << flow.status();
  const ScalarField t = Const(g, 22.5f, "thetao"), n = Const(g, 2, "no3"),
                    p = Const(g, 0.1f, "po4");
  const ScalarField light = Const(g, kFiOne, "light");
  auto gf = Build(g, t, n, p, &light, 3 * kDay);
  ASSERT_NE(gf, nullptr);
  GrowthProblemSpec spec;
  spec.u_max_mps = 0.5;
  spec.t_start_unix_s = kT0;
  spec.t_end_unix_s = kT0 + 3 * kDay;
  SolverOptions o;
  o.output_interval_s = 6 * 3600;
  o.threads = 2;
  auto vf = SolveGrowth(*flow, *gf, spec, o);
  ASSERT_TRUE(vf.ok()) << vf.status();
  EXPECT_EQ(vf->meta().kind, "running-cost");
  EXPECT_EQ(vf->meta().objective, Objective::kMaximize);
  for (int k = 0; k < vf->num_slices(); ++k) {
    const double exact = kG * (spec.t_end_unix_s - vf->times_unix_s()[k]);
    const float* s = vf->slice(k);
    for (size_t c = 0; c < g.size(); ++c)
      ASSERT_NEAR(s[c], exact, 2e-6 * kG * kDay) << k << " " << c;
  }
  // 100 kg grows to 100 exp(0.0394454 * 3) = 112.562 kg.
  auto a = QueryGrowth(*vf, nullptr, -2.0, 1.7, kT0);  // on the western edge
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_NEAR(100 * a->mass_ratio, 100 * std::exp(0.0394454 * 3), 1e-3);
  EXPECT_NEAR(100 * a->mass_ratio, 112.5622, 1e-3);
  EXPECT_EQ(a->level, "fine");
  EXPECT_FALSE(a->heading_deg.has_value());  // flat value: no preferred heading
}

TEST(GrowthSolve, UniformTimeVaryingGrowthDoesNotLeakAtTheEdges) {
  const LonLatGrid g = *LonLatGrid::Create(10, 30, 1.0 / 12, 1.0 / 12, 37, 37);
  auto flow = SampleFlow(UniformOscillatingFlow(0.6, 0.3, 0.4, 0.4, 12.42 * 3600, kT0), g,
                         EvenTimes(kT0, 2 * kDay, 3600));
  ASSERT_TRUE(flow.ok());
  // Irradiance the same everywhere, a half-sine by day; hourly slices.
  auto sun = [](double t) {
    const double h = std::fmod(t - kT0, kDay) / 3600.0;
    return h > 6 && h < 18 ? 460.0 * std::sin(kPi * (h - 6) / 12) : 0.0;
  };
  std::vector<double> hours = EvenTimes(kT0, 2 * kDay, 3600);
  const ScalarField light = Field(
      g, hours, [&](double, double, double t) { return static_cast<float>(sun(t)); }, "sun");
  const ScalarField t = Const(g, 22.5f, "thetao"), n = Const(g, 2, "no3"),
                    p = Const(g, 0.1f, "po4");
  auto gf = Build(g, t, n, p, &light, 2 * kDay);
  ASSERT_NE(gf, nullptr);
  for (double tau : {static_cast<double>(INFINITY), 1.5 * kDay}) {
    GrowthProblemSpec spec;
    spec.u_max_mps = 0.3;
    spec.t_start_unix_s = kT0;
    spec.t_end_unix_s = kT0 + 2 * kDay;
    spec.discount_tau_s = tau;
    spec.terminal_value.assign(g.size(), 0.25);  // a uniform terminal: J = 0.25 e^{-T/tau} + ...
    auto vf = SolveGrowth(*flow, *gf, spec, SolverOptions{});
    ASSERT_TRUE(vf.ok()) << vf.status();
    // The closed form: J(t0) = 0.25 e^{-T/tau} + int_t0^T e^{-(s-t0)/tau} l(s) ds with
    // l(s) = NGR from the light field, linear in time between hourly slices (a fine quadrature).
    const growth::SpeciesParams sp = gf->species();
    double integral = 0;
    const int m = 2 * 24 * 240;
    for (int q = 0; q < m; ++q) {
      const double s = kT0 + (q + 0.5) * 2 * kDay / m;
      const double k = std::floor((s - kT0) / 3600.0), w = (s - kT0) / 3600.0 - k;
      const double is = (1 - w) * sun(kT0 + k * 3600) + w * sun(kT0 + (k + 1) * 3600);
      const double l = growth::Ngr(sp, 22.5, 2, 0.1, is).ngr_per_s();
      integral += std::exp(-(s - kT0) / tau) * l * (2 * kDay / m);
    }
    const double exact = 0.25 * std::exp(-2 * kDay / tau) + integral;
    const float* s0 = vf->slice(0);
    double lo = INFINITY, hi = -INFINITY;
    for (size_t c = 0; c < g.size(); ++c) {
      lo = std::min<double>(lo, s0[c]);
      hi = std::max<double>(hi, s0[c]);
    }
    // Every node, the 144 edge nodes included, carries the same value (float32 storage), and it
    // is the closed form to the time quadrature's accuracy.
    EXPECT_LE(hi - lo, 1e-7 * std::abs(exact)) << tau;
    EXPECT_NEAR(s0[g.index(0, 0)], exact, 2e-3 * std::abs(integral)) << tau;
    EXPECT_NEAR(s0[g.index(36, 18)], exact, 2e-3 * std::abs(integral)) << tau;
  }
}

TEST(GrowthSolve, EdgesNeitherInventNorLoseGrowth) {
  // Still water, constant NGR, a terminal value rising to the east: staying put is feasible, so
  // J >= J_T(x) + gT; nothing beyond the window can be gained, so J <= max J_T + gT; edges
  // included.
  const LonLatGrid g = *LonLatGrid::Create(0, 0, 0.1, 0.1, 31, 31);
  auto flow = SampleFlow(ZeroFlow(), g, {kT0});
  const ScalarField t = Const(g, 22.5f, "thetao"), n = Const(g, 2, "no3"),
                    p = Const(g, 0.1f, "po4");
  const ScalarField light = Const(g, kFiOne, "light");
  auto gf = Build(g, t, n, p, &light, 2 * kDay);
  GrowthProblemSpec spec;
  spec.u_max_mps = 0.3;
  spec.t_start_unix_s = kT0;
  spec.t_end_unix_s = kT0 + 2 * kDay;
  spec.terminal_value.resize(g.size());
  double top = -INFINITY;
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      spec.terminal_value[g.index(i, j)] = 0.1 * g.lon_deg(i);
      top = std::max(top, 0.1 * g.lon_deg(i));
    }
  }
  auto vf = SolveGrowth(*flow, *gf, spec, SolverOptions{});
  ASSERT_TRUE(vf.ok()) << vf.status();
  const double gt = kG * 2 * kDay;
  const float* s0 = vf->slice(0);
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      const size_t c = g.index(i, j);
      EXPECT_GE(s0[c], spec.terminal_value[c] + gt - 1e-5) << i << " " << j;
      EXPECT_LE(s0[c], top + gt + 1e-5) << i << " " << j;
    }
  }
  // Inside, the vessel gains 0.3 m/s * 2 days = 51.8 km = 0.466 deg of lon: J = 0.1 * (lon +
  // 0.466) + gT, to within a cell's worth of the slope.
  const double reach_deg = 0.3 * 2 * kDay / (kEarthRadiusM * kDegToRad * std::cos(1.5 * kDegToRad));
  EXPECT_NEAR(s0[g.index(10, 15)], 0.1 * (1.0 + reach_deg) + gt, 0.1 * 0.1);
}

// Nutrients only inside a disk of radius R around (0, 0): NGR = g - r inside, -r outside.
struct Circle {
  LonLatGrid grid;
  std::shared_ptr<const GrowthField> field;
  double g_in = 0, r = 0;  // per second
};

Circle CircleOfGrowth(double radius_m, double span_s) {
  Circle c;
  c.grid = *LonLatGrid::Create(-1.5, -1.5, 0.025, 0.025, 121, 121);
  const LonLatGrid& g = c.grid;
  const ScalarField t = Const(g, 22.5f, "thetao"), p = Const(g, 0.1f, "po4");
  const ScalarField n = Field(
      g, {kT0},
      [&](double lon, double lat, double) {
        return GreatCircleDistanceM(lon, lat, 0, 0) <= radius_m ? 2.0f : 0.0f;
      },
      "no3");
  const ScalarField light = Const(g, kFiOne, "light");
  c.field = Build(g, t, n, p, &light, span_s);
  const growth::NgrTerms terms = growth::Ngr(c.field->species(), 22.5, 2, 0.1, kFiOne);
  c.g_in = terms.growth_per_day / 86400;
  c.r = terms.respiration_per_day / 86400;
  return c;
}

TEST(GrowthSolve, CirclesOfGrowthInStillWater) {
  const double radius = 30e3, u = 0.5, span = 2 * kDay;
  Circle c = CircleOfGrowth(radius, span);
  auto flow = SampleFlow(ZeroFlow(), c.grid, {kT0});
  GrowthProblemSpec spec;
  spec.u_max_mps = u;
  spec.t_start_unix_s = kT0;
  spec.t_end_unix_s = kT0 + span;
  auto vf = SolveGrowth(*flow, *c.field, spec, SolverOptions{});
  ASSERT_TRUE(vf.ok()) << vf.status();
  const double dx = 0.025 * kEarthRadiusM * kDegToRad;
  // Inside: stay, (g - r) T.
  EXPECT_NEAR(vf->ValueAt(0, 0, kT0), (c.g_in - c.r) * span, 1e-4 * c.g_in * span);
  // At distance d from the disk: travel d/u, then grow: g (T - d/u) - r T; the disk's edge is
  // resolved to a cell, so within g * (dx/u).
  for (double d_km : {20.0, 40.0, 60.0}) {
    for (double bearing : {0.0, 60.0, 135.0, 250.0}) {
      double lon, lat;
      DestinationPoint(0, 0, bearing, radius + d_km * 1e3, &lon, &lat);
      const double exact = c.g_in * (span - d_km * 1e3 / u) - c.r * span;
      EXPECT_NEAR(vf->ValueAt(lon, lat, kT0), exact, c.g_in * dx / u) << d_km << " " << bearing;
      // The growth-optimal heading points at the disk.
      auto a = QueryGrowth(*vf, nullptr, lon, lat, kT0);
      ASSERT_TRUE(a.ok() && a->heading_deg.has_value());
      EXPECT_LE(std::abs(std::remainder(*a->heading_deg - InitialBearingDeg(lon, lat, 0, 0), 360)),
                5.0);
      EXPECT_NEAR(a->mass_ratio, std::exp(exact), 0.01);
    }
  }
  // Out of reach (d > uT = 86 km): -r T.
  double lon, lat;
  DestinationPoint(0, 0, 45, radius + 100e3, &lon, &lat);
  EXPECT_NEAR(vf->ValueAt(lon, lat, kT0), -c.r * span, 1e-3 * c.g_in * span);
}

// Closed loop: a vessel that follows the growth-optimal heading in a current realises the value
// it was promised: the log mass gained along its track (NGR integrated along it) equals J at the
// start, and beats floating.
TEST(GrowthSolve, FollowingTheHeadingRealisesTheValue) {
  const LonLatGrid g = *LonLatGrid::Create(-1.5, -1.5, 0.025, 0.025, 121, 121);
  const double span = 2 * kDay, u_max = 0.5;
  const ScalarField t = Const(g, 22.5f, "thetao"), p = Const(g, 0.1f, "po4");
  const ScalarField light = Const(g, kFiOne, "light");
  // A smooth nutrient blob at (0.3, 0): NO3 from 0 to 6 mmol m-3.
  const ScalarField n = Field(
      g, {kT0},
      [](double lon, double lat, double) {
        const double d = GreatCircleDistanceM(lon, lat, 0.3, 0) / 60e3;
        return static_cast<float>(6 * std::exp(-d * d));
      },
      "no3");
  auto gf = Build(g, t, n, p, &light, span);
  const AnalyticFlow current = UniformFlow(0.25, 0.1);
  auto flow = SampleFlow(current, g, {kT0});
  GrowthProblemSpec spec;
  spec.u_max_mps = u_max;
  spec.t_start_unix_s = kT0;
  spec.t_end_unix_s = kT0 + span;
  SolverOptions o;
  o.threads = 2;
  o.output_interval_s = 1800;
  auto vf = SolveGrowth(*flow, *gf, spec, o);
  ASSERT_TRUE(vf.ok()) << vf.status();
  auto run = [&](bool thrust) {
    double lon = -0.6, lat = -0.4, gained = 0;
    const double dt = 300;
    for (double tt = kT0; tt < kT0 + span - 1; tt += dt) {
      double ue = 0, un = 0;
      if (thrust) {
        auto a = QueryGrowth(*vf, nullptr, lon, lat, tt);
        EXPECT_TRUE(a.ok()) << a.status();
        if (a.ok() && a->heading_deg) {
          ue = u_max * std::sin(*a->heading_deg * kDegToRad);
          un = u_max * std::cos(*a->heading_deg * kDegToRad);
        }
      }
      // Midpoint rule for the position and the growth.
      const double m_per_deg_e = kEarthRadiusM * kDegToRad * std::cos(lat * kDegToRad);
      const double mlon = lon + 0.5 * dt * (0.25 + ue) / m_per_deg_e;
      const double mlat = lat + 0.5 * dt * (0.1 + un) / (kEarthRadiusM * kDegToRad);
      gained += gf->NgrPerDayAt(mlon, mlat, tt + 0.5 * dt) / 86400 * dt;
      lon += dt * (0.25 + ue) / m_per_deg_e;
      lat += dt * (0.1 + un) / (kEarthRadiusM * kDegToRad);
    }
    return gained;
  };
  const double promised = vf->ValueAt(-0.6, -0.4, kT0);
  const double followed = run(true), floating = run(false);
  std::printf("promised %.5f, followed %.5f, floating %.5f\n", promised, followed, floating);
  // Within 2 % of the value's range over the track, and far better than drifting past the blob.
  const double range = promised - floating;
  EXPECT_GT(range, 0.2 * std::abs(promised));
  EXPECT_NEAR(followed, promised, 0.02 * range);
  EXPECT_GT(followed, floating + 0.9 * range);
}

TEST(GrowthSolve, DiscountStationaryInside) {
  const double radius = 60e3, span = 4 * kDay, tau = 1296000;  // the tau = 15 days
  Circle c = CircleOfGrowth(radius, span);
  auto flow = SampleFlow(ZeroFlow(), c.grid, {kT0});
  GrowthProblemSpec spec;
  spec.u_max_mps = 0.1;
  spec.t_start_unix_s = kT0;
  spec.t_end_unix_s = kT0 + span;
  spec.discount_tau_s = tau;
  auto vf = SolveGrowth(*flow, *c.field, spec, SolverOptions{});
  ASSERT_TRUE(vf.ok()) << vf.status();
  const double g = c.g_in - c.r;
  const double exact = g * tau * (1 - std::exp(-span / tau));
  EXPECT_NEAR(vf->ValueAt(0, 0, kT0), exact, 1e-5 * std::abs(exact));
  EXPECT_GT(std::abs(exact - g * span), 0.1 * std::abs(g * span));  // the discount matters
  EXPECT_NEAR(vf->meta().discount_tau_s, tau, 0);
}

// A smooth nutrient field, clear-sky light, a gentle steady current: the two-level value
// (coarse 1/6 deg from T_FC to the harvest, fine 1/12 deg window before it) against one fine solve
// over the whole horizon on the whole region.
TEST(GrowthSolve, CoarseToFineEqualsOneFineSolve) {
  const LonLatBox region{-3, 3, -3, 3};
  const double t_fc = kT0 + 2 * kDay, harvest = kT0 + 6 * kDay;
  auto no3 = [](double lon, double lat, double) {
    return static_cast<float>(2.0 + 1.5 * std::sin(0.6 * lon) * std::cos(0.5 * lat));
  };
  auto temp = [](double lon, double lat, double) {
    return static_cast<float>(21.0 + 0.8 * lat + 0.3 * lon);
  };
  const AnalyticFlow current = UniformFlow(0.05, -0.03);
  // The coarse level runs on daily-mean light (its steps are hours long); the fine levels resolve
  // the diurnal cycle. Over the whole days from T_FC to the harvest both give the same light.
  constexpr auto kDailyMean = growth::LightModel::kClearSkyDailyMean;
  constexpr auto kHourly = growth::LightModel::kClearSky;
  auto level = [&](const LonLatBox& box, double deg, double t0, double t1, growth::LightModel light,
                   FlowField* flow_out) {
    const LonLatGrid g = *GrowthGrid(box, deg);
    *flow_out = *SampleFlow(current, g, {t0});
    const ScalarField t = Field(g, {kT0}, temp, "thetao"), n = Field(g, {kT0}, no3, "no3");
    const ScalarField p = Const(g, 0.3f, "po4");
    GrowthFieldOptions o;
    o.species = *growth::SpeciesPreset("tropical");
    o.light = light;
    o.t_start_unix_s = t0;
    o.t_end_unix_s = t1;
    return *GrowthField::Build(g, {&t, &n, &p, nullptr}, o);
  };
  TwoLevelGrowthSpec spec;
  spec.u_max_mps = 0.3;
  spec.t_now_unix_s = kT0;
  spec.t_forecast_end_unix_s = t_fc;
  spec.t_harvest_unix_s = harvest;
  SolverOptions o;
  o.threads = 2;
  FlowField coarse_flow, fine_flow, single_flow;
  auto coarse_field = level(region, 1.0 / 6, t_fc, harvest, kDailyMean, &coarse_flow);
  auto coarse = SolveCoarseGrowth(coarse_flow, *coarse_field, spec, o);
  ASSERT_TRUE(coarse.ok()) << coarse.status();
  EXPECT_DOUBLE_EQ(coarse->t_start(), t_fc);
  auto window = FineWindow(0, 0, 3, region);
  ASSERT_TRUE(window.ok());
  auto fine_field = level(*window, 1.0 / 12, kT0, t_fc, kHourly, &fine_flow);
  auto fine = SolveFineGrowth(fine_flow, *fine_field, &*coarse, spec, o);
  ASSERT_TRUE(fine.ok()) << fine.status();
  auto single_field = level(region, 1.0 / 12, kT0, harvest, kHourly, &single_flow);
  GrowthProblemSpec one;
  one.u_max_mps = spec.u_max_mps;
  one.t_start_unix_s = kT0;
  one.t_end_unix_s = harvest;
  auto single = SolveGrowth(single_flow, *single_field, one, o);
  ASSERT_TRUE(single.ok()) << single.status();
  // Compare where the window edge is out of reach within the forecast (0.3 m/s * 2 days =
  // 0.47 deg): |lon|, |lat| <= 0.9.
  double max_err = 0, scale = 0, spread = 0;
  double lo = INFINITY, hi = -INFINITY;
  for (double lon = -0.9; lon <= 0.9; lon += 0.15) {
    for (double lat = -0.9; lat <= 0.9; lat += 0.15) {
      const double a = fine->ValueAt(lon, lat, kT0), b = single->ValueAt(lon, lat, kT0);
      max_err = std::max(max_err, std::abs(a - b));
      scale = std::max(scale, std::abs(b));
      lo = std::min(lo, b);
      hi = std::max(hi, b);
    }
  }
  spread = hi - lo;
  std::printf("two-level vs single fine: max |diff| %.3g, value scale %.3g, spread %.3g\n", max_err,
              scale, spread);
  EXPECT_GT(spread, 0.02 * scale);  // the value varies: the comparison is not trivial
  // The coarse grid's interpolation and discretisation error: within 1 % of the value's spread.
  EXPECT_LE(max_err, 0.01 * spread);
  // The coarse value at T_FC and the single solve at T_FC agree the same way.
  EXPECT_NEAR(coarse->ValueAt(0.3, -0.2, t_fc), single->ValueAt(0.3, -0.2, t_fc), 0.01 * spread);
  // The answer switches to the coarse level after the forecast.
  auto late = QueryGrowth(*fine, &*coarse, 2.5, 2.5, t_fc + kDay);
  ASSERT_TRUE(late.ok()) << late.status();
  EXPECT_EQ(late->level, "coarse");
  auto early = QueryGrowth(*fine, &*coarse, 0.1, 0.1, kT0 + 3600);
  ASSERT_TRUE(early.ok());
  EXPECT_EQ(early->level, "fine");
  // Outside the window during the forecast: the coarse value at T_FC, said so.
  auto outside = QueryGrowth(*fine, &*coarse, 2.5, 2.5, kT0 + 3600);
  ASSERT_TRUE(outside.ok()) << outside.status();
  EXPECT_EQ(outside->level, "coarse");
  EXPECT_NE(outside->note.find("outside the fine window"), std::string::npos);
  EXPECT_DOUBLE_EQ(outside->value, coarse->ValueAt(2.5, 2.5, t_fc));
  // Outside everything.
  EXPECT_EQ(QueryGrowth(*fine, &*coarse, 10, 10, kT0).status().code(),
            absl::StatusCode::kOutOfRange);
  EXPECT_EQ(QueryGrowth(*fine, &*coarse, 0, 0, harvest + kDay).status().code(),
            absl::StatusCode::kOutOfRange);
}

TEST(GrowthSolve, BadInput) {
  TwoLevelGrowthSpec spec;
  spec.u_max_mps = 0.2;
  spec.t_now_unix_s = kT0;
  spec.t_forecast_end_unix_s = kT0 + 5 * kDay;
  spec.t_harvest_unix_s = kT0 - 3600;
  absl::Status s = ValidateTwoLevelSpec(spec);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("harvest time"), std::string::npos);
  EXPECT_NE(s.message().find("not after now"), std::string::npos);
  spec.t_harvest_unix_s = kT0 + 30 * kDay;
  spec.discount_tau_s = -5;
  EXPECT_EQ(ValidateTwoLevelSpec(spec).code(), absl::StatusCode::kInvalidArgument);
  spec.discount_tau_s = INFINITY;
  EXPECT_TRUE(ValidateTwoLevelSpec(spec).ok());

  const LonLatGrid g = *LonLatGrid::Create(0, 0, 0.1, 0.1, 11, 11);
  auto flow = SampleFlow(ZeroFlow(), g, {kT0});
  const ScalarField t = Const(g, 22.5f, "thetao"), n = Const(g, 2, "no3"),
                    p = Const(g, 0.1f, "po4");
  auto gf = Build(g, t, n, p, nullptr, 30 * kDay);
  // The fine solve of a harvest after the forecast needs the coarse value.
  auto fine = SolveFineGrowth(*flow, *gf, nullptr, spec, SolverOptions{});
  EXPECT_EQ(fine.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(fine.status().message().find("coarse"), std::string::npos);
  // A harvest inside the forecast needs no coarse level.
  spec.t_harvest_unix_s = kT0 + 2 * kDay;
  EXPECT_EQ(SolveCoarseGrowth(*flow, *gf, spec, SolverOptions{}).status().code(),
            absl::StatusCode::kFailedPrecondition);
  auto alone = SolveFineGrowth(*flow, *gf, nullptr, spec, SolverOptions{});
  ASSERT_TRUE(alone.ok()) << alone.status();
  EXPECT_DOUBLE_EQ(alone->t_end(), kT0 + 2 * kDay);
  // A growth field on another grid.
  const LonLatGrid other = *LonLatGrid::Create(0, 0, 0.05, 0.05, 21, 21);
  auto gf2 = Build(other, Const(other, 22.5f, "thetao"), Const(other, 2, "no3"),
                   Const(other, 0.1f, "po4"), nullptr, kDay);
  GrowthProblemSpec ps;
  ps.u_max_mps = 0.1;
  ps.t_start_unix_s = kT0;
  ps.t_end_unix_s = kT0 + kDay;
  EXPECT_EQ(MakeGrowthProblem(*flow, *gf2, ps).status().code(), absl::StatusCode::kInvalidArgument);
  // Currents that do not cover the horizon.
  auto short_flow = SampleFlow(ZeroFlow(), g, {kT0, kT0 + 3600});
  EXPECT_NE(MakeGrowthProblem(*short_flow, *gf, ps).status().message().find("do not cover"),
            std::string::npos);
  // A growth field built for a shorter span than the horizon.
  GrowthProblemSpec longer = ps;
  longer.t_end_unix_s = kT0 + 40 * kDay;
  EXPECT_NE(MakeGrowthProblem(*flow, *gf, longer).status().message().find("growth field spans"),
            std::string::npos);
  // Land from the flow needs no data: a NaN temperature on a land node builds with
  // GrowthFieldFor, and fails without the land mask.
  std::vector<float> u(g.size(), 0.1f), v(g.size(), 0.0f);
  u[g.index(5, 5)] = NAN;
  auto coast = FlowField::Create(g, {kT0}, u, v);
  ASSERT_TRUE(coast.ok());
  const ScalarField hole = Field(
      g, {kT0},
      [&](double lon, double lat, double) {
        return std::abs(lon - g.lon_deg(5)) < 1e-9 && std::abs(lat - g.lat_deg(5)) < 1e-9 ? NAN
                                                                                          : 22.5f;
      },
      "thetao");
  GrowthFieldOptions go;
  go.species = *growth::SpeciesPreset("tropical");
  go.t_start_unix_s = kT0;
  go.t_end_unix_s = kT0 + kDay;
  go.fill_cells = 0;
  EXPECT_TRUE(GrowthFieldFor(*coast, {&hole, &n, &p, nullptr}, go).ok());
  EXPECT_FALSE(GrowthField::Build(g, {&hole, &n, &p, nullptr}, go).ok());
  // Unknown species.
  EXPECT_EQ(growth::SpeciesPreset("nori").status().code(), absl::StatusCode::kInvalidArgument);
  // A farm outside the growth region.
  EXPECT_FALSE(FineWindow(20, 0, 10, LonLatBox{-3, 3, -3, 3}).ok());
}

}  // namespace
}  // namespace hh
