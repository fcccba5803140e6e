#include "server/ingest/regrid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_format.h"
#include "server/ingest/errors.h"

namespace hh::ingest {
namespace {

struct P2 {
  double x, y;
};

// Solves p00 + a*e + b*f + a*b*g = t for (a, b) by Newton's method; false if it fails.
bool InverseBilinear(P2 p00, P2 p10, P2 p01, P2 p11, P2 t, double* a, double* b) {
  const P2 e{p10.x - p00.x, p10.y - p00.y}, f{p01.x - p00.x, p01.y - p00.y};
  const P2 g{p11.x - p10.x - p01.x + p00.x, p11.y - p10.y - p01.y + p00.y};
  double s = 0.5, r = 0.5;
  for (int it = 0; it < 20; ++it) {
    const double rx = p00.x + s * e.x + r * f.x + s * r * g.x - t.x;
    const double ry = p00.y + s * e.y + r * f.y + s * r * g.y - t.y;
    const double j11 = e.x + r * g.x, j12 = f.x + s * g.x;
    const double j21 = e.y + r * g.y, j22 = f.y + s * g.y;
    const double det = j11 * j22 - j12 * j21;
    if (!(std::abs(det) > 0)) return false;
    const double ds = (rx * j22 - ry * j12) / det, dr = (ry * j11 - rx * j21) / det;
    s -= ds;
    r -= dr;
    if (std::abs(ds) + std::abs(dr) < 1e-14) break;
  }
  *a = s;
  *b = r;
  return std::isfinite(s) && std::isfinite(r);
}

}  // namespace

absl::StatusOr<RegridPlan> PlanRegrid(const std::vector<double>& lon,
                                      const std::vector<double>& lat, int ny, int nx,
                                      double grid_deg, const std::vector<uint8_t>* valid) {
  const size_t n = static_cast<size_t>(ny) * nx;
  if (ny < 2 || nx < 2 || lon.size() != n || lat.size() != n) {
    return IngestError(IngestReason::kUnsupported, "curvilinear grid needs at least 2 x 2 nodes");
  }
  auto ok = [valid](size_t q) { return valid == nullptr || (*valid)[q] != 0; };
  double lon_min = 1e300, lon_max = -1e300, lat_min = 1e300, lat_max = -1e300;
  // The native resolution, in the target's units: per source cell with edges e_i, e_j in
  // (lon, lat) degrees (Jacobian J), the spacing of source nodes met moving along longitude is
  // 1 / |J^-1 (1, 0)| and along latitude 1 / |J^-1 (0, 1)| (the edge length for an orthogonal
  // cell at any rotation). The native spacing is the finer of their medians.
  std::vector<double> res_lon, res_lat;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const size_t q = static_cast<size_t>(j) * nx + i;
      if (!ok(q)) continue;
      if (!std::isfinite(lon[q]) || !std::isfinite(lat[q])) {
        return IngestError(IngestReason::kUnsupported, "curvilinear coordinates are not finite");
      }
      lon_min = std::min(lon_min, lon[q]);
      lon_max = std::max(lon_max, lon[q]);
      lat_min = std::min(lat_min, lat[q]);
      lat_max = std::max(lat_max, lat[q]);
      if (i + 1 < nx && j + 1 < ny && ok(q + 1) && ok(q + nx)) {
        const double a = std::remainder(lon[q + 1] - lon[q], 360.0), c = lat[q + 1] - lat[q];
        const double b = std::remainder(lon[q + nx] - lon[q], 360.0), e = lat[q + nx] - lat[q];
        const double det = std::abs(a * e - b * c);
        if (det > 0 && std::abs(lat[q]) <= 89.0) {
          res_lon.push_back(det / std::hypot(c, e));
          res_lat.push_back(det / std::hypot(a, b));
        }
      }
    }
  }
  if (res_lon.empty()) {
    return IngestError(IngestReason::kUnsupported,
                       "curvilinear grid has no cell of valid, distinct nodes");
  }
  auto median = [](std::vector<double>* x) {
    std::nth_element(x->begin(), x->begin() + x->size() / 2, x->end());
    return (*x)[x->size() / 2];
  };
  const double native = std::min(median(&res_lon), median(&res_lat));
  const double d = grid_deg > 0 ? grid_deg : native;
  if (!(d > 0)) return IngestError(IngestReason::kUnsupported, "curvilinear grid has no extent");
  lat_min = std::max(lat_min, -89.0);
  lat_max = std::min(lat_max, 89.0);
  const int nlon = static_cast<int>(std::floor((lon_max - lon_min) / d + 1e-9)) + 1;
  const int nlat = static_cast<int>(std::floor((lat_max - lat_min) / d + 1e-9)) + 1;
  if (static_cast<double>(nlon) * nlat > 1e8) {
    return IngestError(IngestReason::kUnsupported,
                       absl::StrFormat("regrid at %g deg would need %d x %d nodes", d, nlon, nlat));
  }
  absl::StatusOr<LonLatGrid> grid = LonLatGrid::Create(lon_min, lat_min, d, d, nlon, nlat);
  if (!grid.ok()) {
    return IngestError(IngestReason::kUnsupported, std::string(grid.status().message()));
  }
  RegridPlan plan;
  plan.grid = *grid;
  plan.native_deg = native;
  for (int c = 0; c < 4; ++c) {
    plan.src[c].assign(grid->size(), -1);
    plan.w[c].assign(grid->size(), 0.0);
  }
  constexpr double kEps = 1e-9;
  for (int j = 0; j + 1 < ny; ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      const int q[4] = {j * nx + i, j * nx + i + 1, (j + 1) * nx + i, (j + 1) * nx + i + 1};
      if (!ok(q[0]) || !ok(q[1]) || !ok(q[2]) || !ok(q[3])) continue;
      // Corners within 180 deg of the first one: a cell across the longitude seam of the
      // unwrapped range (a global or polar grid) stays compact and is matched at +-360.
      P2 p[4];
      double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
      for (int c = 0; c < 4; ++c) {
        p[c] = {lon[q[0]] + std::remainder(lon[q[c]] - lon[q[0]], 360.0), lat[q[c]]};
        x0 = std::min(x0, p[c].x);
        x1 = std::max(x1, p[c].x);
        y0 = std::min(y0, p[c].y);
        y1 = std::max(y1, p[c].y);
      }
      if (x1 - x0 > 180) continue;  // around a pole (poleward of the rows kept)
      const int ja = std::max(0, static_cast<int>(std::ceil((y0 - lat_min) / d - kEps)));
      const int jb = std::min(nlat - 1, static_cast<int>(std::floor((y1 - lat_min) / d + kEps)));
      for (double shift : {0.0, -360.0, 360.0}) {
        const int ia = std::max(0, static_cast<int>(std::ceil((x0 + shift - lon_min) / d - kEps)));
        const int ib =
            std::min(nlon - 1, static_cast<int>(std::floor((x1 + shift - lon_min) / d + kEps)));
        for (int tj = ja; tj <= jb; ++tj) {
          for (int ti = ia; ti <= ib; ++ti) {
            const size_t t = grid->index(ti, tj);
            if (plan.src[0][t] >= 0) continue;
            double a = 0, b = 0;
            if (!InverseBilinear(p[0], p[1], p[2], p[3],
                                 {grid->lon_deg(ti) - shift, grid->lat_deg(tj)}, &a, &b) ||
                a < -kEps || a > 1 + kEps || b < -kEps || b > 1 + kEps) {
              continue;
            }
            a = std::clamp(a, 0.0, 1.0);
            b = std::clamp(b, 0.0, 1.0);
            const double w[4] = {(1 - a) * (1 - b), a * (1 - b), (1 - a) * b, a * b};
            for (int c = 0; c < 4; ++c) {
              plan.src[c][t] = q[c];
              plan.w[c][t] = w[c];
            }
          }
        }
      }
    }
  }
  return plan;
}

void ApplyRegrid(const RegridPlan& plan, const double* src, float* dst) {
  const size_t n = plan.grid.size();
  for (size_t t = 0; t < n; ++t) {
    if (plan.src[0][t] < 0) {
      dst[t] = std::numeric_limits<float>::quiet_NaN();
      continue;
    }
    double v = 0;
    for (int c = 0; c < 4; ++c) v += plan.w[c][t] * src[plan.src[c][t]];
    dst[t] = static_cast<float>(v);  // NaN if any corner is land
  }
}

}  // namespace hh::ingest
