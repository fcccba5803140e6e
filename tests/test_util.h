// Helpers shared by the solver tests: closed forms, grids and a closed-loop track integrator.
#ifndef HITCHHIKE_TESTS_TEST_UTIL_H_
#define HITCHHIKE_TESTS_TEST_UTIL_H_

#include <cmath>
#include <vector>

#include "server/flow/analytic.h"
#include "server/geo/lonlat_grid.h"
#include "server/geo/sphere.h"
#include "server/hj/heading.h"
#include "server/hj/value_function.h"

namespace hh::testing {

inline constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z

// Time-to-reach a disk of radius r (centre at offset d = c - x0, metres) moving at speed u in a
// constant current (vx, vy); negative when unreachable.
inline double ConstantCurrentTtr(double dx, double dy, double r, double u, double vx, double vy) {
  const double A = u * u - (vx * vx + vy * vy);
  const double B = r * u + dx * vx + dy * vy;
  const double C = dx * dx + dy * dy - r * r;
  if (C <= 0) return 0;
  const double disc = B * B + A * C;
  if (disc < 0) return -1;
  const double den = B + std::sqrt(disc);
  if (den <= 0) return -1;
  return C / den;
}

struct TrackPoint {
  double lon_deg, lat_deg, t_unix_s;
};

// Closed loop: RK4 on the true analytic field, control re-read from the value function at the
// start of every step and held over the step. Stops on arrival, at t_end, or outside the grid.
inline std::vector<TrackPoint> SimulateTrack(const ValueFunction& vf, const AnalyticFlow& truth,
                                             double lon, double lat, double t, double t_end,
                                             double dt_s) {
  std::vector<TrackPoint> track{{lon, lat, t}};
  const double um = vf.meta().u_max_mps;
  auto rate = [&](double x, double y, double tt, double ue, double un, double* dx, double* dy) {
    const Velocity v = truth.at(x, y, tt);
    *dx = (v.u_mps + ue) / (kEarthRadiusM * std::cos(y * kDegToRad)) * kRadToDeg;
    *dy = (v.v_mps + un) / kEarthRadiusM * kRadToDeg;
  };
  while (t < t_end - 1e-6) {
    auto ans = QueryPoint(vf, lon, lat, t);
    if (!ans.ok() || ans->in_target || ans->obstacle) break;
    double ue = 0, un = 0;
    if (ans->heading_deg) {
      const double h = *ans->heading_deg * kDegToRad;
      ue = um * ans->thrust_fraction * std::sin(h);
      un = um * ans->thrust_fraction * std::cos(h);
    }
    const double h = std::min(dt_s, t_end - t);
    double k1x, k1y, k2x, k2y, k3x, k3y, k4x, k4y;
    rate(lon, lat, t, ue, un, &k1x, &k1y);
    rate(lon + 0.5 * h * k1x, lat + 0.5 * h * k1y, t + 0.5 * h, ue, un, &k2x, &k2y);
    rate(lon + 0.5 * h * k2x, lat + 0.5 * h * k2y, t + 0.5 * h, ue, un, &k3x, &k3y);
    rate(lon + h * k3x, lat + h * k3y, t + h, ue, un, &k4x, &k4y);
    lon += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    lat += h / 6 * (k1y + 2 * k2y + 2 * k3y + k4y);
    t += h;
    track.push_back({lon, lat, t});
  }
  return track;
}

}  // namespace hh::testing

#endif  // HITCHHIKE_TESTS_TEST_UTIL_H_
