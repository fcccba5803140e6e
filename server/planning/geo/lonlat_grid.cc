#include "server/planning/geo/lonlat_grid.h"

#include <cmath>

#include "absl/strings/str_format.h"

namespace hh {

absl::StatusOr<LonLatGrid> LonLatGrid::Create(double lon0_deg, double lat0_deg, double dlon_deg,
                                              double dlat_deg, int nlon, int nlat, Metric metric) {
  if (!(dlon_deg > 0) || !(dlat_deg > 0) || !std::isfinite(dlon_deg) || !std::isfinite(dlat_deg)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("grid spacing must be positive, got %g x %g deg", dlon_deg, dlat_deg));
  }
  if (nlon < 2 || nlat < 2) {
    return absl::InvalidArgumentError(
        absl::StrFormat("grid needs at least 2 x 2 nodes, got %d x %d", nlon, nlat));
  }
  if (!std::isfinite(lon0_deg) || !std::isfinite(lat0_deg)) {
    return absl::InvalidArgumentError("grid origin is not finite");
  }
  const double lat_top = lat0_deg + (nlat - 1) * dlat_deg;
  if (lat0_deg < -89.0 || lat_top > 89.0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "grid latitudes [%g, %g] must stay within [-89, 89] deg", lat0_deg, lat_top));
  }
  if ((nlon - 1) * dlon_deg > 360.0 + 1e-9) {
    return absl::InvalidArgumentError("grid spans more than 360 deg of longitude");
  }
  LonLatGrid g;
  g.lon0_deg = lon0_deg;
  g.lat0_deg = lat0_deg;
  g.dlon_deg = dlon_deg;
  g.dlat_deg = dlat_deg;
  g.nlon = nlon;
  g.nlat = nlat;
  g.metric = metric;
  return g;
}

absl::StatusOr<LonLatGrid> LonLatGrid::FromBounds(double lon_min_deg, double lon_max_deg,
                                                  double lat_min_deg, double lat_max_deg, int nlon,
                                                  int nlat, Metric metric) {
  if (nlon < 2 || nlat < 2 || !(lon_max_deg > lon_min_deg) || !(lat_max_deg > lat_min_deg)) {
    return absl::InvalidArgumentError("grid bounds must be increasing with >= 2 nodes per axis");
  }
  return Create(lon_min_deg, lat_min_deg, (lon_max_deg - lon_min_deg) / (nlon - 1),
                (lat_max_deg - lat_min_deg) / (nlat - 1), nlon, nlat, metric);
}

double LonLatGrid::cos_lat(int j) const { return cos_lat_at(lat_deg(j)); }

double LonLatGrid::cos_lat_at(double lat) const {
  return metric == Metric::kPlanar ? 1.0 : std::cos(lat * kDegToRad);
}

double LonLatGrid::WrapLon(double lon) const {
  double d = std::fmod(lon - lon0_deg, 360.0);
  if (d < 0) d += 360.0;
  return lon0_deg + d;
}

double LonLatGrid::FracLon(double lon) const {
  double x = (lon - lon0_deg) / dlon_deg;
  if (x < -1e-9 || x > nlon - 1 + 1e-9) x = (WrapLon(lon) - lon0_deg) / dlon_deg;
  return x;
}

bool LonLatGrid::Contains(double lon, double lat) const {
  if (!std::isfinite(lon) || !std::isfinite(lat)) return false;
  const double x = FracLon(lon);
  const double y = FracLat(lat);
  const double eps = 1e-9;
  return x >= -eps && x <= nlon - 1 + eps && y >= -eps && y <= nlat - 1 + eps;
}

bool LonLatBox::Contains(double lon, double lat) const {
  if (!std::isfinite(lon) || !std::isfinite(lat)) return false;
  if (lat < lat_min_deg - 1e-9 || lat > lat_max_deg + 1e-9) return false;
  double d = std::fmod(lon - lon_min_deg, 360.0);
  if (d < 0) d += 360.0;
  return d <= lon_max_deg - lon_min_deg + 1e-9 || d >= 360.0 - 1e-9;
}

bool LonLatGrid::SameNodes(const LonLatGrid& o, double tol_deg) const {
  return nlon == o.nlon && nlat == o.nlat && std::abs(lon0_deg - o.lon0_deg) <= tol_deg &&
         std::abs(lat0_deg - o.lat0_deg) <= tol_deg &&
         std::abs(dlon_deg - o.dlon_deg) * nlon <= tol_deg * 10 &&
         std::abs(dlat_deg - o.dlat_deg) * nlat <= tol_deg * 10;
}

}  // namespace hh
