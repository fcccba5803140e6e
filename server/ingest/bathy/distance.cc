#include "server/ingest/bathy/distance.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "server/planning/geo/sphere.h"

namespace hh {

std::vector<float> DistanceToObstacleKm(const LonLatGrid& grid, const std::vector<uint8_t>& mask) {
  if (mask.size() != grid.size()) return {};
  const int nlon = grid.nlon;
  const int nlat = grid.nlat;
  // left[j][i] / right[j][i]: nearest obstacle column <= i / >= i in row j, or -1.
  std::vector<int> left(grid.size(), -1);
  std::vector<int> right(grid.size(), -1);
  std::vector<uint8_t> row_has(nlat, 0);
  for (int j = 0; j < nlat; ++j) {
    int last = -1;
    for (int i = 0; i < nlon; ++i) {
      if (mask[grid.index(i, j)]) last = i;
      left[grid.index(i, j)] = last;
    }
    row_has[j] = last >= 0;
    last = -1;
    for (int i = nlon - 1; i >= 0; --i) {
      if (mask[grid.index(i, j)]) last = i;
      right[grid.index(i, j)] = last;
    }
  }
  const double inf = std::numeric_limits<double>::infinity();
  const double m_per_deg = kEarthRadiusM * kDegToRad;
  std::vector<float> out(grid.size(), std::numeric_limits<float>::infinity());
  for (int j = 0; j < nlat; ++j) {
    for (int i = 0; i < nlon; ++i) {
      const size_t c = grid.index(i, j);
      if (mask[c]) {
        out[c] = 0;
        continue;
      }
      double best_m = inf;
      const double lon = grid.lon_deg(i);
      const double lat = grid.lat_deg(j);
      for (int dj = 0; dj < nlat; ++dj) {
        const double bound_m = dj * grid.dlat_deg * m_per_deg;
        if (bound_m > best_m) break;
        if (j - dj < 0 && j + dj >= nlat) break;
        const int rows[2] = {j - dj, j + dj};
        for (int r = 0; r < (dj == 0 ? 1 : 2); ++r) {
          const int jj = rows[r];
          if (jj < 0 || jj >= nlat || !row_has[jj]) continue;
          for (int ii : {left[grid.index(i, jj)], right[grid.index(i, jj)]}) {
            if (ii < 0) continue;
            best_m = std::min(best_m,
                              GreatCircleDistanceM(lon, lat, grid.lon_deg(ii), grid.lat_deg(jj)));
          }
        }
      }
      out[c] = static_cast<float>(best_m / 1000.0);
    }
  }
  return out;
}

double DistanceToObstacleKm(const LonLatGrid& grid, const std::vector<uint8_t>& mask,
                            double lon_deg, double lat_deg) {
  if (mask.size() != grid.size()) return std::numeric_limits<double>::quiet_NaN();
  const double m_per_deg = kEarthRadiusM * kDegToRad;
  double best_m = std::numeric_limits<double>::infinity();
  // The row nearest to the point's latitude first, then outwards on both sides.
  const int nearest = std::clamp(static_cast<int>(std::lround(grid.FracLat(lat_deg))), 0,
                                 std::max(0, grid.nlat - 1));
  int below = nearest, above = nearest + 1;
  while (below >= 0 || above < grid.nlat) {
    const double d_below = below >= 0 ? std::fabs(lat_deg - grid.lat_deg(below)) : 1e300;
    const double d_above = above < grid.nlat ? std::fabs(grid.lat_deg(above) - lat_deg) : 1e300;
    const int j = d_below <= d_above ? below-- : above++;
    // No point of row j is closer than the meridian distance to its latitude.
    if (std::min(d_below, d_above) * m_per_deg > best_m) break;
    for (int i = 0; i < grid.nlon; ++i) {
      if (!mask[grid.index(i, j)]) continue;
      best_m = std::min(best_m,
                        GreatCircleDistanceM(lon_deg, lat_deg, grid.lon_deg(i), grid.lat_deg(j)));
    }
  }
  return best_m / 1000.0;
}

}  // namespace hh
