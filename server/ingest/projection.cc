#include "server/ingest/projection.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace hh::ingest {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = kPi / 180;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// Snyder (15-9): the isometric-latitude function t of latitude phi (radians).
double Tsfn(double phi, double e) {
  const double es = e * std::sin(phi);
  return std::tan(kPi / 4 - phi / 2) / std::pow((1 - es) / (1 + es), e / 2);
}

// Snyder (14-15): m = cos(phi) / sqrt(1 - e^2 sin^2 phi).
double Msfn(double phi, double e) {
  const double es = e * std::sin(phi);
  return std::cos(phi) / std::sqrt(1 - es * es);
}

// Snyder (7-9): the latitude whose t is `t`, by iteration.
double PhiFromT(double t, double e) {
  double phi = kPi / 2 - 2 * std::atan(t);
  for (int it = 0; it < 30; ++it) {
    const double es = e * std::sin(phi);
    const double next = kPi / 2 - 2 * std::atan(t * std::pow((1 - es) / (1 + es), e / 2));
    if (std::abs(next - phi) < 1e-14) return next;
    phi = next;
  }
  return phi;
}

// Longitude in [-180, 180).
double WrapDeg(double lon) {
  double x = std::fmod(lon + 180.0, 360.0);
  if (x < 0) x += 360.0;
  return x - 180.0;
}

double WrapRad(double a) { return std::remainder(a, 2 * kPi); }

}  // namespace

absl::StatusOr<Projection> MakeProjection(const MappingParams& p) {
  Projection out;
  // The earth.
  if (p.earth_radius_m > 0) {
    out.a_ = p.earth_radius_m;
    out.e_ = 0;
    out.earth_ = absl::StrFormat("sphere of radius %.0f m", p.earth_radius_m);
  } else if (p.semi_major_m > 0) {
    out.a_ = p.semi_major_m;
    double e2 = 0;
    if (p.inverse_flattening > 0) {
      const double f = 1 / p.inverse_flattening;
      e2 = 2 * f - f * f;
    } else if (p.semi_minor_m > 0) {
      e2 = 1 - (p.semi_minor_m * p.semi_minor_m) / (p.semi_major_m * p.semi_major_m);
    }
    if (!(e2 >= 0 && e2 < 1)) {
      return absl::InvalidArgumentError("semi_minor_axis/inverse_flattening give no ellipsoid");
    }
    out.e_ = std::sqrt(e2);
    out.earth_ = e2 == 0 ? absl::StrFormat("sphere of radius %.0f m", out.a_)
                         : absl::StrFormat("ellipsoid a = %.1f m, e = %.8f", out.a_, out.e_);
  } else {
    out.a_ = 6378137.0;
    const double f = 1 / 298.257223563;
    out.e_ = std::sqrt(2 * f - f * f);
    out.earth_ = "WGS 84 ellipsoid (the file names no earth shape)";
  }
  out.x0_ = p.false_easting_m;
  out.y0_ = p.false_northing_m;
  out.lon0_ = p.central_longitude_deg * kRad;
  const double e = out.e_;
  if (p.name == "polar_stereographic") {
    out.kind_ = Projection::Kind::kPolarStereo;
    if (std::abs(std::abs(p.origin_latitude_deg) - 90) > 1e-6) {
      return absl::InvalidArgumentError(
          absl::StrCat("polar_stereographic needs latitude_of_projection_origin +90 or -90, got ",
                       p.origin_latitude_deg));
    }
    out.south_ = p.origin_latitude_deg < 0;
    const double lat_ts =
        p.standard_parallel_deg.empty() ? 90.0 : std::abs(p.standard_parallel_deg[0]);
    if (!p.standard_parallel_deg.empty() && !(lat_ts > 0 && lat_ts <= 90)) {
      return absl::InvalidArgumentError(
          absl::StrCat("polar_stereographic standard_parallel out of range: ", lat_ts));
    }
    if (lat_ts < 90 - 1e-9) {  // Snyder (21-34) with the true-scale latitude
      const double phc = lat_ts * kRad;
      out.k_ = out.a_ * Msfn(phc, e) / Tsfn(phc, e);
    } else {  // Snyder (21-33) with the scale factor at the pole
      const double k0 = p.scale_factor > 0 ? p.scale_factor : 1.0;
      out.k_ = 2 * out.a_ * k0 / std::sqrt(std::pow(1 + e, 1 + e) * std::pow(1 - e, 1 - e));
    }
  } else if (p.name == "lambert_conformal_conic") {
    out.kind_ = Projection::Kind::kLambert;
    if (p.standard_parallel_deg.empty() || p.standard_parallel_deg.size() > 2) {
      return absl::InvalidArgumentError(
          "lambert_conformal_conic needs one or two standard_parallel values");
    }
    const double p1 = p.standard_parallel_deg[0] * kRad;
    const double p2 = p.standard_parallel_deg.back() * kRad;
    if (!(std::abs(p1) < kPi / 2 && std::abs(p2) < kPi / 2)) {
      return absl::InvalidArgumentError("lambert_conformal_conic standard_parallel at a pole");
    }
    const double m1 = Msfn(p1, e), m2 = Msfn(p2, e), t1 = Tsfn(p1, e), t2 = Tsfn(p2, e);
    out.n_ = std::abs(p1 - p2) < 1e-10
                 ? std::sin(p1)
                 : (std::log(m1) - std::log(m2)) / (std::log(t1) - std::log(t2));
    if (!(std::abs(out.n_) > 1e-10)) {
      return absl::InvalidArgumentError(
          "lambert_conformal_conic standard parallels symmetric about the equator (a Mercator)");
    }
    out.af_ = out.a_ * m1 / (out.n_ * std::pow(t1, out.n_));
    out.rho0_ = out.af_ * std::pow(Tsfn(p.origin_latitude_deg * kRad, e), out.n_);
  } else if (p.name == "rotated_latitude_longitude") {
    out.kind_ = Projection::Kind::kRotatedPole;
    if (!(std::abs(p.pole_latitude_deg) <= 90)) {
      return absl::InvalidArgumentError(
          absl::StrCat("grid_north_pole_latitude out of range: ", p.pole_latitude_deg));
    }
    // The rotated system's origin meridian is 180 deg from the pole's longitude.
    out.lon0_ = (p.pole_longitude_deg + 180) * kRad;
    const double tilt = (90 - p.pole_latitude_deg) * kRad;
    out.sin_tilt_ = std::sin(tilt);
    out.cos_tilt_ = std::cos(tilt);
    out.lon_shift_ = p.north_pole_grid_longitude_deg;
    out.earth_ = "sphere (rotated pole)";
  } else {
    return absl::InvalidArgumentError(absl::StrCat("unsupported grid_mapping_name '", p.name,
                                                   "' (supported: ", kSupportedMappings, ")"));
  }
  return out;
}

std::pair<double, double> Projection::Forward(double lon_deg, double lat_deg) const {
  const double lam = lon_deg * kRad, phi = lat_deg * kRad;
  switch (kind_) {
    case Kind::kPolarStereo: {
      const double d = WrapRad(lam - lon0_);
      const double rho = k_ * Tsfn(south_ ? -phi : phi, e_);
      if (!std::isfinite(rho)) return {kNan, kNan};
      return {x0_ + rho * std::sin(d), y0_ + (south_ ? 1 : -1) * rho * std::cos(d)};
    }
    case Kind::kLambert: {
      const double t = Tsfn(phi, e_);
      const double rho = af_ * std::pow(t, n_);
      if (!std::isfinite(rho)) return {kNan, kNan};
      const double theta = n_ * WrapRad(lam - lon0_);
      return {x0_ + rho * std::sin(theta), y0_ + rho0_ - rho * std::cos(theta)};
    }
    case Kind::kRotatedPole: {
      const double x = std::cos(phi) * std::cos(lam), y = std::cos(phi) * std::sin(lam),
                   z = std::sin(phi);
      const double x1 = x * std::cos(lon0_) + y * std::sin(lon0_);
      const double y1 = -x * std::sin(lon0_) + y * std::cos(lon0_);
      const double x2 = x1 * cos_tilt_ + z * sin_tilt_;
      const double z2 = -x1 * sin_tilt_ + z * cos_tilt_;
      return {WrapDeg(std::atan2(y1, x2) / kRad + lon_shift_),
              std::asin(std::clamp(z2, -1.0, 1.0)) / kRad};
    }
  }
  return {kNan, kNan};
}

std::pair<double, double> Projection::Inverse(double x, double y) const {
  switch (kind_) {
    case Kind::kPolarStereo: {
      const double dx = x - x0_, dy = y - y0_;
      const double rho = std::hypot(dx, dy);
      const double phi = PhiFromT(rho / k_, e_);
      const double lam = lon0_ + (south_ ? std::atan2(dx, dy) : std::atan2(dx, -dy));
      return {WrapDeg(lam / kRad), (south_ ? -phi : phi) / kRad};
    }
    case Kind::kLambert: {
      double dx = x - x0_, dy = rho0_ - (y - y0_);
      const double rho = std::copysign(std::hypot(dx, dy), n_);
      if (n_ < 0) {
        dx = -dx;
        dy = -dy;
      }
      const double theta = std::atan2(dx, dy);
      if (rho == 0) return {WrapDeg(lon0_ / kRad), std::copysign(90.0, n_)};
      const double t = std::pow(rho / af_, 1 / n_);
      if (!std::isfinite(t)) return {kNan, kNan};
      return {WrapDeg((theta / n_ + lon0_) / kRad), PhiFromT(t, e_) / kRad};
    }
    case Kind::kRotatedPole: {
      const double lam = (x - lon_shift_) * kRad, phi = y * kRad;
      const double x2 = std::cos(phi) * std::cos(lam), y2 = std::cos(phi) * std::sin(lam),
                   z2 = std::sin(phi);
      const double x1 = x2 * cos_tilt_ - z2 * sin_tilt_;
      const double z = x2 * sin_tilt_ + z2 * cos_tilt_;
      const double gx = x1 * std::cos(lon0_) - y2 * std::sin(lon0_);
      const double gy = x1 * std::sin(lon0_) + y2 * std::cos(lon0_);
      return {WrapDeg(std::atan2(gy, gx) / kRad), std::asin(std::clamp(z, -1.0, 1.0)) / kRad};
    }
  }
  return {kNan, kNan};
}

std::string Projection::Describe() const {
  switch (kind_) {
    case Kind::kPolarStereo:
      return absl::StrCat("polar_stereographic (", south_ ? "south" : "north", " pole, ", earth_,
                          ")");
    case Kind::kLambert:
      return absl::StrCat("lambert_conformal_conic (", earth_, ")");
    case Kind::kRotatedPole:
      return "rotated_latitude_longitude";
  }
  return "";
}

}  // namespace hh::ingest
