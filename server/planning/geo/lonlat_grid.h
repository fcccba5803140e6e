// LonLatGrid: a regular longitude/latitude grid in degrees.
//
// Contract: nodes are at lon0_deg + i*dlon_deg (i in [0, nlon)) and lat0_deg + j*dlat_deg
// (j in [0, nlat)), stored row-major with latitude as the slow axis: index = j*nlon + i.
// Rows always run south to north (dlat_deg > 0); readers flip north-to-south files.
// The grid knows the sphere metric (R = 6 371 000 m): one degree east is R*cos(lat)*pi/180
// metres, one degree north R*pi/180 metres. A planar metric (cos(lat) treated as 1) exists only
// to compare against planar closed forms in tests.
#ifndef HITCHHIKE_SERVER_PLANNING_GEO_LONLAT_GRID_H_
#define HITCHHIKE_SERVER_PLANNING_GEO_LONLAT_GRID_H_

#include <cstddef>

#include "absl/status/statusor.h"

namespace hh {

inline constexpr double kEarthRadiusM = 6371000.0;
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

enum class Metric { kSphere, kPlanar };

// A lon/lat rectangle (lon_max may exceed 180 for boxes across the antimeridian).
struct LonLatBox {
  double lon_min_deg = 0, lon_max_deg = 0, lat_min_deg = 0, lat_max_deg = 0;
  bool Contains(double lon_deg, double lat_deg) const;
};

struct LonLatGrid {
  double lon0_deg = 0;
  double lat0_deg = 0;
  double dlon_deg = 1;
  double dlat_deg = 1;
  int nlon = 0;
  int nlat = 0;
  Metric metric = Metric::kSphere;

  // Validates spacing, sizes and the latitude range (|lat| <= 89 deg, so cos(lat) > 0).
  static absl::StatusOr<LonLatGrid> Create(double lon0_deg, double lat0_deg, double dlon_deg,
                                           double dlat_deg, int nlon, int nlat,
                                           Metric metric = Metric::kSphere);
  // A grid covering [lon_min, lon_max] x [lat_min, lat_max] with the given node counts.
  static absl::StatusOr<LonLatGrid> FromBounds(double lon_min_deg, double lon_max_deg,
                                               double lat_min_deg, double lat_max_deg, int nlon,
                                               int nlat, Metric metric = Metric::kSphere);

  double lon_deg(int i) const { return lon0_deg + i * dlon_deg; }
  double lat_deg(int j) const { return lat0_deg + j * dlat_deg; }
  double lon_max_deg() const { return lon_deg(nlon - 1); }
  double lat_max_deg() const { return lat_deg(nlat - 1); }
  size_t size() const { return static_cast<size_t>(nlon) * static_cast<size_t>(nlat); }
  size_t index(int i, int j) const { return static_cast<size_t>(j) * nlon + i; }

  // cos(lat) of row j (1 for the planar metric).
  double cos_lat(int j) const;
  double cos_lat_at(double lat_deg) const;
  // Metres per degree east at row j, and per degree north.
  double east_m_per_deg(int j) const { return kEarthRadiusM * kDegToRad * cos_lat(j); }
  static constexpr double north_m_per_deg() { return kEarthRadiusM * kDegToRad; }

  // True if (lon, lat) lies inside the node hull, with `lon` taken modulo 360 when needed.
  bool Contains(double lon_deg, double lat_deg) const;
  // Fractional node coordinates of (lon, lat): x in [0, nlon-1], y in [0, nlat-1] when inside.
  // Longitude is wrapped into the grid's range first.
  double FracLon(double lon_deg) const;
  double FracLat(double lat_deg) const { return (lat_deg - lat0_deg) / dlat_deg; }
  // Wraps a longitude into [lon0_deg, lon0_deg + 360).
  double WrapLon(double lon_deg) const;

  bool SameNodes(const LonLatGrid& o, double tol_deg = 1e-9) const;
  // The node hull as a box.
  LonLatBox Box() const { return {lon0_deg, lon_max_deg(), lat0_deg, lat_max_deg()}; }
};

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_GEO_LONLAT_GRID_H_
