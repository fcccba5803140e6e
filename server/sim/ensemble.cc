#include "server/sim/ensemble.h"

#include <cmath>
#include <limits>
#include <vector>

#include "absl/strings/str_format.h"
#include "server/sim/synth/random.h"

namespace hh::sim {

namespace {

// The streamfunction modes' velocity at local coordinates (x, y) in m and time t in s after the
// origin; `metric` = cos(phi0) / cos(phi) turns the x-derivative into the spherical one.
void SumModes(const std::vector<PerturbationMode>& modes, double x, double y, double t,
              double metric, double* u, double* v) {
  for (const PerturbationMode& md : modes) {
    const double s = md.amp * std::sin(md.kx * x + md.ky * y + md.phase + md.omega * t);
    *u += s * md.ky / md.kn;
    *v -= s * md.kx / md.kn * metric;
  }
}

}  // namespace

std::vector<PerturbationMode> DrawPerturbationModes(uint64_t seed, int member) {
  synth::Rng rng(synth::MixSeed(seed, static_cast<uint64_t>(member)));
  std::vector<PerturbationMode> modes;
  for (int m = 0; m < kPerturbationModes; ++m) {
    const double wavelength = rng.Uniform(kPerturbationMinWavelengthM, kPerturbationMaxWavelengthM);
    const double dir = rng.Uniform(0, 2 * kPi);
    const double k = 2 * kPi / wavelength;
    PerturbationMode md;
    md.kx = k * std::cos(dir);
    md.ky = k * std::sin(dir);
    md.kn = k;
    md.amp = rng.Uniform(0.5, 1.0);
    md.phase = rng.Uniform(0, 2 * kPi);
    const double period = rng.Uniform(2 * 86400.0, 10 * 86400.0);
    md.omega = (rng.Uniform() < 0.5 ? -1 : 1) * 2 * kPi / period;
    modes.push_back(md);
  }
  return modes;
}

PointPerturbation::PointPerturbation(double rmse_mps, uint64_t seed, int member, double lon0_deg,
                                     double lat0_deg, double t0_unix_s)
    : lon0_deg_(lon0_deg), phi0_(lat0_deg * kDegToRad), t0_unix_s_(t0_unix_s) {
  if (member < 1 || !(rmse_mps > 0)) return;
  modes_ = DrawPerturbationModes(seed, member);
  // Each mode's |velocity|^2 averages amp^2 / 2 over its phase (metric 1), and the phases are
  // independent, so the expected mean square of the sum is sum(amp^2) / 2.
  double ms = 0;
  for (const PerturbationMode& md : modes_) ms += 0.5 * md.amp * md.amp;
  scale_ = ms > 0 ? rmse_mps / std::sqrt(ms) : 0;
}

Velocity PointPerturbation::At(double lon_deg, double lat_deg, double t_unix_s) const {
  if (modes_.empty()) return Velocity{};
  const double cos0 = std::cos(phi0_);
  const double phi = lat_deg * kDegToRad;
  const double x = kEarthRadiusM * cos0 * (lon_deg - lon0_deg_) * kDegToRad;
  const double y = kEarthRadiusM * (phi - phi0_);
  double u = 0, v = 0;
  SumModes(modes_, x, y, t_unix_s - t0_unix_s_, cos0 / std::cos(phi), &u, &v);
  return Velocity{scale_ * u, scale_ * v};
}

absl::StatusOr<FlowField> PerturbFlow(const FlowField& base, double rmse_mps, uint64_t seed,
                                      int member) {
  if (member < 0) return absl::InvalidArgumentError("member must be >= 0");
  if (member == 0) return base;
  if (!std::isfinite(rmse_mps) || rmse_mps < 0) {
    return absl::InvalidArgumentError("error_rmse_mps must be finite and >= 0");
  }
  const LonLatGrid& g = base.grid();
  const size_t n = g.size();
  const int nt = base.num_times();
  const std::vector<uint8_t>& land = base.land_mask();

  const std::vector<PerturbationMode> modes = DrawPerturbationModes(seed, member);
  // Local coordinates: x = R cos(phi0) (lambda - lambda0), y = R (phi - phi0) (radians), so that
  // psi(lambda, phi) is a smooth function on the sphere and the spherical formulas below give an
  // exactly divergence-free velocity.
  const double phi0 = 0.5 * (g.lat_deg(0) + g.lat_max_deg()) * kDegToRad;
  const double cos0 = std::cos(phi0);
  const double t0 = base.times_unix_s().front();
  std::vector<float> du(n * nt, 0.0f), dv(n * nt, 0.0f);
  double sum2 = 0;
  size_t count = 0;
  for (int k = 0; k < nt; ++k) {
    const double t = base.times_unix_s()[k] - t0;
    for (int j = 0; j < g.nlat; ++j) {
      const double phi = g.lat_deg(j) * kDegToRad;
      const double y = kEarthRadiusM * (phi - phi0);
      const double metric = cos0 / std::cos(phi);
      for (int i = 0; i < g.nlon; ++i) {
        const size_t q = g.index(i, j);
        if (land[q]) continue;
        const double x = kEarthRadiusM * cos0 * (g.lon_deg(i) - g.lon0_deg) * kDegToRad;
        double u = 0, v = 0;
        SumModes(modes, x, y, t, metric, &u, &v);
        du[k * n + q] = static_cast<float>(u);
        dv[k * n + q] = static_cast<float>(v);
        sum2 += u * u + v * v;
        ++count;
      }
    }
  }
  const double raw = count > 0 ? std::sqrt(sum2 / count) : 0;
  const double scale = raw > 0 ? rmse_mps / raw : 0;
  std::vector<float> u(n * nt), v(n * nt);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int k = 0; k < nt; ++k) {
    const float* bu = base.u_slice(k);
    const float* bv = base.v_slice(k);
    for (size_t q = 0; q < n; ++q) {
      if (land[q]) {
        u[k * n + q] = v[k * n + q] = nan;
        continue;
      }
      u[k * n + q] = static_cast<float>(bu[q] + scale * du[k * n + q]);
      v[k * n + q] = static_cast<float>(bv[q] + scale * dv[k * n + q]);
    }
  }
  return FlowField::Create(g, base.times_unix_s(), std::move(u), std::move(v),
                           absl::StrFormat("%s+ensemble(seed=%d,member=%d,rmse=%g)",
                                           base.source_id(), seed, member, rmse_mps));
}

double FlowRmseMps(const FlowField& a, const FlowField& b) {
  if (!a.grid().SameNodes(b.grid()) || a.times_unix_s() != b.times_unix_s()) return -1;
  const size_t n = a.grid().size();
  double sum2 = 0;
  size_t count = 0;
  for (int k = 0; k < a.num_times(); ++k) {
    for (size_t q = 0; q < n; ++q) {
      if (a.land_mask()[q]) continue;
      const double du = double(a.u_slice(k)[q]) - b.u_slice(k)[q];
      const double dv = double(a.v_slice(k)[q]) - b.v_slice(k)[q];
      sum2 += du * du + dv * dv;
      ++count;
    }
  }
  return count > 0 ? std::sqrt(sum2 / count) : 0;
}

}  // namespace hh::sim
