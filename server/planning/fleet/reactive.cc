#include "server/planning/fleet/reactive.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "server/planning/fleet/flocking.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/geo/sphere.h"

namespace hh::fleet {

absl::Status CheckReactiveOptions(const ReactiveOptions& o) {
  if (!(o.r_com_m > 0) || !std::isfinite(o.r_com_m)) {
    return absl::InvalidArgumentError("the reactive R_com must be > 0");
  }
  if (!(o.delta_achieve_m > 0) || !(o.delta_achieve_m < o.delta_attract_m) ||
      !(o.delta_attract_m < o.delta_repel_m) || !(o.delta_repel_m < o.r_com_m)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "reactive thresholds need 0 < delta_achieve (", o.delta_achieve_m, ") < delta_attract (",
        o.delta_attract_m, ") < delta_repel (", o.delta_repel_m, ") < R_com (", o.r_com_m, ")"));
  }
  if (!(o.k1_mps >= 0) || !std::isfinite(o.k1_mps) || !(o.k2 >= 0) || !std::isfinite(o.k2) ||
      !(o.max_position_age_s >= 0)) {
    return absl::InvalidArgumentError("k1, k2 and max_position_age_s must be >= 0");
  }
  return absl::OkStatus();
}

namespace {

// Every vessel on its own u_perf, stale ones flagged, the fleet metrics set; *fresh (optional)
// gets the fresh vessels and their geometry.
absl::StatusOr<FleetAnswer> PerformanceAnswers(const std::vector<FleetVesselInput>& vessels,
                                               double r_com_m, double max_position_age_s,
                                               FreshFleet* fresh_out) {
  if (absl::Status s = CheckFleetInput(vessels); !s.ok()) return s;
  if (!(r_com_m > 0) || !(max_position_age_s >= 0)) {
    return absl::InvalidArgumentError("R_com must be > 0 and max_position_age_s >= 0");
  }
  FleetAnswer answer;
  for (const FleetVesselInput& v : vessels) {
    answer.vessels.push_back(PerformanceAnswer(v));
    answer.vessels.back().stale = v.position_age_s > max_position_age_s;
  }
  FreshFleet fresh = SelectFresh(vessels, max_position_age_s);
  if (absl::Status s = SetFleetMetrics(vessels, fresh, r_com_m, &answer); !s.ok()) return s;
  if (fresh_out != nullptr) *fresh_out = std::move(fresh);
  return answer;
}

}  // namespace

absl::StatusOr<FleetAnswer> UncoordinatedHeadings(const std::vector<FleetVesselInput>& vessels,
                                                  double r_com_m, double max_position_age_s) {
  return PerformanceAnswers(vessels, r_com_m, max_position_age_s, nullptr);
}

absl::StatusOr<FleetAnswer> ReactiveHeadings(const std::vector<FleetVesselInput>& vessels,
                                             double u_max_mps, const ReactiveOptions& o) {
  if (absl::Status s = CheckReactiveOptions(o); !s.ok()) return s;
  if (!(u_max_mps > 0) || !std::isfinite(u_max_mps)) {
    return absl::InvalidArgumentError(absl::StrCat("u_max ", u_max_mps, " m/s must be > 0"));
  }
  FreshFleet fresh;
  auto answer = PerformanceAnswers(vessels, o.r_com_m, o.max_position_age_s, &fresh);
  if (!answer.ok()) return answer.status();
  const PairGeometry& g = fresh.geometry;
  const double r2 = o.r_com_m * o.r_com_m;
  auto sign = [&](double gx) {
    if (gx <= -o.delta_repel_m * o.delta_repel_m) return -1;
    if (gx >= -o.delta_attract_m * o.delta_attract_m) return 1;
    return 0;
  };
  for (int i = 0; i < g.n; ++i) {
    VesselAnswer& out = answer->vessels[fresh.index[i]];
    const FleetVesselInput& v = vessels[fresh.index[i]];
    int nb[2] = {-1, -1};
    for (int j = 0; j < g.n; ++j) {
      if (j == i) continue;
      const double d = g.Distance(i, j);
      if (nb[0] < 0 || d < g.Distance(i, nb[0])) {
        nb[1] = nb[0];
        nb[0] = j;
      } else if (nb[1] < 0 || d < g.Distance(i, nb[1])) {
        nb[1] = j;
      }
    }
    out.mode = "go-to-goal";
    if (nb[0] < 0) continue;
    double fe = 0, fn = 0;
    bool any = false, achieve = true;
    for (int x : nb) {
      if (x < 0) continue;
      const double d = g.Distance(i, x);
      const double gx = d * d - r2;
      const int s = sign(gx);
      any |= s != 0;
      achieve &= gx > -o.delta_achieve_m * o.delta_achieve_m;
      double ex = g.east[g.At(i, x)], nx = g.north[g.At(i, x)];
      if (ex == 0 && nx == 0) ex = fresh.index[i] < fresh.index[x] ? 1.0 : -1.0;
      fe += s * ex;
      fn += s * nx;
    }
    if (!any) continue;
    double ue = o.k1_mps / u_max_mps * fe, un = o.k1_mps / u_max_mps * fn;
    if (achieve) {
      out.mode = "achieve";
    } else {
      out.mode = "maintain";
      const double hp = v.perf_heading_deg * kDegToRad;
      ue += o.k2 * v.perf_thrust_fraction * std::sin(hp);
      un += o.k2 * v.perf_thrust_fraction * std::cos(hp);
    }
    const double mag = std::hypot(ue, un);
    out.thrust_fraction = std::min(1.0, mag);
    out.heading_deg =
        mag > 0 ? NormalizeBearingDeg(std::atan2(ue, un) * kRadToDeg) : v.perf_heading_deg;
  }
  return answer;
}

}  // namespace hh::fleet
