// A synthetic mesoscale eddy field for benchmarks: Gaussian eddies of mixed sign drifting
// westward, rescaled so that the fastest current is exactly `peak_mps`. Each eddy is evaluated
// only within 5 radii (beyond that it is below 1e-5 of its peak), so large grids build quickly.
#ifndef HITCHHIKE_BENCH_EDDY_FIELD_H_
#define HITCHHIKE_BENCH_EDDY_FIELD_H_

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "server/planning/flow/analytic.h"

namespace hh::bench {

inline absl::StatusOr<FlowField> EddyField(const LonLatGrid& g, double t0, double days,
                                           double peak_mps, int num_eddies, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  struct Eddy {
    double lon, lat, radius_m, speed, drift_mps;
  };
  std::vector<Eddy> eddies;
  for (int e = 0; e < num_eddies; ++e) {
    eddies.push_back({g.lon0_deg + U(rng) * (g.lon_max_deg() - g.lon0_deg),
                      g.lat0_deg + U(rng) * (g.lat_max_deg() - g.lat0_deg), 30e3 + 120e3 * U(rng),
                      (U(rng) < 0.5 ? -1 : 1) * (0.3 + U(rng)), 0.02 + 0.05 * U(rng)});
  }
  const std::vector<double> times = EvenTimes(t0, days * 86400.0, 3 * 3600.0);
  const size_t n = g.size();
  std::vector<float> u(times.size() * n, 0.0f), v(times.size() * n, 0.0f);
  for (size_t k = 0; k < times.size(); ++k) {
    for (const Eddy& e : eddies) {
      const double coslat = std::cos(e.lat * kDegToRad);
      const double lon_c =
          e.lon - e.drift_mps * (times[k] - t0) / (kEarthRadiusM * coslat) * kRadToDeg;
      const double reach_deg = 5 * e.radius_m / (kEarthRadiusM * kDegToRad);
      const int i0 =
          std::max(0, static_cast<int>(std::floor(g.FracLon(lon_c - reach_deg / coslat))));
      const int i1 =
          std::min(g.nlon - 1, static_cast<int>(std::ceil(g.FracLon(lon_c + reach_deg / coslat))));
      const int j0 = std::max(0, static_cast<int>(std::floor(g.FracLat(e.lat - reach_deg))));
      const int j1 =
          std::min(g.nlat - 1, static_cast<int>(std::ceil(g.FracLat(e.lat + reach_deg))));
      for (int j = j0; j <= j1; ++j) {
        const double y = kEarthRadiusM * (g.lat_deg(j) - e.lat) * kDegToRad;
        const double cj = std::cos(g.lat_deg(j) * kDegToRad);
        for (int i = i0; i <= i1; ++i) {
          const double x = kEarthRadiusM * cj * (g.lon_deg(i) - lon_c) * kDegToRad;
          const double q = (x * x + y * y) / (e.radius_m * e.radius_m);
          if (q > 25) continue;
          const double s = e.speed * std::exp(0.5 - 0.5 * q) / e.radius_m;
          u[k * n + g.index(i, j)] += static_cast<float>(-s * y);
          v[k * n + g.index(i, j)] += static_cast<float>(s * x);
        }
      }
    }
  }
  double vmax = 0;
  for (size_t c = 0; c < u.size(); ++c) vmax = std::max(vmax, std::hypot<double>(u[c], v[c]));
  const float scale = static_cast<float>(peak_mps / vmax);
  for (size_t c = 0; c < u.size(); ++c) {
    u[c] *= scale;
    v[c] *= scale;
  }
  return FlowField::Create(g, times, std::move(u), std::move(v), "bench:eddies");
}

}  // namespace hh::bench

#endif  // HITCHHIKE_BENCH_EDDY_FIELD_H_
