#include "server/ingest/bathy/coarsen.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"

namespace hh {
namespace {

constexpr double kSlackCells = 1e-9;
constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();

// Index arithmetic on the bathymetry grid, with longitude wrapping when it spans 360 deg.
class BathyIndex {
 public:
  explicit BathyIndex(const Bathymetry& b)
      : b_(b),
        g_(b.grid),
        periodic_(std::abs(g_.nlon * g_.dlon_deg - 360.0) < 0.5 * g_.dlon_deg),
        span_deg_((g_.nlon - 1) * g_.dlon_deg) {}

  bool periodic() const { return periodic_; }

  // Fractional column of a longitude, taken modulo 360 so that it falls inside, or as close as
  // possible to, the grid's longitude range.
  double X(double lon_deg) const {
    double d = std::fmod(lon_deg - g_.lon0_deg, 360.0);
    if (d < 0) d += 360.0;
    if (d > span_deg_ + 0.5 * (360.0 - span_deg_)) d -= 360.0;
    return d / g_.dlon_deg;
  }
  double Y(double lat_deg) const { return (lat_deg - g_.lat0_deg) / g_.dlat_deg; }

  // Column index for a possibly out-of-range i (wrapped when periodic, else clamped).
  int Col(int i) const {
    if (periodic_) return ((i % g_.nlon) + g_.nlon) % g_.nlon;
    return std::clamp(i, 0, g_.nlon - 1);
  }
  int Row(int j) const { return std::clamp(j, 0, g_.nlat - 1); }
  float At(int i, int j) const { return b_.elevation_m[g_.index(Col(i), Row(j))]; }

  bool Covers(double x, double y) const {
    const bool x_ok = periodic_ || (x >= -0.5 - kSlackCells && x <= g_.nlon - 0.5 + kSlackCells);
    return x_ok && y >= -0.5 - kSlackCells && y <= g_.nlat - 0.5 + kSlackCells;
  }

  float Bilinear(double x, double y) const {
    if (!periodic_) x = std::clamp(x, 0.0, g_.nlon - 1.0);
    y = std::clamp(y, 0.0, g_.nlat - 1.0);
    const int i0 = static_cast<int>(std::floor(x));
    const int j0 = std::min(static_cast<int>(std::floor(y)), g_.nlat - 2);
    const double fx = x - i0;
    const double fy = y - j0;
    const int i1 = periodic_ ? i0 + 1 : std::min(i0 + 1, g_.nlon - 1);
    const double v = (1 - fx) * (1 - fy) * At(i0, j0) + fx * (1 - fy) * At(i1, j0) +
                     (1 - fx) * fy * At(i0, j0 + 1) + fx * fy * At(i1, j0 + 1);
    return static_cast<float>(v);
  }

 private:
  const Bathymetry& b_;
  const LonLatGrid& g_;
  bool periodic_;
  double span_deg_;
};

}  // namespace

absl::StatusOr<std::vector<float>> CoarsenShallowest(const Bathymetry& bathy,
                                                     const LonLatGrid& planning_grid) {
  const LonLatGrid& bg = bathy.grid;
  if (bathy.elevation_m.size() != bg.size() || bg.nlon < 2 || bg.nlat < 2) {
    return absl::InvalidArgumentError("bathymetry values do not match its grid");
  }
  const LonLatGrid& p = planning_grid;
  if (p.nlon < 1 || p.nlat < 1) return absl::InvalidArgumentError("empty planning grid");
  const BathyIndex b(bathy);
  const double hx = 0.5 * p.dlon_deg / bg.dlon_deg;
  const double hy = 0.5 * p.dlat_deg / bg.dlat_deg;
  std::vector<float> out(p.size(), kNanF);
  for (int j = 0; j < p.nlat; ++j) {
    const double y = b.Y(p.lat_deg(j));
    const int jlo = std::max(0, static_cast<int>(std::ceil(y - hy - kSlackCells)));
    const int jhi = std::min(bg.nlat - 1, static_cast<int>(std::floor(y + hy + kSlackCells)));
    for (int i = 0; i < p.nlon; ++i) {
      const double x = b.X(p.lon_deg(i));
      if (!b.Covers(x, y)) {
        return absl::OutOfRangeError(absl::StrFormat(
            "planning node (%.4f, %.4f) is outside the bathymetry %s (lon %.4f..%.4f, lat "
            "%.4f..%.4f)",
            p.lon_deg(i), p.lat_deg(j), bathy.source, bg.lon0_deg, bg.lon_max_deg(), bg.lat0_deg,
            bg.lat_max_deg()));
      }
      int ilo = static_cast<int>(std::ceil(x - hx - kSlackCells));
      int ihi = static_cast<int>(std::floor(x + hx + kSlackCells));
      if (!b.periodic()) {
        ilo = std::max(ilo, 0);
        ihi = std::min(ihi, bg.nlon - 1);
      } else if (ihi - ilo >= bg.nlon) {
        ihi = ilo + bg.nlon - 1;
      }
      const float nearest =
          b.At(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
      bool nan = std::isnan(nearest);
      float best = nearest;
      if (ilo > ihi || jlo > jhi) {
        const float bl = b.Bilinear(x, y);
        nan = nan || std::isnan(bl);
        best = std::max(best, bl);
      } else {
        for (int jj = jlo; jj <= jhi && !nan; ++jj) {
          for (int ii = ilo; ii <= ihi; ++ii) {
            const float v = b.At(ii, jj);
            if (std::isnan(v)) {
              nan = true;
              break;
            }
            best = std::max(best, v);
          }
        }
      }
      out[p.index(i, j)] = nan ? kNanF : best;
    }
  }
  return out;
}

std::vector<uint8_t> ObstacleMask(const std::vector<float>& elevation_m, double min_depth_m) {
  const double threshold = -std::max(0.0, min_depth_m);
  std::vector<uint8_t> mask(elevation_m.size());
  for (size_t c = 0; c < elevation_m.size(); ++c) {
    const float e = elevation_m[c];
    mask[c] = (!(e < 0) || e > threshold) ? 1 : 0;  // NaN: !(e < 0) holds
  }
  return mask;
}

absl::Status AddBathymetryObstacles(FlowField* flow, const Bathymetry& bathy, double min_depth_m) {
  if (flow == nullptr) return absl::InvalidArgumentError("AddBathymetryObstacles: null flow");
  absl::StatusOr<std::vector<float>> elev = CoarsenShallowest(bathy, flow->grid());
  if (!elev.ok()) return elev.status();
  return flow->AddObstacles(ObstacleMask(*elev, min_depth_m));
}

}  // namespace hh
