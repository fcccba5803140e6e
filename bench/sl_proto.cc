// Prototype, not the product's solver: a semi-Lagrangian backward solve of the same multi-time
// reachability problem, to measure whether a scheme without the Lax-Friedrichs dissipation keeps
// the reachable tube's TTR independent of the horizon (docs/results.md, mission 33). It writes a
// value file in the product's conventions (J = t + TTR - T where reachable), so `hitchhike
// query` and `ttr_follow` read it.
//
// Scheme: the arrival time A(x, t) = t + TTR(x, t) obeys A(x, t) = min over headings of
// A(x + d_current + u_max dt e_k, t + dt), with d_current the Heun step of the current over dt
// (control-independent), e_k one of K unit headings, A bilinear over water corners at t + dt,
// and an arrival inside the step where the straight segment meets the disk. A = T + (distance
// outside the disk) / (u_max + max|v|) at T, as the product's terminal value.
//
// Usage: sl_proto --currents F... --target LON,LAT --radius-km R --u-max MPS --start RFC3339
//                 --horizon-hours H --out V.nc [--min-target-cells C] [--dt-minutes M]
//                 [--controls K]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "server/ingest/netcdf/netcdf_value.h"
#include "server/ingest/reader.h"
#include "server/planning/common/time_util.h"
#include "server/planning/flow/planning_grid.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/value_function.h"

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Bilinear over the water corners of the cell holding (x, y) (fractional node indices); inf if
// every corner with weight is an obstacle.
double Interp(const hh::LonLatGrid& g, const std::vector<double>& a,
              const std::vector<uint8_t>& obstacle, double x, double y) {
  x = std::clamp(x, 0.0, g.nlon - 1.0);
  y = std::clamp(y, 0.0, g.nlat - 1.0);
  const int i0 = std::min(static_cast<int>(x), g.nlon - 2);
  const int j0 = std::min(static_cast<int>(y), g.nlat - 2);
  const double fx = x - i0, fy = y - j0;
  const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
  double s = 0, ws = 0;
  for (int q = 0; q < 4; ++q) {
    const size_t c = g.index(i0 + (q & 1), j0 + (q >> 1));
    if (w[q] <= 0 || obstacle[c]) continue;
    s += w[q] * a[c];
    ws += w[q];
  }
  return ws > 1e-12 ? s / ws : kInf;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> currents;
  double tlon = NAN, tlat = NAN, radius_km = 0, u_max = 0, horizon_h = 0, cells = 2, dt_min = 60;
  int controls = 32;
  std::string start, out;
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    auto next = [&] { return a + 1 < argc ? std::string(argv[++a]) : std::string(); };
    if (s == "--currents") {
      while (a + 1 < argc && argv[a + 1][0] != '-') currents.push_back(argv[++a]);
    } else if (s == "--target") {
      if (std::sscanf(next().c_str(), "%lf,%lf", &tlon, &tlat) != 2) return 2;
    } else if (s == "--radius-km") {
      radius_km = std::atof(next().c_str());
    } else if (s == "--u-max") {
      u_max = std::atof(next().c_str());
    } else if (s == "--start") {
      start = next();
    } else if (s == "--horizon-hours") {
      horizon_h = std::atof(next().c_str());
    } else if (s == "--min-target-cells") {
      cells = std::atof(next().c_str());
    } else if (s == "--dt-minutes") {
      dt_min = std::atof(next().c_str());
    } else if (s == "--controls") {
      controls = std::atoi(next().c_str());
    } else if (s == "--out") {
      out = next();
    } else {
      std::fprintf(stderr, "unknown argument %s\n", s.c_str());
      return 2;
    }
  }
  auto t0 = hh::ParseRfc3339(start);
  if (currents.empty() || out.empty() || !t0.ok() || !(u_max > 0) || !(horizon_h > 0) ||
      !(radius_km > 0) || !(dt_min > 0) || controls < 4) {
    std::fprintf(stderr, "bad arguments (see the header of bench/sl_proto.cc)\n");
    return 2;
  }
  auto fc = hh::ReadForecast(currents, {});
  if (!fc.ok()) {
    std::fprintf(stderr, "%s\n", std::string(fc.status().message()).c_str());
    return 2;
  }
  const double horizon_s = horizon_h * 3600, radius_m = radius_km * 1000;
  hh::PlanningGridOptions po;
  po.min_target_cells = cells;
  auto pf = hh::PlanningFlowFor(fc->flow, tlon, tlat, radius_m, u_max, horizon_s, po);
  if (!pf.ok()) {
    std::fprintf(stderr, "%s\n", std::string(pf.status().message()).c_str());
    return 2;
  }
  const hh::FlowField& flow = pf->flow;
  const hh::LonLatGrid& g = flow.grid();
  const std::vector<uint8_t> obstacle = flow.land_mask();
  const double T = *t0 + horizon_s, gap_speed = u_max + flow.max_speed_mps();
  const int steps = static_cast<int>(std::ceil(horizon_s / (dt_min * 60) - 1e-9));
  const double dt = horizon_s / steps, mpd = hh::LonLatGrid::north_m_per_deg();
  std::vector<double> times(steps + 1);
  for (int k = 0; k <= steps; ++k) times[k] = *t0 + k * dt;
  times.back() = T;

  std::vector<double> dist_out(g.size());
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      dist_out[g.index(i, j)] =
          hh::GreatCircleDistanceM(g.lon_deg(i), g.lat_deg(j), tlon, tlat) - radius_m;
    }
  }
  std::vector<double> next(g.size()), cur(g.size());
  std::vector<float> values((steps + 1) * g.size());
  for (size_t c = 0; c < g.size(); ++c) next[c] = T + std::max(0.0, dist_out[c]) / gap_speed;
  auto store = [&](int k, const std::vector<double>& a) {
    for (size_t c = 0; c < g.size(); ++c) {
      values[k * g.size() + c] =
          obstacle[c] ? std::numeric_limits<float>::infinity() : static_cast<float>(a[c] - T);
    }
  };
  store(steps, next);
  std::vector<double> ce(controls), cn(controls);
  for (int q = 0; q < controls; ++q) {
    ce[q] = std::sin(2 * hh::kPi * q / controls);
    cn[q] = std::cos(2 * hh::kPi * q / controls);
  }
  const auto wall0 = std::chrono::steady_clock::now();
  for (int k = steps - 1; k >= 0; --k) {
    const double t = times[k], t1 = times[k + 1], h = t1 - t;
    for (int j = 0; j < g.nlat; ++j) {
      const double lat = g.lat_deg(j);
      for (int i = 0; i < g.nlon; ++i) {
        const size_t c = g.index(i, j);
        if (obstacle[c]) continue;
        if (dist_out[c] <= 0) {
          cur[c] = t;
          continue;
        }
        const double lon = g.lon_deg(i);
        const double epm = 1.0 / (mpd * std::cos(lat * hh::kDegToRad)), npm = 1.0 / mpd;
        hh::Velocity v1{0, 0}, v2{0, 0};
        flow.Sample(lon, lat, t, &v1);
        if (!flow.Sample(lon + v1.u_mps * h * epm, lat + v1.v_mps * h * npm, t1, &v2)) v2 = v1;
        const double de = 0.5 * (v1.u_mps + v2.u_mps) * h, dn = 0.5 * (v1.v_mps + v2.v_mps) * h;
        // The disk's centre in this node's tangent plane (metres east, north).
        const double ce_m = (tlon - lon) / epm, cn_m = (tlat - lat) / npm;
        double best = kInf;
        for (int q = 0; q < controls; ++q) {
          const double se = de + u_max * h * ce[q], sn = dn + u_max * h * cn[q];
          // Arrival inside the step: the segment meets the disk at fraction s.
          const double bb = se * se + sn * sn, bc = se * ce_m + sn * cn_m;
          const double cc = ce_m * ce_m + cn_m * cn_m - radius_m * radius_m;
          const double disc = bc * bc - bb * cc;
          if (bb > 0 && disc >= 0) {
            const double s = (bc - std::sqrt(disc)) / bb;
            if (s >= 0 && s <= 1) {
              best = std::min(best, t + s * h);
              continue;
            }
          }
          const double flon = lon + se * epm, flat = lat + sn * npm;
          if (!g.Contains(flon, flat)) continue;
          best = std::min(best, Interp(g, next, obstacle, g.FracLon(flon), g.FracLat(flat)));
        }
        // No heading stays in the domain: the terminal gap, as the product stores it.
        cur[c] = std::isfinite(best) ? std::max(best, t) : T + dist_out[c] / gap_speed;
      }
    }
    store(k, cur);
    std::swap(cur, next);
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  hh::ValueMeta meta;
  meta.kind = "reach";
  meta.target = hh::TargetDisk{tlon, tlat, radius_m};
  meta.u_max_mps = u_max;
  meta.gap_speed_mps = gap_speed;
  meta.spatial_scheme = "semi-lagrangian-prototype";
  meta.time_scheme = "heun";
  meta.planning_grid = pf->plan.note;
  meta.forecast_box = fc->flow.grid().Box();
  hh::ValueFunction vf(g, times, std::move(values), obstacle, meta);
  if (auto s = hh::WriteValueNetcdf(vf, out); !s.ok()) {
    std::fprintf(stderr, "%s\n", std::string(s.message()).c_str());
    return 2;
  }
  std::printf("sl_proto: %d x %d nodes, %d steps of %.0f s, %d headings, %.2f s; %s\n", g.nlon,
              g.nlat, steps, dt, controls, wall_s, pf->plan.note.c_str());
  return 0;
}
