#include "server/planning/flow/flow_field.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_format.h"

namespace hh {
namespace {

// The largest |(u, v)| over every node and time (land nodes hold zeros). Squares of floats are
// exact in double, so only the sum and the one square root round: within an ulp of std::hypot,
// which is several times slower.
double MaxSpeedMps(const std::vector<float>& u, const std::vector<float>& v) {
  double s2 = 0;
  for (size_t q = 0; q < u.size(); ++q) {
    const double a = u[q], b = v[q];
    s2 = std::max(s2, a * a + b * b);
  }
  return std::sqrt(s2);
}

}  // namespace

absl::StatusOr<FlowField> FlowField::Create(LonLatGrid grid, std::vector<double> times,
                                            std::vector<float> u, std::vector<float> v,
                                            std::string source_id) {
  const size_t n = grid.size();
  if (times.empty()) return absl::InvalidArgumentError("flow field has no time steps");
  for (size_t k = 1; k < times.size(); ++k) {
    if (!(times[k] > times[k - 1])) {
      return absl::InvalidArgumentError(
          absl::StrFormat("flow times must be strictly increasing (step %d)", k));
    }
  }
  if (u.size() != n * times.size() || v.size() != n * times.size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "flow arrays have %d/%d values, expected %d x %d", u.size(), v.size(), times.size(), n));
  }
  FlowField f;
  f.grid_ = grid;
  f.times_ = std::move(times);
  f.u_ = std::move(u);
  f.v_ = std::move(v);
  f.source_id_ = std::move(source_id);
  f.land_.assign(n, 0);
  const size_t nt = f.times_.size();
  for (size_t k = 0; k < nt; ++k) {
    for (size_t c = 0; c < n; ++c) {
      if (!std::isfinite(f.u_[k * n + c]) || !std::isfinite(f.v_[k * n + c])) f.land_[c] = 1;
    }
  }
  for (size_t k = 0; k < nt; ++k) {
    for (size_t c = 0; c < n; ++c) {
      if (f.land_[c]) f.u_[k * n + c] = f.v_[k * n + c] = 0;
    }
  }
  f.max_speed_mps_ = MaxSpeedMps(f.u_, f.v_);
  return f;
}

bool FlowField::CoversTime(double t) const {
  return steady() || (t >= times_.front() - 1e-6 && t <= times_.back() + 1e-6);
}

double FlowField::land_fraction() const {
  size_t c = 0;
  for (uint8_t l : land_) c += l;
  return land_.empty() ? 0.0 : static_cast<double>(c) / land_.size();
}

TimeBracket FlowField::Bracket(double t) const {
  TimeBracket b;
  const int nt = num_times();
  if (nt == 1 || t <= times_.front()) return b;
  if (t >= times_.back()) {
    b.k0 = b.k1 = nt - 1;
    return b;
  }
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  b.k1 = static_cast<int>(it - times_.begin());
  b.k0 = b.k1 - 1;
  b.w = (t - times_[b.k0]) / (times_[b.k1] - times_[b.k0]);
  return b;
}

bool FlowField::Sample(double lon, double lat, double t, Velocity* out) const {
  if (!grid_.Contains(lon, lat)) return false;
  const double x = std::clamp(grid_.FracLon(lon), 0.0, grid_.nlon - 1.0);
  const double y = std::clamp(grid_.FracLat(lat), 0.0, grid_.nlat - 1.0);
  const int i0 = std::min(static_cast<int>(x), grid_.nlon - 2);
  const int j0 = std::min(static_cast<int>(y), grid_.nlat - 2);
  const double fx = x - i0, fy = y - j0;
  const TimeBracket b = Bracket(t);
  const size_t c00 = grid_.index(i0, j0), c10 = c00 + 1, c01 = c00 + grid_.nlon, c11 = c01 + 1;
  auto bilinear = [&](const float* s) {
    return (1 - fy) * ((1 - fx) * s[c00] + fx * s[c10]) + fy * ((1 - fx) * s[c01] + fx * s[c11]);
  };
  out->u_mps = (1 - b.w) * bilinear(u_slice(b.k0)) + b.w * bilinear(u_slice(b.k1));
  out->v_mps = (1 - b.w) * bilinear(v_slice(b.k0)) + b.w * bilinear(v_slice(b.k1));
  return true;
}

bool FlowField::IsLandAt(double lon, double lat) const {
  if (!grid_.Contains(lon, lat)) return true;
  const int i = std::clamp(static_cast<int>(std::lround(grid_.FracLon(lon))), 0, grid_.nlon - 1);
  const int j = std::clamp(static_cast<int>(std::lround(grid_.FracLat(lat))), 0, grid_.nlat - 1);
  return IsLandNode(i, j);
}

absl::Status FlowField::AddObstacles(const std::vector<uint8_t>& mask) {
  if (mask.size() != land_.size()) {
    return absl::InvalidArgumentError("obstacle mask does not match the flow grid");
  }
  const size_t n = grid_.size();
  for (size_t c = 0; c < n; ++c) {
    if (!mask[c]) continue;
    land_[c] = 1;
    for (int k = 0; k < num_times(); ++k) {
      u_[k * n + c] = 0;
      v_[k * n + c] = 0;
    }
  }
  max_speed_mps_ = MaxSpeedMps(u_, v_);
  return absl::OkStatus();
}

absl::StatusOr<FlowField> ResampleFlow(const FlowField& flow, double grid_deg) {
  const LonLatGrid& src = flow.grid();
  if (!(grid_deg > 0) || !std::isfinite(grid_deg)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("--grid-deg must be positive, got %g", grid_deg));
  }
  const int nlon =
      static_cast<int>(std::floor((src.lon_max_deg() - src.lon0_deg) / grid_deg + 1e-9)) + 1;
  const int nlat =
      static_cast<int>(std::floor((src.lat_max_deg() - src.lat0_deg) / grid_deg + 1e-9)) + 1;
  auto dst =
      LonLatGrid::Create(src.lon0_deg, src.lat0_deg, grid_deg, grid_deg, nlon, nlat, src.metric);
  if (!dst.ok()) return dst.status();
  return RegridFlow(flow, *dst);
}

absl::StatusOr<FlowField> RegridFlow(const FlowField& flow, const LonLatGrid& dst) {
  const LonLatGrid& src = flow.grid();
  const double tol = 1e-6;
  if (!src.Contains(dst.lon0_deg, dst.lat0_deg) ||
      !src.Contains(dst.lon_max_deg(), dst.lat_max_deg()) ||
      src.FracLon(dst.lon_max_deg()) < src.FracLon(dst.lon0_deg) - tol) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "regrid target [%g, %g] x [%g, %g] is not inside the flow's grid [%g, %g] x [%g, %g]",
        dst.lon0_deg, dst.lon_max_deg(), dst.lat0_deg, dst.lat_max_deg(), src.lon0_deg,
        src.lon_max_deg(), src.lat0_deg, src.lat_max_deg()));
  }
  const size_t n = dst.size(), nt = flow.num_times();
  std::vector<float> u(n * nt), v(n * nt);
  for (int j = 0; j < dst.nlat; ++j) {
    const double y = std::clamp(src.FracLat(dst.lat_deg(j)), 0.0, src.nlat - 1.0);
    const int j0 = std::min(static_cast<int>(y), src.nlat - 2);
    const double fy = y - j0;
    for (int i = 0; i < dst.nlon; ++i) {
      const double x = std::clamp(src.FracLon(dst.lon_deg(i)), 0.0, src.nlon - 1.0);
      const int i0 = std::min(static_cast<int>(x), src.nlon - 2);
      const double fx = x - i0;
      const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
      const size_t cs[4] = {src.index(i0, j0), src.index(i0 + 1, j0), src.index(i0, j0 + 1),
                            src.index(i0 + 1, j0 + 1)};
      bool land = false;
      for (int q = 0; q < 4; ++q) land = land || (w[q] > 1e-9 && flow.land_mask()[cs[q]]);
      const size_t c = dst.index(i, j);
      for (size_t k = 0; k < nt; ++k) {
        double su = 0, sv = 0;
        for (int q = 0; q < 4; ++q) {
          su += w[q] * flow.u_slice(k)[cs[q]];
          sv += w[q] * flow.v_slice(k)[cs[q]];
        }
        const float nan = std::numeric_limits<float>::quiet_NaN();
        u[k * n + c] = land ? nan : static_cast<float>(su);
        v[k * n + c] = land ? nan : static_cast<float>(sv);
      }
    }
  }
  return FlowField::Create(dst, flow.times_unix_s(), std::move(u), std::move(v), flow.source_id());
}

}  // namespace hh
