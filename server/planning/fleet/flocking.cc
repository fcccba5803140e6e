#include "server/planning/fleet/flocking.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "absl/strings/str_cat.h"
#include "server/planning/fleet/graph_metrics.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/geo/sphere.h"

namespace hh::fleet {
namespace {

constexpr double kMPerKm = 1000.0;

double RawConnectedSlope(double d_km, double r_km, double kappa) {
  const double q = d_km * (r_km - d_km);
  return -kappa * r_km * (r_km - 2 * d_km) / (q * q);
}

}  // namespace

absl::Status CheckFlockingOptions(const FlockingOptions& o) {
  if (!(o.r_com_m > 0) || !std::isfinite(o.r_com_m) || !(o.r_coll_m > 0) ||
      !(o.r_coll_m < o.r_com_m / 2)) {
    return absl::InvalidArgumentError(absl::StrCat("fleet ranges need 0 < R_coll (", o.r_coll_m,
                                                   " m) < R_com / 2 (R_com ", o.r_com_m, " m)"));
  }
  if (!(o.epsilon_m > 0) || !(o.epsilon_m < o.r_com_m / 2)) {
    return absl::InvalidArgumentError(
        absl::StrCat("hysteresis eps ", o.epsilon_m, " m must be in (0, R_com / 2)"));
  }
  if (!(o.kappa > 0) || !std::isfinite(o.kappa)) {
    return absl::InvalidArgumentError(absl::StrCat("kappa ", o.kappa, " must be > 0"));
  }
  if (!std::isnan(o.rho) && !std::isfinite(o.rho)) {
    return absl::InvalidArgumentError("rho must be finite (or unset for |u_perf|)");
  }
  if (!(o.grad_clip_m > 0) || !(o.grad_clip_m < o.epsilon_m) || !(o.grad_clip_m < o.r_coll_m)) {
    return absl::InvalidArgumentError(
        absl::StrCat("the gradient clip ", o.grad_clip_m, " m must be in (0, min(eps, R_coll))"));
  }
  if (!(o.max_position_age_s >= 0) || !(o.edge_state_max_age_s >= 0) ||
      !(o.at_risk_collision_m >= 0)) {
    return absl::InvalidArgumentError(
        "max_position_age_s, edge_state_max_age_s and at_risk_collision_m must be >= 0");
  }
  return absl::OkStatus();
}

double ConnectedPotential(double d_m, const FlockingOptions& o) {
  const double r = o.r_com_m / kMPerKm;
  const double d = std::clamp(d_m, o.grad_clip_m, o.r_com_m - o.grad_clip_m) / kMPerKm;
  return o.kappa * r / (d * (r - d));
}

double ConnectedSlopePerKm(double d_m, const FlockingOptions& o) {
  const double d = std::clamp(d_m, o.grad_clip_m, o.r_com_m - o.grad_clip_m);
  return RawConnectedSlope(d / kMPerKm, o.r_com_m / kMPerKm, o.kappa);
}

double DisconnectedPotential(double d_m, const FlockingOptions& o) {
  return std::sqrt(std::max(0.0, d_m - o.r_com_m + o.epsilon_m) / kMPerKm);
}

double DisconnectedSlopePerKm(double d_m, const FlockingOptions& o) {
  const double x = std::max(o.grad_clip_m, d_m - o.r_com_m + o.epsilon_m) / kMPerKm;
  return 1 / (2 * std::sqrt(x));
}

bool NextEdgeState(bool has_prior, bool prior_connected, double d_m, const FlockingOptions& o) {
  if (!has_prior) return d_m < o.r_com_m;
  return prior_connected ? d_m < o.r_com_m : d_m < o.r_com_m - o.epsilon_m;
}

double BlendWeight(double a, double rho) {
  const double x = a - rho;
  if (std::isnan(x)) return 0;
  if (x >= 0) return 1 / (1 + std::exp(-x));
  const double e = std::exp(x);
  return e / (1 + e);
}

FreshFleet SelectFresh(const std::vector<FleetVesselInput>& vessels, double max_position_age_s) {
  FreshFleet f;
  std::vector<double> lon, lat;
  for (size_t k = 0; k < vessels.size(); ++k) {
    if (vessels[k].position_age_s > max_position_age_s) continue;
    f.index.push_back(static_cast<int>(k));
    lon.push_back(vessels[k].lon_deg);
    lat.push_back(vessels[k].lat_deg);
  }
  f.geometry = ComputePairGeometry(lon, lat);
  return f;
}

absl::Status SetFleetMetrics(const std::vector<FleetVesselInput>& vessels, const FreshFleet& fresh,
                             double r_com_m, FleetAnswer* answer) {
  auto c = CommunicationGraph(fresh.geometry, r_com_m);
  if (!c.ok()) return c.status();
  answer->fresh_vessels = static_cast<int>(fresh.index.size());
  answer->lambda2 = c->lambda2;
  answer->components = c->components;
  if (c->closest_a >= 0) {
    const std::string& a = vessels[fresh.index[c->closest_a]].id;
    const std::string& b = vessels[fresh.index[c->closest_b]].id;
    answer->closest = ClosestPair{std::min(a, b), std::max(a, b), c->closest_m};
  }
  if (fresh.index.size() >= 2) {
    for (int i : c->isolated) answer->vessels[fresh.index[i]].isolated = true;
  }
  return absl::OkStatus();
}

absl::StatusOr<FleetAnswer> LisicHeadings(const std::vector<FleetVesselInput>& vessels,
                                          double now_unix_s, const FlockingOptions& o,
                                          EdgeState* state) {
  if (absl::Status s = CheckFlockingOptions(o); !s.ok()) return s;
  if (absl::Status s = CheckFleetInput(vessels); !s.ok()) return s;
  if (!std::isfinite(now_unix_s)) return absl::InvalidArgumentError("the query time is not finite");
  EdgeState empty;
  EdgeState& prior = state != nullptr ? *state : empty;
  if (std::isfinite(prior.updated_unix_s)) {
    if (now_unix_s < prior.updated_unix_s) {
      return absl::InvalidArgumentError(absl::StrCat("the query time ", now_unix_s,
                                                     " is before the edge state's update at ",
                                                     prior.updated_unix_s));
    }
    if (now_unix_s - prior.updated_unix_s > o.edge_state_max_age_s) prior.connected.clear();
  }
  const FreshFleet fresh = SelectFresh(vessels, o.max_position_age_s);
  const PairGeometry& g = fresh.geometry;
  const int n = g.n;

  FleetAnswer answer;
  answer.vessels.reserve(vessels.size());
  for (const FleetVesselInput& v : vessels) {
    answer.vessels.push_back(PerformanceAnswer(v));
    answer.vessels.back().stale = v.position_age_s > o.max_position_age_s;
  }
  // Edge states of the fresh pairs (eq. 8.9), visited in key order so that the prior state is
  // read by one forward walk and the next one is built by appending.
  std::vector<int> by_id(n);
  for (int i = 0; i < n; ++i) by_id[i] = i;
  std::sort(by_id.begin(), by_id.end(),
            [&](int a, int b) { return vessels[fresh.index[a]].id < vessels[fresh.index[b]].id; });
  std::vector<char> sigma(static_cast<size_t>(n) * n, 0);
  std::map<std::pair<std::string, std::string>, bool> next;
  auto it = prior.connected.begin();
  for (int p = 0; p < n; ++p) {
    for (int q = p + 1; q < n; ++q) {
      const int i = by_id[p], j = by_id[q];
      std::pair<std::string, std::string> key(vessels[fresh.index[i]].id,
                                              vessels[fresh.index[j]].id);
      while (it != prior.connected.end() && it->first < key) ++it;
      const bool has = it != prior.connected.end() && it->first == key;
      const bool s = NextEdgeState(has, has && it->second, g.Distance(i, j), o);
      sigma[g.At(i, j)] = sigma[g.At(j, i)] = s;
      next.emplace_hint(next.end(), std::move(key), s);
    }
  }
  // Pairs with a stale vessel still in the fleet keep their state.
  std::unordered_set<std::string> in_fleet, fresh_ids;
  for (const FleetVesselInput& v : vessels) in_fleet.insert(v.id);
  for (int i : fresh.index) fresh_ids.insert(vessels[i].id);
  for (const auto& [key, s] : prior.connected) {
    if (!in_fleet.count(key.first) || !in_fleet.count(key.second)) continue;
    if (fresh_ids.count(key.first) && fresh_ids.count(key.second)) continue;
    next.emplace(key, s);
  }
  // Safety control and blend.
  for (int i = 0; i < n; ++i) {
    double ge = 0, gn = 0;  // G_i, per km, east/north
    VesselAnswer& out = answer.vessels[fresh.index[i]];
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const size_t k = g.At(i, j);
      const double d = g.distance_m[k];
      const double slope = sigma[k] ? ConnectedSlopePerKm(d, o) : DisconnectedSlopePerKm(d, o);
      double ex = g.east[k], nx = g.north[k];
      if (ex == 0 && nx == 0) {
        // Coincident positions have no direction: split them east-west by input order.
        ex = fresh.index[i] < fresh.index[j] ? 1.0 : -1.0;
      }
      ge -= slope * ex;
      gn -= slope * nx;
      if (d < o.at_risk_collision_m || (sigma[k] && d >= o.r_com_m - o.epsilon_m)) {
        out.at_risk_with.push_back(vessels[fresh.index[j]].id);
      }
    }
    std::sort(out.at_risk_with.begin(), out.at_risk_with.end());
    const double a = std::hypot(ge, gn);
    if (!(a > 0)) continue;  // no safety direction: u_perf (c1 = 0)
    const FleetVesselInput& v = vessels[fresh.index[i]];
    const double rho = std::isnan(o.rho) ? v.perf_thrust_fraction : o.rho;
    const double c1 = BlendWeight(a, rho);
    const double hp = v.perf_heading_deg * kDegToRad;
    const double ue = c1 * (-ge / a) + (1 - c1) * v.perf_thrust_fraction * std::sin(hp);
    const double un = c1 * (-gn / a) + (1 - c1) * v.perf_thrust_fraction * std::cos(hp);
    const double mag = std::hypot(ue, un);
    out.c1 = c1;
    out.thrust_fraction = std::min(1.0, mag);
    out.heading_deg =
        mag > 0 ? NormalizeBearingDeg(std::atan2(ue, un) * kRadToDeg) : v.perf_heading_deg;
  }
  if (absl::Status s = SetFleetMetrics(vessels, fresh, o.r_com_m, &answer); !s.ok()) return s;
  if (state != nullptr) {
    state->connected = std::move(next);
    state->updated_unix_s = now_unix_s;
  }
  return answer;
}

}  // namespace hh::fleet
