// CF grid mappings (CF conventions appendix F): projected or rotated coordinates to geographic
// longitude/latitude and back, for readers of files that give 1-D projection_x/y_coordinate (or
// rotated grid_longitude/grid_latitude) and a grid_mapping variable instead of 2-D lon/lat.
//
// Contract:
// - Supported grid_mapping_name values: polar_stereographic, lambert_conformal_conic and
//   rotated_latitude_longitude (kSupportedMappings). Formulas are Snyder's (USGS PP 1395,
//   ch. 15 and 21) on an ellipsoid of eccentricity e (e = 0: the sphere); rotated pole is an exact
//   rotation of the sphere.
// - x, y are the file's coordinates: metres for the projections (false_easting/false_northing
//   included), degrees of rotated longitude/latitude for rotated_latitude_longitude.
// - Inverse(Forward(p)) == p to ~1e-9 deg inside the projection's domain; points outside it (e.g.
//   the opposite pole) give NaN.
// - Nothing throws; MakeProjection validates the parameters (InvalidArgument naming the bad one).
#ifndef HITCHHIKE_SERVER_INGEST_PROJECTION_H_
#define HITCHHIKE_SERVER_INGEST_PROJECTION_H_

#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"

namespace hh::ingest {

inline constexpr const char* kSupportedMappings =
    "polar_stereographic, lambert_conformal_conic, rotated_latitude_longitude";

// The CF attributes of a grid_mapping variable (NaN: absent).
struct MappingParams {
  std::string name;  // grid_mapping_name
  // Earth: semi_major_axis + inverse_flattening (or semi_minor_axis), or earth_radius; none of
  // them: WGS 84.
  double semi_major_m = 0, inverse_flattening = 0, semi_minor_m = 0, earth_radius_m = 0;
  double false_easting_m = 0, false_northing_m = 0;
  // Polar stereographic: straight_vertical_longitude_from_pole, latitude_of_projection_origin
  // (+-90), standard_parallel or scale_factor_at_projection_origin.
  // Lambert conformal conic: standard_parallel (1 or 2 values), longitude_of_central_meridian,
  // latitude_of_projection_origin.
  std::vector<double> standard_parallel_deg;
  double central_longitude_deg = 0;  // straight_vertical_... / longitude_of_central_meridian
  double origin_latitude_deg = 0;    // latitude_of_projection_origin
  double scale_factor = 0;           // scale_factor_at_projection_origin, 0 = absent
  // Rotated pole.
  double pole_latitude_deg = 90, pole_longitude_deg = 0, north_pole_grid_longitude_deg = 0;
};

class Projection {
 public:
  // (lon, lat) in degrees, lon in [-180, 180), of the file coordinate (x, y); NaN if none.
  std::pair<double, double> Inverse(double x, double y) const;
  // The file coordinate of (lon_deg, lat_deg); NaN if the point has none.
  std::pair<double, double> Forward(double lon_deg, double lat_deg) const;
  // "polar_stereographic (WGS 84 ellipsoid)" and the like, for the forecast's metadata.
  std::string Describe() const;

 private:
  friend absl::StatusOr<Projection> MakeProjection(const MappingParams& p);
  enum class Kind { kPolarStereo, kLambert, kRotatedPole };
  Kind kind_ = Kind::kRotatedPole;
  std::string earth_;
  double a_ = 0, e_ = 0;  // semi-major axis (m), eccentricity
  double x0_ = 0, y0_ = 0, lon0_ = 0;
  // Polar stereographic: south pole flag, rho = k_ * t(lat).
  bool south_ = false;
  double k_ = 0;
  // Lambert: cone constant, a*F, rho0.
  double n_ = 0, af_ = 0, rho0_ = 0;
  // Rotated pole: the tilt (90 - pole latitude) and the rotated longitude of the true pole.
  double sin_tilt_ = 0, cos_tilt_ = 1, lon_shift_ = 0;
};

absl::StatusOr<Projection> MakeProjection(const MappingParams& p);

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_PROJECTION_H_
