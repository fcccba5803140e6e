// A synthetic mesoscale eddy field for benchmarks: Gaussian eddies of mixed sign drifting
// westward, rescaled so that the fastest current is exactly `peak_mps`.
#ifndef HITCHHIKE_BENCH_EDDY_FIELD_H_
#define HITCHHIKE_BENCH_EDDY_FIELD_H_

#include <cmath>
#include <random>
#include <vector>

#include "server/flow/analytic.h"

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
  AnalyticFlow flow{"eddies", [eddies, t0](double lon, double lat, double t) {
                      Velocity v;
                      for (const Eddy& e : eddies) {
                        const double lon_c =
                            e.lon - e.drift_mps * (t - t0) /
                                        (kEarthRadiusM * std::cos(e.lat * kDegToRad)) * kRadToDeg;
                        const double x =
                            kEarthRadiusM * std::cos(lat * kDegToRad) * (lon - lon_c) * kDegToRad;
                        const double y = kEarthRadiusM * (lat - e.lat) * kDegToRad;
                        const double q = (x * x + y * y) / (e.radius_m * e.radius_m);
                        const double s = e.speed * std::exp(0.5 - 0.5 * q) / e.radius_m;
                        v.u_mps += -s * y;
                        v.v_mps += s * x;
                      }
                      return v;
                    }};
  auto f = SampleFlow(flow, g, EvenTimes(t0, days * 86400.0, 3 * 3600.0));
  if (!f.ok()) return f;
  const double scale = peak_mps / f->max_speed_mps();
  std::vector<float> u(f->num_times() * g.size()), v(u.size());
  for (int k = 0; k < f->num_times(); ++k) {
    for (size_t c = 0; c < g.size(); ++c) {
      u[k * g.size() + c] = static_cast<float>(f->u_slice(k)[c] * scale);
      v[k * g.size() + c] = static_cast<float>(f->v_slice(k)[c] * scale);
    }
  }
  return FlowField::Create(g, f->times_unix_s(), std::move(u), std::move(v), "bench:eddies");
}

}  // namespace hh::bench

#endif  // HITCHHIKE_BENCH_EDDY_FIELD_H_
