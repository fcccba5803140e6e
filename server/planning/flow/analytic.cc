#include "server/planning/flow/analytic.h"

#include <cmath>

namespace hh {

AnalyticFlow ZeroFlow() {
  return {"zero", [](double, double, double) { return Velocity{0, 0}; }};
}

AnalyticFlow UniformFlow(double u, double v) {
  return {"uniform", [u, v](double, double, double) { return Velocity{u, v}; }};
}

AnalyticFlow UniformOscillatingFlow(double u0, double v0, double du, double dv, double period_s,
                                    double t0) {
  return {"uniform-oscillating", [=](double, double, double t) {
            const double s = std::sin(2 * kPi * (t - t0) / period_s);
            return Velocity{u0 + du * s, v0 + dv * s};
          }};
}

AnalyticFlow RigidRotationFlow(double lon_c, double lat_c, double omega) {
  return {"rotation", [=](double lon, double lat, double) {
            const double x = kEarthRadiusM * std::cos(lat * kDegToRad) * (lon - lon_c) * kDegToRad;
            const double y = kEarthRadiusM * (lat - lat_c) * kDegToRad;
            return Velocity{-omega * y, omega * x};
          }};
}

AnalyticFlow LinearShearFlow(double k, double lat_ref) {
  return {"shear", [=](double, double lat, double) {
            return Velocity{k * kEarthRadiusM * (lat - lat_ref) * kDegToRad, 0};
          }};
}

AnalyticFlow DoubleGyreFlow(double lon0, double lon1, double lat0, double lat1, double peak,
                            double eps, double period_s, double t0) {
  const double a = peak / kPi;
  return {"double-gyre", [=](double lon, double lat, double t) {
            const double x = 2 * (lon - lon0) / (lon1 - lon0);
            const double y = (lat - lat0) / (lat1 - lat0);
            const double s = eps == 0 ? 0 : eps * std::sin(2 * kPi * (t - t0) / period_s);
            const double f = s * x * x + (1 - 2 * s) * x;
            const double dfdx = 2 * s * x + (1 - 2 * s);
            return Velocity{-kPi * a * std::sin(kPi * f) * std::cos(kPi * y),
                            kPi * a * std::cos(kPi * f) * std::sin(kPi * y) * dfdx};
          }};
}

AnalyticFlow HighwayFlow(double lat0, double lat1, double u, double v) {
  return {"highway", [=](double, double lat, double) {
            return (lat >= lat0 && lat <= lat1) ? Velocity{u, v} : Velocity{0, 0};
          }};
}

AnalyticFlow GaussianJetFlow(double lat_axis, double peak, double width_m) {
  return {"gaussian-jet", [=](double, double lat, double) {
            const double y = kEarthRadiusM * (lat - lat_axis) * kDegToRad / width_m;
            return Velocity{peak * std::exp(-y * y), 0};
          }};
}

absl::StatusOr<FlowField> SampleFlow(const AnalyticFlow& flow, const LonLatGrid& grid,
                                     std::vector<double> times) {
  const size_t n = grid.size();
  std::vector<float> u(n * times.size()), v(n * times.size());
  for (size_t k = 0; k < times.size(); ++k) {
    for (int j = 0; j < grid.nlat; ++j) {
      for (int i = 0; i < grid.nlon; ++i) {
        const Velocity w = flow.at(grid.lon_deg(i), grid.lat_deg(j), times[k]);
        u[k * n + grid.index(i, j)] = static_cast<float>(w.u_mps);
        v[k * n + grid.index(i, j)] = static_cast<float>(w.v_mps);
      }
    }
  }
  return FlowField::Create(grid, std::move(times), std::move(u), std::move(v),
                           "analytic:" + flow.kind);
}

std::vector<double> EvenTimes(double t0, double span_s, double step_s) {
  std::vector<double> t;
  const int n = static_cast<int>(std::floor(span_s / step_s + 1e-9));
  for (int k = 0; k <= n; ++k) t.push_back(t0 + k * step_s);
  if (t.back() < t0 + span_s - 1e-6) t.push_back(t0 + span_s);
  return t;
}

}  // namespace hh
