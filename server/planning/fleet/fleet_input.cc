#include "server/planning/fleet/fleet_input.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "absl/strings/str_cat.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh::fleet {

absl::Status CheckFleetInput(const std::vector<FleetVesselInput>& vessels) {
  if (vessels.empty()) return absl::InvalidArgumentError("the fleet has no vessels");
  std::unordered_set<std::string> seen;
  for (size_t k = 0; k < vessels.size(); ++k) {
    const FleetVesselInput& v = vessels[k];
    if (v.id.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("vessel ", k, " has an empty id"));
    }
    if (!seen.insert(v.id).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("vessel id '", v.id, "' appears more than once in the fleet"));
    }
    if (!std::isfinite(v.lon_deg) || !std::isfinite(v.lat_deg) || v.lat_deg < -90 ||
        v.lat_deg > 90) {
      return absl::InvalidArgumentError(absl::StrCat("vessel '", v.id, "': position (", v.lon_deg,
                                                     ", ", v.lat_deg, ") is not a lon/lat"));
    }
    if (!std::isfinite(v.perf_heading_deg) || !(v.perf_thrust_fraction >= 0) ||
        !(v.perf_thrust_fraction <= 1)) {
      return absl::InvalidArgumentError(
          absl::StrCat("vessel '", v.id, "': performance heading ", v.perf_heading_deg,
                       " deg / thrust fraction ", v.perf_thrust_fraction,
                       " (needs a finite heading and a thrust fraction in [0, 1])"));
    }
    if (!(v.position_age_s >= 0) || !std::isfinite(v.position_age_s)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "vessel '", v.id, "': position age ", v.position_age_s, " s (needs a finite age >= 0)"));
    }
  }
  return absl::OkStatus();
}

PairGeometry ComputePairGeometry(const std::vector<double>& lon_deg,
                                 const std::vector<double>& lat_deg) {
  PairGeometry g;
  g.n = static_cast<int>(std::min(lon_deg.size(), lat_deg.size()));
  const size_t nn = static_cast<size_t>(g.n) * g.n;
  g.distance_m.assign(nn, 0.0);
  g.east.assign(nn, 0.0);
  g.north.assign(nn, 0.0);
  std::vector<double> sp(g.n), cp(g.n);
  for (int i = 0; i < g.n; ++i) {
    sp[i] = std::sin(lat_deg[i] * kDegToRad);
    cp[i] = std::cos(lat_deg[i] * kDegToRad);
  }
  for (int i = 0; i < g.n; ++i) {
    for (int j = i + 1; j < g.n; ++j) {
      // Haversine as geo/sphere.h's GreatCircleDistanceM, with the sines and cosines shared.
      const double dp = (lat_deg[j] - lat_deg[i]) * kDegToRad;
      const double dl = (lon_deg[j] - lon_deg[i]) * kDegToRad;
      const double sdp = std::sin(dp / 2), sdl = std::sin(dl / 2);
      const double a = sdp * sdp + cp[i] * cp[j] * sdl * sdl;
      const double d = 2 * kEarthRadiusM * std::asin(std::min(1.0, std::sqrt(a)));
      g.distance_m[g.At(i, j)] = g.distance_m[g.At(j, i)] = d;
      // Initial bearing i -> j (and j -> i) as InitialBearingDeg: east = y, north = x.
      const double sl = std::sin(dl), cl = std::cos(dl);
      const double y_ij = sl * cp[j], x_ij = cp[i] * sp[j] - sp[i] * cp[j] * cl;
      const double y_ji = -sl * cp[i], x_ji = cp[j] * sp[i] - sp[j] * cp[i] * cl;
      const double h_ij = std::hypot(y_ij, x_ij), h_ji = std::hypot(y_ji, x_ji);
      if (d > 0 && h_ij > 0) {
        g.east[g.At(i, j)] = y_ij / h_ij;
        g.north[g.At(i, j)] = x_ij / h_ij;
      }
      if (d > 0 && h_ji > 0) {
        g.east[g.At(j, i)] = y_ji / h_ji;
        g.north[g.At(j, i)] = x_ji / h_ji;
      }
    }
  }
  return g;
}

VesselAnswer PerformanceAnswer(const FleetVesselInput& v) {
  VesselAnswer a;
  a.id = v.id;
  a.heading_deg = v.perf_heading_deg;
  a.thrust_fraction = v.perf_thrust_fraction;
  a.perf_heading_deg = v.perf_heading_deg;
  a.perf_thrust_fraction = v.perf_thrust_fraction;
  return a;
}

}  // namespace hh::fleet
