// ttr_follow: the Lagrangian-consistency sweep of issue 10 §4 on any value file. Samples water
// nodes of the first slice that the value function says are reachable, follows the heading from
// each on the currents it was planned on (SimulateClosedLoop: RK4, 10-minute steps, the heading
// re-read every step) and prints the arrival time over the predicted TTR: median, p90, p95, max,
// and how many never arrived.
//
//   ttr_follow VALUE.nc CURRENTS.nc [CURRENTS.nc ...] [--stride N] [--min-ttr-hours H]
//              [--at LON,LAT]   (one start only: prints its predicted TTR and the arrival)
//
// Exit code 0 on success, 2 on bad arguments or unreadable files.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "server/eval/metrics.h"
#include "server/hj/value_function.h"
#include "server/ingest/reader.h"
#include "server/io/netcdf_value.h"
#include "server/sim/closed_loop.h"

using hh::eval::Quantile;

int main(int argc, char** argv) {
  std::vector<std::string> currents;
  std::string value_path;
  int stride = 4;
  double min_ttr_h = 3;
  double at_lon = NAN, at_lat = NAN;
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    if (s == "--stride" && a + 1 < argc) {
      stride = std::atoi(argv[++a]);
    } else if (s == "--at" && a + 1 < argc) {
      if (std::sscanf(argv[++a], "%lf,%lf", &at_lon, &at_lat) != 2) return 2;
    } else if (s == "--min-ttr-hours" && a + 1 < argc) {
      min_ttr_h = std::atof(argv[++a]);
    } else if (value_path.empty()) {
      value_path = s;
    } else {
      currents.push_back(s);
    }
  }
  if (value_path.empty() || currents.empty() || stride < 1) {
    std::fprintf(stderr,
                 "usage: ttr_follow VALUE.nc CURRENTS.nc... [--stride N] [--min-ttr-hours H]\n");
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
    std::printf("TTR %.2f h (J %.2f h); follower %s after %.2f h\n", (t1 + j - t0) / 3600, j / 3600,
                hh::TrackStatusName(tr.status).c_str(), (tr.points.back().t_unix_s - t0) / 3600);
    return 0;
  }
  std::vector<double> ratios;
  int never = 0;
  double worst = 1, worst_lon = 0, worst_lat = 0, worst_ttr = 0;
  const float* s0 = vf->slice(0);
  for (int j = 0; j < g.nlat; j += stride) {
    for (int i = 0; i < g.nlon; i += stride) {
      if (vf->IsObstacleNode(i, j) || !(s0[g.index(i, j)] <= 0)) continue;
      const double lon = g.lon_deg(i), lat = g.lat_deg(j);
      const double ttr = t1 + s0[g.index(i, j)] - t0;
      if (ttr < min_ttr_h * 3600) continue;
      const hh::Track tr = hh::SimulateClosedLoop(*vf, truth, land, lon, lat, t0, t1);
      if (tr.status != hh::TrackStatus::kArrived) {
        ++never;
        continue;
      }
      const double r = (tr.points.back().t_unix_s - t0) / ttr;
      ratios.push_back(r);
      if (std::abs(r - 1) > std::abs(worst - 1)) {
        worst = r;
        worst_lon = lon;
        worst_lat = lat;
        worst_ttr = ttr;
      }
    }
  }
  std::printf(
      "%zu followed, %d never arrived; arrival/TTR median %.3f p10 %.3f p90 %.3f p95 %.3f; worst "
      "%.3f at %.3f,%.3f (TTR %.1f h)\n",
      ratios.size(), never, Quantile(ratios, 0.5), Quantile(ratios, 0.1), Quantile(ratios, 0.9),
      Quantile(ratios, 0.95), worst, worst_lon, worst_lat, worst_ttr / 3600);
  return 0;
}
