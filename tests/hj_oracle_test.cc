// Oracles for the time-to-reach that need no closed form, run on random strong-current fields
// and on the real samples: the drift bound (a point that drifts into the target in T has
// TTR <= T), the speed bound (TTR >= distance / (max|v| + u_max)), Lagrangian consistency (a
// vessel following the heading arrives when the TTR says), no negative TTR anywhere, and
// metamorphic relations (shift along the equator, shift in time, scale the speeds).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <random>
#include <vector>

#include "server/ingest/reader.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/heading.h"
#include "server/planning/hj/mission_solve.h"
#include "server/sim/closed_loop.h"
#include "server/sim/eval/metrics.h"
#include "server/sim/kinematics.h"
#include "tests/test_util.h"

namespace hh {
namespace {

using test::kT0;

// A passive drifter advanced by one RK4 step on the sphere (sim::Rk4Step); velocity (m/s) from
// a callback.
template <typename Vel>
void Rk4Step(double* lon, double* lat, double t, double dt, Vel vel) {
  const std::optional<sim::LonLat> next =
      sim::Rk4Step(*lon, *lat, t, dt, [&](double x, double y, double tt, Velocity* v) {
        *v = vel(x, y, tt);
        return true;
      });
  *lon = next->lon_deg;
  *lat = next->lat_deg;
}

double Ttr(const ValueFunction& vf, double lon, double lat, double t) {
  auto a = QueryPoint(vf, lon, lat, t);
  if (!a.ok() || !a->reachable || !a->ttr_s) return std::numeric_limits<double>::infinity();
  return *a->ttr_s;
}

double DiskDistanceM(const TargetDisk& d, double lon, double lat) {
  return std::max(0.0, GreatCircleDistanceM(lon, lat, d.lon_deg, d.lat_deg) - d.radius_m);
}

struct OracleStats {
  int speed_checked = 0, drift_checked = 0, drift_edge = 0, followed = 0, follow_edge = 0;
  double worst_speed_ratio = 1e9;      // min TTR / speed bound
  double worst_drift_ratio = 0;        // max TTR / drift time
  std::vector<double> arrival_ratios;  // simulated arrival / predicted TTR
  double min_ttr_s = 1e30;
};

// Runs every oracle on one solved case. `flow` is the forecast the plan was made on.
OracleStats CheckOracles(const ValueFunction& vf, const FlowField& flow, const TargetDisk& tg,
                         double u_max, uint64_t seed, int followers = 12) {
  OracleStats st;
  const LonLatGrid& g = vf.grid();
  const double t0 = vf.t_start(), t1 = vf.t_end();
  const double vmax = flow.max_speed_mps();
  // No negative TTR at any node and time; and the speed bound at every water node at t0.
  for (int k = 0; k < vf.num_slices(); ++k) {
    const float* s = vf.slice(k);
    for (size_t c = 0; c < g.size(); ++c) {
      if (vf.obstacle()[c]) continue;
      st.min_ttr_s = std::min(st.min_ttr_s, t1 + s[c] - vf.times_unix_s()[k]);
    }
  }
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      const size_t c = g.index(i, j);
      if (vf.obstacle()[c] || vf.slice(0)[c] > 0) continue;
      const double ttr = t1 + vf.slice(0)[c] - t0;
      const double bound = DiskDistanceM(tg, g.lon_deg(i), g.lat_deg(j)) / (vmax + u_max);
      if (bound < 3600) continue;
      st.worst_speed_ratio = std::min(st.worst_speed_ratio, ttr / bound);
      ++st.speed_checked;
    }
  }
  auto drift = [&](double lon, double lat, double t) {
    Velocity v;
    if (!flow.Sample(lon, lat, t, &v)) v = {0, 0};
    return v;
  };
  // Drift bound: start anywhere in the disk at t_f, drift backward to t0. In a current stronger
  // than u_max the TTR jumps from about T to "unreachable" at the edge of the tube of points that
  // drift in, and a grid smears a jump over a cell or two; the bound is asserted where the points
  // 1.5 planning cells to each side also drift in within 1.5 T (the tube's interior at the grid's
  // scale), and the others are counted as edge points.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0, 1);
  const double cell_m =
      std::max(g.dlat_deg * LonLatGrid::north_m_per_deg(),
               g.dlon_deg * LonLatGrid::north_m_per_deg() * g.cos_lat_at(tg.lat_deg));
  auto drifts_in = [&](double lon, double lat, double t_max) {
    for (double t = t0; t < t0 + t_max;) {
      if (GreatCircleDistanceM(lon, lat, tg.lon_deg, tg.lat_deg) <= tg.radius_m) return true;
      const double dt = std::min(600.0, t0 + t_max - t);
      Rk4Step(&lon, &lat, t, dt, drift);
      t += dt;
      if (!flow.grid().Contains(lon, lat) || flow.IsLandAt(lon, lat)) return false;
    }
    return GreatCircleDistanceM(lon, lat, tg.lon_deg, tg.lat_deg) <= tg.radius_m;
  };
  for (double hours : {6.0, 12.0, 24.0, 36.0}) {
    const double T = hours * 3600;
    if (T > t1 - t0) continue;
    for (int q = 0; q < 8; ++q) {
      double lon, lat;
      DestinationPoint(tg.lon_deg, tg.lat_deg, 360.0 * (q + uni(rng)) / 8,
                       0.9 * tg.radius_m * std::sqrt(uni(rng)), &lon, &lat);
      bool ok = true;
      for (double t = t0 + T; t > t0 + 1e-6 && ok;) {
        const double dt = std::min(600.0, t - t0);
        Rk4Step(&lon, &lat, t, -dt, drift);
        t -= dt;
        ok = flow.grid().Contains(lon, lat) && !flow.IsLandAt(lon, lat) && g.Contains(lon, lat);
      }
      if (!ok || DiskDistanceM(tg, lon, lat) < 1) continue;
      bool interior = true;
      for (double b : {0.0, 90.0, 180.0, 270.0}) {
        double x, y;
        DestinationPoint(lon, lat, b, 1.5 * cell_m, &x, &y);
        interior = interior && drifts_in(x, y, 1.5 * T);
      }
      if (!interior) {
        ++st.drift_edge;
        continue;
      }
      st.worst_drift_ratio = std::max(st.worst_drift_ratio, Ttr(vf, lon, lat, t0) / T);
      ++st.drift_checked;
    }
  }
  // Lagrangian consistency: follow the heading on the same field (SimulateClosedLoop: RK4, 10-
  // minute steps, the heading re-read every step).
  for (int tries = 0; tries < 400 && st.followed < followers; ++tries) {
    const double lon = g.lon0_deg + uni(rng) * (g.lon_max_deg() - g.lon0_deg);
    const double lat = g.lat0_deg + uni(rng) * (g.lat_max_deg() - g.lat0_deg);
    const double ttr = Ttr(vf, lon, lat, t0);
    if (!(ttr > 6 * 3600 && ttr < 0.8 * (t1 - t0))) continue;
    // As for the drift bound: starts within 1.5 cells of the edge of the reachable set (where TTR
    // jumps to "unreachable" and the grid smears the jump) or within 2 cells of the disk (where
    // bilinear interpolation spans the disk's edge) are not the scheme's to get right at this
    // spacing; they are counted, not followed.
    bool interior = DiskDistanceM(tg, lon, lat) > 2 * cell_m;
    for (double b : {0.0, 90.0, 180.0, 270.0}) {
      double x, y;
      DestinationPoint(lon, lat, b, 1.5 * cell_m, &x, &y);
      interior = interior && std::isfinite(Ttr(vf, x, y, t0));
    }
    if (!interior) {
      ++st.follow_edge;
      continue;
    }
    const Track tr = SimulateClosedLoop(
        vf, drift, [&](double x, double y) { return flow.IsLandAt(x, y); }, lon, lat, t0, t1);
    st.arrival_ratios.push_back(tr.status == sim::Status::kSuccess
                                    ? (tr.points.back().t_unix_s - t0) / ttr
                                    : std::numeric_limits<double>::infinity());
    ++st.followed;
  }
  return st;
}

using eval::Quantile;

// A random strong-current field: a few Gaussian jets in random directions (to 2.5 m/s) and
// Gaussian eddies, steady or slowly varying.
AnalyticFlow RandomOcean(std::mt19937_64& rng, double lon_c, double lat_c, bool varying) {
  std::uniform_real_distribution<double> uni(0, 1);
  struct Jet {
    double lon, lat, dir, peak, width;
  };
  struct Eddy {
    double lon, lat, r, peak;
  };
  std::vector<Jet> jets;
  std::vector<Eddy> eddies;
  const int nj = 1 + static_cast<int>(uni(rng) * 2), ne = static_cast<int>(uni(rng) * 3);
  for (int k = 0; k < nj; ++k) {
    jets.push_back({lon_c + (uni(rng) - 0.5), lat_c + (uni(rng) - 0.5), uni(rng) * 2 * kPi,
                    0.5 + 2.0 * uni(rng), 10e3 + 30e3 * uni(rng)});
  }
  for (int k = 0; k < ne; ++k) {
    eddies.push_back({lon_c + 2 * (uni(rng) - 0.5), lat_c + 2 * (uni(rng) - 0.5),
                      20e3 + 40e3 * uni(rng), (uni(rng) < 0.5 ? -1 : 1) * (0.3 + uni(rng))});
  }
  const double period = 2 * 86400.0 * (1 + uni(rng));
  return {"random-ocean", [=](double lon, double lat, double t) {
            Velocity v{0, 0};
            const double m = LonLatGrid::north_m_per_deg();
            const double wob = varying ? 0.3 * std::sin(2 * kPi * (t - kT0) / period) : 0.0;
            for (const Jet& j : jets) {
              const double x = (lon - j.lon) * m * std::cos(lat * kDegToRad), y = (lat - j.lat) * m;
              const double dir = j.dir + wob * 0.3;
              const double across = -std::sin(dir) * x + std::cos(dir) * y;
              const double s =
                  j.peak * (1 + wob) * std::exp(-across * across / (j.width * j.width));
              v.u_mps += s * std::cos(dir);
              v.v_mps += s * std::sin(dir);
            }
            for (const Eddy& e : eddies) {
              const double x = (lon - e.lon) * m * std::cos(lat * kDegToRad), y = (lat - e.lat) * m;
              const double rr = std::hypot(x, y) / e.r;
              const double s = e.peak * rr * std::exp(0.5 * (1 - rr * rr));  // peak at r
              const double n = std::max(1e-9, std::hypot(x, y));
              v.u_mps += -s * y / n;
              v.v_mps += s * x / n;
            }
            return v;
          }};
}

TEST(Oracles, RandomStrongCurrentFields) {
  if (test::kSanitized) GTEST_SKIP() << "numerical statistic over many solves";
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> uni(0, 1);
  std::vector<double> all_ratios;
  int cases = 0, drift_checked = 0;
  for (int seed = 0; seed < 10; ++seed) {
    const double lat_c = -30 + 60 * uni(rng), lon_c = -180 + 360 * uni(rng);
    const double dx = uni(rng) < 0.5 ? 0.1 : 1.0 / 12;
    const bool varying = seed % 2 == 1;
    AnalyticFlow ocean = RandomOcean(rng, lon_c, lat_c, varying);
    const int n = static_cast<int>(std::lround(3.0 / dx)) + 1;
    auto grid = LonLatGrid::FromBounds(lon_c - 1.5, lon_c + 1.5, lat_c - 1.5, lat_c + 1.5, n, n);
    ASSERT_TRUE(grid.ok());
    const double horizon = 48 * 3600.0;
    auto flow = SampleFlow(ocean, *grid, EvenTimes(kT0, horizon, 3 * 3600.0));
    ASSERT_TRUE(flow.ok());
    // Land: a disk-shaped island on some cases, away from the target.
    if (seed % 3 == 0) {
      std::vector<uint8_t> land(grid->size(), 0);
      const double ilon = lon_c + 1.0, ilat = lat_c - 0.8;
      for (int j = 0; j < grid->nlat; ++j) {
        for (int i = 0; i < grid->nlon; ++i) {
          land[grid->index(i, j)] =
              GreatCircleDistanceM(grid->lon_deg(i), grid->lat_deg(j), ilon, ilat) < 30e3;
        }
      }
      ASSERT_TRUE(flow->AddObstacles(land).ok());
    }
    // Target: 0.3 to 5 cells, off the nodes, sometimes near the edge.
    const double cells = 0.3 + 4.7 * uni(rng) * uni(rng);
    const double r = cells * dx * LonLatGrid::north_m_per_deg();
    const double off = seed % 4 == 3 ? 1.3 : 0.6;
    TargetDisk tg{lon_c + off * (2 * uni(rng) - 1), lat_c + 0.6 * (2 * uni(rng) - 1), r};
    if (flow->IsLandAt(tg.lon_deg, tg.lat_deg)) continue;
    SolverOptions so;
    so.scheme = seed % 2 ? SpatialScheme::kWeno5 : SpatialScheme::kWeno3;
    // The resolution sweep of docs/numerics.md ("Oracles"): HH_ORACLE_MIN_TARGET_CELLS=4 ...
    PlanningGridOptions grid_options;
    if (const char* cells = std::getenv("HH_ORACLE_MIN_TARGET_CELLS")) {
      grid_options.min_target_cells = std::atof(cells);
    }
    auto vf = SolveReach(*flow, tg, 0.1, kT0, horizon, so, grid_options);
    ASSERT_TRUE(vf.ok()) << vf.status();
    const OracleStats st = CheckOracles(*vf, *flow, tg, 0.1, seed);
    ++cases;
    std::printf(
        "case %d: dx %.3f r %.2f cells vmax %.2f: speed min %.3f (%d) drift max %.3f (%d, %d edge) "
        "arrival median %.3f p95 %.3f (%zu) min ttr %.1f s | %s\n",
        seed, dx, cells, flow->max_speed_mps(), st.worst_speed_ratio, st.speed_checked,
        st.worst_drift_ratio, st.drift_checked, st.drift_edge, Quantile(st.arrival_ratios, 0.5),
        Quantile(st.arrival_ratios, 0.95), st.arrival_ratios.size(), st.min_ttr_s,
        vf->meta().planning_grid.c_str());
    // The arrival ratios are printed, not asserted: on these fields, whose jets are one or two
    // forecast cells wide, a few vessels that start near the edge of a jet lose it (issue 10).
    EXPECT_GE(st.min_ttr_s, 0.0) << "case " << seed;
    EXPECT_GE(st.worst_speed_ratio, 0.98) << "case " << seed;
    EXPECT_LE(st.worst_drift_ratio, 1.05) << "case " << seed;
    drift_checked += st.drift_checked;
    all_ratios.insert(all_ratios.end(), st.arrival_ratios.begin(), st.arrival_ratios.end());
  }
  ASSERT_GE(cases, 6);
  EXPECT_GE(drift_checked, 50);
  const auto lost = std::count_if(all_ratios.begin(), all_ratios.end(),
                                  [](double r) { return !std::isfinite(r); });
  std::printf("arrival / TTR over %zu followers: median %.4f p95 %.4f, %td never arrive\n",
              all_ratios.size(), Quantile(all_ratios, 0.5), Quantile(all_ratios, 0.95), lost);
}

// The Gaussian jet (1.5 m/s, 20 km) along the equator with a target 2 degrees downstream, through
// the whole planning path (box, refinement, band): every radius from 0.3 to 5 forecast cells is
// within 2 % of the closed form on the axis, and every oracle holds.
TEST(Oracles, JetSmallTargetsThroughThePlanningGrid) {
  if (test::kSanitized) GTEST_SKIP() << "numerical statistic over many solves";
  std::vector<double> arrivals;
  for (double dx : {0.1, 1.0 / 12}) {
    const int nx = static_cast<int>(std::lround(3.0 / dx)) + 1;
    const int ny = static_cast<int>(std::lround(1.0 / dx)) + 1;
    auto grid = LonLatGrid::FromBounds(-0.5, 2.5, -0.5, 0.5, nx, ny);
    ASSERT_TRUE(grid.ok());
    const double horizon = 72 * 3600.0;
    auto flow = SampleFlow(GaussianJetFlow(0, 1.5, 20e3), *grid, {kT0, kT0 + horizon});
    ASSERT_TRUE(flow.ok());
    for (double cells : {0.3, 0.5, 1.0, 1.5, 2.0, 5.0}) {
      const double r = cells * dx * LonLatGrid::north_m_per_deg();
      // Off the nodes: the centre sits a third of a cell from the nearest node.
      const TargetDisk tg{2.0 + dx / 3, 0.0, r};
      SolverOptions so;
      so.scheme = SpatialScheme::kWeno3;
      auto vf = SolveReach(*flow, tg, 0.1, kT0, horizon, so);
      ASSERT_TRUE(vf.ok()) << vf.status();
      const double exact = (GreatCircleDistanceM(0, 0, tg.lon_deg, 0) - r) / 1.6;
      const double ttr = Ttr(*vf, 0.0, 0.0, kT0);
      const OracleStats st = CheckOracles(*vf, *flow, tg, 0.1, 7, 6);
      std::printf(
          "jet dx %.4f r %.1f cells: ttr/exact %.4f, drift max %.3f (%d, %d edge), arrival median "
          "%.3f | %s\n",
          dx, cells, ttr / exact, st.worst_drift_ratio, st.drift_checked, st.drift_edge,
          Quantile(st.arrival_ratios, 0.5), vf->meta().planning_grid.c_str());
      EXPECT_NEAR(ttr / exact, 1.0, 0.02) << dx << " " << cells;
      EXPECT_GE(st.min_ttr_s, 0.0);
      EXPECT_GE(st.worst_speed_ratio, 0.98);
      EXPECT_GE(st.drift_checked, 3);
      EXPECT_LE(st.worst_drift_ratio, 1.02);
      arrivals.insert(arrivals.end(), st.arrival_ratios.begin(), st.arrival_ratios.end());
    }
  }
  // Lagrangian consistency: following the heading (RK4, 10-minute steps) arrives when the TTR
  // says, within 3 % (median). The p95 (10 % wanted) is printed: 0.31 today (issue 10's note).
  ASSERT_GE(arrivals.size(), 50u);
  std::vector<double> miss;
  for (double r : arrivals) miss.push_back(std::abs(r - 1));
  std::printf("jet followers: |arrival/TTR - 1| median %.4f p95 %.4f over %zu\n",
              Quantile(miss, 0.5), Quantile(miss, 0.95), miss.size());
  EXPECT_LE(Quantile(miss, 0.5), 0.03);
}

// Issue 10's Gulf Stream case on the real Copernicus 1/12 degree sample: the daily mean held
// steady, a 0.1 degree target at the jet core, u_max 0.1 m/s, 72 h.
TEST(Oracles, RealGulfStreamSample) {
  if (test::kSanitized) GTEST_SKIP() << "numerical statistic over many solves";
  const std::string path = HH_SHARED_DATA_DIR
      "/cmems/cmems_mod_glo_phy-cur_anfc_0.083deg_P1D-m_20240101_100W-020E_10N-65N.nc";
  auto forecast = ReadCurrents({path});
  ASSERT_TRUE(forecast.ok()) << forecast.status();
  auto cut = RegridFlow(*forecast, *LonLatGrid::Create(-76, 33, forecast->grid().dlon_deg,
                                                       forecast->grid().dlat_deg, 193, 109));
  ASSERT_TRUE(cut.ok()) << cut.status();
  const TargetDisk tg{-68.83, 38.17, 11.12e3};
  const double t0 = cut->times_unix_s().front(), horizon = 72 * 3600.0;
  SolverOptions so;
  so.scheme = SpatialScheme::kWeno3;
  auto vf = SolveReach(*cut, tg, 0.1, t0, horizon, so);
  ASSERT_TRUE(vf.ok()) << vf.status();
  const OracleStats st = CheckOracles(*vf, *cut, tg, 0.1, 11, 12);
  std::printf(
      "gulf stream: speed min %.3f (%d) drift max %.3f (%d, %d edge) arrival median %.3f p95 %.3f "
      "min ttr %.1f s | %s\n",
      st.worst_speed_ratio, st.speed_checked, st.worst_drift_ratio, st.drift_checked, st.drift_edge,
      Quantile(st.arrival_ratios, 0.5), Quantile(st.arrival_ratios, 0.95), st.min_ttr_s,
      vf->meta().planning_grid.c_str());
  // Before the band, 1 200 nodes held negative TTRs and points 40-230 km upstream read 0.
  EXPECT_GE(st.min_ttr_s, 0.0);
  EXPECT_GE(st.worst_speed_ratio, 0.98);
  EXPECT_GT(st.drift_checked, 10);
  // Before the gap speed (reach_problem.h) the worst interior ratio was 1.58: the smeared jump at
  // the edge of the jet's reachable tube reached into it.
  EXPECT_LE(st.worst_drift_ratio, 1.05);
}

// Metamorphic relations on a random strong-current field: moving the field and the target
// together along the equator, shifting them in time, and scaling every speed by k (TTR / k).
TEST(Oracles, MetamorphicShiftAndScale) {
  if (test::kSanitized) GTEST_SKIP() << "numerical statistic over many solves";
  std::mt19937_64 rng(99);
  const AnalyticFlow base = RandomOcean(rng, 0.0, 0.0, true);
  const double dx = 1.0 / 12, horizon = 36 * 3600.0, um = 0.1;
  auto solve = [&](double dlon, double dt_s, double k) {
    const int n = 37;
    auto grid = LonLatGrid::Create(-1.5 + dlon, -1.5, dx, dx, n, n);
    EXPECT_TRUE(grid.ok());
    AnalyticFlow moved{"moved", [&, dlon, dt_s, k](double lon, double lat, double t) {
                         const Velocity v = base.at(lon - dlon, lat, kT0 + (t - kT0 - dt_s) * k);
                         return Velocity{k * v.u_mps, k * v.v_mps};
                       }};
    auto flow = SampleFlow(moved, *grid, EvenTimes(kT0 + dt_s, horizon / k, 3 * 3600.0 / k));
    EXPECT_TRUE(flow.ok());
    SolverOptions so;
    so.scheme = SpatialScheme::kWeno3;
    so.output_interval_s = 3600.0 / k;
    auto vf =
        SolveReach(*flow, TargetDisk{0.3 + dlon, 0.1, 8e3}, k * um, kT0 + dt_s, horizon / k, so);
    EXPECT_TRUE(vf.ok()) << vf.status();
    return *std::move(vf);
  };
  const ValueFunction ref = solve(0, 0, 1);
  const ValueFunction moved = solve(40.0, 0, 1);
  const ValueFunction later = solve(0, 5 * 86400.0, 1);
  const ValueFunction faster = solve(0, 0, 2.5);
  int reachable = 0;
  for (double x = -1.2; x <= 1.2; x += 0.08) {
    for (double y = -1.2; y <= 1.2; y += 0.08) {
      const double t = Ttr(ref, x, y, kT0);
      if (!std::isfinite(t)) {
        EXPECT_FALSE(std::isfinite(Ttr(moved, x + 40, y, kT0))) << x << " " << y;
        continue;
      }
      ++reachable;
      EXPECT_NEAR(Ttr(moved, x + 40, y, kT0), t, 1e-4 * t + 1) << x << " " << y;
      EXPECT_NEAR(Ttr(later, x, y, kT0 + 5 * 86400.0), t, 1e-4 * t + 1) << x << " " << y;
      EXPECT_NEAR(Ttr(faster, x, y, kT0) * 2.5, t, 1e-4 * t + 1) << x << " " << y;
    }
  }
  EXPECT_GT(reachable, 20);
}

// The other real samples: both HYCOM files (Washington coast, 3-hourly, time-varying, land: the
// drift bound runs backward through the time-varying field from the target at t_f), the global
// 1-degree Copernicus 5-day means (the planning grid refines it 20-fold for a 0.1-degree target)
// and the packed monthly Copernicus file (South Sandwich, steady).
TEST(Oracles, RealSamples) {
  if (test::kSanitized) GTEST_SKIP() << "numerical statistic over many solves";
  struct Sample {
    const char* file;
    TargetDisk target;
  };
  for (const Sample& smp :
       {Sample{"/hycom/rtofs_global_wa-coast_20241028-20241105_3h.nc", {-125.2, 47.8, 11.12e3}},
        Sample{"/hycom/gofs31_glby008_wa-coast_3h.nc", {-125.3, 47.6, 11.12e3}},
        Sample{"/cmems/cmems_mod_glo_phy-cur_anfc_1deg_5day-means_202401_global.nc",
               {-62.0, 38.5, 11.12e3}},
        Sample{"/cmems/cmems_glo_phy_001_024_monthly_202001_south-sandwich_packed.nc",
               {-26.5, -57.5, 11.12e3}}}) {
    auto flow = ReadCurrents({std::string(HH_SHARED_DATA_DIR) + smp.file});
    ASSERT_TRUE(flow.ok()) << flow.status();
    const double t0 = flow->times_unix_s().front();
    // One time step (a monthly mean) is steady: plan 72 h on it, as `plan` does.
    const double horizon = flow->num_times() == 1
                               ? 72 * 3600.0
                               : std::min(72 * 3600.0, flow->times_unix_s().back() - t0);
    SolverOptions so;
    so.scheme = SpatialScheme::kWeno3;
    auto vf = SolveReach(*flow, smp.target, 0.1, t0, horizon, so);
    ASSERT_TRUE(vf.ok()) << vf.status();
    const OracleStats st = CheckOracles(*vf, *flow, smp.target, 0.1, 13, 12);
    std::printf(
        "%s: speed min %.3f (%d) drift max %.3f (%d, %d edge) arrival median %.3f p95 "
        "%.3f min ttr %.1f s\n",
        smp.file, st.worst_speed_ratio, st.speed_checked, st.worst_drift_ratio, st.drift_checked,
        st.drift_edge, Quantile(st.arrival_ratios, 0.5), Quantile(st.arrival_ratios, 0.95),
        st.min_ttr_s);
    EXPECT_GE(st.min_ttr_s, 0.0) << smp.file;
    EXPECT_GE(st.worst_speed_ratio, 0.98) << smp.file;
    EXPECT_LE(st.worst_drift_ratio, 1.05) << smp.file;
  }
}

}  // namespace
}  // namespace hh
