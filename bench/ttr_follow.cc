// ttr_follow: the Lagrangian-consistency sweep of issue 10 §4 on any value file. Samples water
// nodes of the first slice that the value function says are reachable, follows the heading from
// each on the currents it was planned on (SimulateClosedLoop: RK4, 10-minute steps, the heading
// re-read every step) and prints the arrival time over the predicted TTR: median, p10, p90, p95,
// the worst, and how many never arrived and why.
//
// Only starts whose TTR is at most --max-ttr-fraction (default 0.8) of the horizon are followed:
// a follower is stopped at the value function's end, so a start with a TTR near the horizon
// "never arrives" when it is a little late. Below the fraction, a follower that never arrives is
// more than 1/fraction late, and it enters the quantiles as infinitely late. The figures are
// also split by whether the start is near a jump of the TTR: a node within 2 cells that is
// unreachable or whose TTR differs by more than a quarter.
//
//   ttr_follow VALUE.nc CURRENTS.nc [CURRENTS.nc ...] [--stride N] [--min-ttr-hours H]
//              [--max-ttr-fraction F] [--at LON,LAT]
//   --at: one start only; prints its predicted TTR and the arrival. With TTR_FOLLOW_VERBOSE=1 in
//   the environment, --at prints the track and the sweep prints every start that never arrived.
//
// Exit code 0 on success, 2 on bad arguments or unreadable files.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "server/ingest/netcdf/netcdf_value.h"
#include "server/ingest/reader.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/value_function.h"
#include "server/sim/closed_loop.h"
#include "server/sim/eval/metrics.h"

using hh::eval::Quantile;

int main(int argc, char** argv) {
  std::vector<std::string> currents;
  std::string value_path;
  int stride = 4;
  double min_ttr_h = 3, max_ttr_fraction = 0.8;
  double at_lon = NAN, at_lat = NAN;
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    if (s == "--stride" && a + 1 < argc) {
      stride = std::atoi(argv[++a]);
    } else if (s == "--at" && a + 1 < argc) {
      if (std::sscanf(argv[++a], "%lf,%lf", &at_lon, &at_lat) != 2) return 2;
    } else if (s == "--min-ttr-hours" && a + 1 < argc) {
      min_ttr_h = std::atof(argv[++a]);
    } else if (s == "--max-ttr-fraction" && a + 1 < argc) {
      max_ttr_fraction = std::atof(argv[++a]);
    } else if (value_path.empty()) {
      value_path = s;
    } else {
      currents.push_back(s);
    }
  }
  if (value_path.empty() || currents.empty() || stride < 1) {
    std::fprintf(stderr,
                 "usage: ttr_follow VALUE.nc CURRENTS.nc... [--stride N] [--min-ttr-hours H] "
                 "[--max-ttr-fraction F] [--at LON,LAT]\n");
    return 2;
  }
  auto vf = hh::ReadValueNetcdf(value_path);
  if (!vf.ok()) {
    std::fprintf(stderr, "%s\n", std::string(vf.status().message()).c_str());
    return 2;
  }
  auto flow = hh::ReadCurrents(currents);
  if (!flow.ok()) {
    std::fprintf(stderr, "%s\n", std::string(flow.status().message()).c_str());
    return 2;
  }
  const hh::LonLatGrid& g = vf->grid();
  const double t0 = vf->t_start(), t1 = vf->t_end();
  auto truth = [&](double lon, double lat, double t) {
    hh::Velocity v{};
    flow->Sample(lon, lat, t, &v);
    return v;
  };
  auto land = [&](double lon, double lat) { return flow->IsLandAt(lon, lat); };
  if (!std::isnan(at_lon)) {
    if (!vf->CheckQuery(at_lon, at_lat, t0).ok()) return 2;
    const double j = vf->ValueAt(at_lon, at_lat, t0);
    const hh::Track tr = hh::SimulateClosedLoop(*vf, truth, land, at_lon, at_lat, t0, t1);
    if (getenv("TTR_FOLLOW_VERBOSE")) {
      for (size_t k = 0; k < tr.points.size(); k += 3) {
        const hh::TrackPoint& p = tr.points[k];
        hh::Velocity v{};
        flow->Sample(p.lon_deg, p.lat_deg, p.t_unix_s, &v);
        std::printf("%6.1f h %.4f,%.4f ttr %6.2f h heading %5.1f current %5.2f,%5.2f\n",
                    (p.t_unix_s - t0) / 3600, p.lon_deg, p.lat_deg, p.ttr_s / 3600, p.heading_deg,
                    v.u_mps, v.v_mps);
      }
    }
    std::printf("TTR %.2f h (J %.2f h); follower %s after %.2f h\n", (t1 + j - t0) / 3600, j / 3600,
                hh::TrackStatusName(tr.status).c_str(), (tr.points.back().t_unix_s - t0) / 3600);
    return 0;
  }
  std::vector<double> failed_ttr_over_horizon, ratios_smooth, ratios_near_jump;
  int failed[4] = {0, 0, 0, 0};  // by sim::Status (its four ends come first)
  double worst = 1, worst_lon = 0, worst_lat = 0, worst_ttr = 0;
  const float* s0 = vf->slice(0);
  for (int j = 0; j < g.nlat; j += stride) {
    for (int i = 0; i < g.nlon; i += stride) {
      if (vf->IsObstacleNode(i, j) || !(s0[g.index(i, j)] <= 0)) continue;
      const double lon = g.lon_deg(i), lat = g.lat_deg(j);
      const double ttr = t1 + s0[g.index(i, j)] - t0;
      if (ttr < min_ttr_h * 3600 || ttr > max_ttr_fraction * (t1 - t0)) continue;
      // Near a jump: a node within 2 cells is unreachable or differs from this TTR by more than
      // a quarter of it (in a current stronger than u_max the TTR jumps, and the grid smears a
      // jump over a few cells: a start there is ill-posed at this spacing).
      bool near_jump = false;
      for (int dj = -2; dj <= 2; ++dj) {
        for (int di = -2; di <= 2; ++di) {
          const int ii = i + di, jj = j + dj;
          if (ii < 0 || jj < 0 || ii >= g.nlon || jj >= g.nlat || vf->IsObstacleNode(ii, jj)) {
            continue;
          }
          const float sn = s0[g.index(ii, jj)];
          near_jump = near_jump || !(sn <= 0) || std::abs(t1 + sn - t0 - ttr) > 0.25 * ttr;
        }
      }
      std::vector<double>& bucket = near_jump ? ratios_near_jump : ratios_smooth;
      const hh::Track tr = hh::SimulateClosedLoop(*vf, truth, land, lon, lat, t0, t1);
      if (tr.status != hh::sim::Status::kSuccess) {
        bucket.push_back(std::numeric_limits<double>::infinity());
        ++failed[static_cast<int>(tr.status)];
        failed_ttr_over_horizon.push_back(ttr / (t1 - t0));
        if (getenv("TTR_FOLLOW_VERBOSE")) {
          const hh::TrackPoint& e = tr.points.back();
          const hh::TargetDisk& target = vf->meta().target;
          double min_gap_m = 1e30, min_gap_h = 0;
          for (const hh::TrackPoint& p : tr.points) {
            const double gap =
                hh::GreatCircleDistanceM(p.lon_deg, p.lat_deg, target.lon_deg, target.lat_deg) -
                target.radius_m;
            if (gap < min_gap_m) {
              min_gap_m = gap;
              min_gap_h = (p.t_unix_s - t0) / 3600;
            }
          }
          std::fprintf(stderr,
                       "fail %s start %.3f,%.3f ttr %.1f h; end %.3f,%.3f; closest %.0f m outside "
                       "at %.1f h\n",
                       hh::TrackStatusName(tr.status).c_str(), lon, lat, ttr / 3600, e.lon_deg,
                       e.lat_deg, min_gap_m, min_gap_h);
        }
        continue;
      }
      const double r = (tr.points.back().t_unix_s - t0) / ttr;
      bucket.push_back(r);
      if (std::abs(r - 1) > std::abs(worst - 1)) {
        worst = r;
        worst_lon = lon;
        worst_lat = lat;
        worst_ttr = ttr;
      }
    }
  }
  std::vector<double> ratios = ratios_smooth;
  ratios.insert(ratios.end(), ratios_near_jump.begin(), ratios_near_jump.end());
  const int never = static_cast<int>(failed_ttr_over_horizon.size());
  std::printf(
      "%zu followed (TTR %.0f-%.0f h), %d never arrived; arrival/TTR median %.3f p10 %.3f p90 %.3f "
      "p95 %.3f; worst "
      "%.3f at %.3f,%.3f (TTR %.1f h)\n",
      ratios.size(), min_ttr_h, max_ttr_fraction * (t1 - t0) / 3600, never, Quantile(ratios, 0.5),
      Quantile(ratios, 0.1), Quantile(ratios, 0.9), Quantile(ratios, 0.95), worst, worst_lon,
      worst_lat, worst_ttr / 3600);
  for (const auto& [name, r] : {std::pair{"away from jumps", &ratios_smooth},
                                std::pair{"near a jump", &ratios_near_jump}}) {
    const size_t late = std::count_if(r->begin(), r->end(), [](double x) { return std::isinf(x); });
    std::printf("  %s: %zu starts, %zu never arrived; median %.3f p10 %.3f p90 %.3f p95 %.3f\n",
                name, r->size(), late, Quantile(*r, 0.5), Quantile(*r, 0.1), Quantile(*r, 0.9),
                Quantile(*r, 0.95));
  }
  if (never > 0) {
    std::printf(
        "never arrived: %d timed out, %d stranded, %d left the grid; their TTR over the horizon "
        "median %.2f, min %.2f\n",
        failed[static_cast<int>(hh::sim::Status::kTimeout)],
        failed[static_cast<int>(hh::sim::Status::kStranded)],
        failed[static_cast<int>(hh::sim::Status::kOutOfDomain)],
        Quantile(failed_ttr_over_horizon, 0.5), Quantile(failed_ttr_over_horizon, 0.0));
  }
  return 0;
}
