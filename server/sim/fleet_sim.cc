#include "server/sim/fleet_sim.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "server/planning/fleet/graph_metrics.h"
#include "server/planning/geo/sphere.h"
#include "server/sim/kinematics.h"

namespace hh::sim {

const std::vector<std::string>& CoordinationNames() {
  static const std::vector<std::string> names = {"uncoordinated", "reactive", "lisic"};
  return names;
}

std::string CoordinationName(Coordination c) { return CoordinationNames()[static_cast<int>(c)]; }

absl::StatusOr<Coordination> ParseCoordination(const std::string& name) {
  const auto& names = CoordinationNames();
  for (size_t k = 0; k < names.size(); ++k) {
    if (names[k] == name) return static_cast<Coordination>(k);
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown coordination '", name, "' (known: ", absl::StrJoin(names, ", "), ")"));
}

namespace {

struct Vessel {
  VesselState s;
  bool arrived = false, lost = false;
  double centre_m = 0;
};

}  // namespace

absl::StatusOr<FleetSimResult> SimulateFleet(const std::vector<Mission>& missions,
                                             const FlowField& truth, ForecastSource& forecasts,
                                             const std::vector<Controller*>& policies,
                                             const FleetSimOptions& o,
                                             const std::vector<std::string>& given_ids) {
  const size_t n = missions.size();
  if (n == 0) return absl::InvalidArgumentError("a fleet simulation needs at least one vessel");
  if (policies.size() != n || (!given_ids.empty() && given_ids.size() != n)) {
    return absl::InvalidArgumentError(
        absl::StrCat(n, " missions need as many policies (got ", policies.size(), ") and ids"));
  }
  if (!(o.sim.dt_s > 0)) return absl::InvalidArgumentError("dt_s must be > 0");
  if (absl::Status s = fleet::CheckFlockingOptions(o.flocking); !s.ok()) return s;
  if (absl::Status s = fleet::CheckReactiveOptions(o.reactive); !s.ok()) return s;
  const Mission& m0 = missions[0];
  for (size_t k = 0; k < n; ++k) {
    const Mission& m = missions[k];
    if (policies[k] == nullptr) return absl::InvalidArgumentError("a null policy");
    if (m.start_unix_s != m0.start_unix_s || m.t_max_s != m0.t_max_s) {
      return absl::InvalidArgumentError("every vessel of a fleet starts together with one t_max");
    }
    if (!(m.t_max_s > 0) || !(m.u_max_mps > 0) || !(m.target.radius_m > 0)) {
      return absl::InvalidArgumentError("t_max, u_max and the target radius must be > 0");
    }
    if (!truth.grid().Contains(m.start_lon_deg, m.start_lat_deg) ||
        !truth.CoversTime(m.start_unix_s)) {
      return absl::OutOfRangeError(
          absl::StrCat("vessel ", k, " starts outside the truth's grid or time span"));
    }
    if (truth.IsLandAt(m.start_lon_deg, m.start_lat_deg)) {
      return absl::InvalidArgumentError(absl::StrCat("vessel ", k, " starts on land"));
    }
  }
  std::vector<std::string> ids = given_ids;
  for (size_t k = 0; ids.size() < n; ++k) ids.push_back(absl::StrCat("v", k));

  FleetSimResult res;
  res.vessels.resize(n);
  std::vector<Vessel> v(n);
  for (size_t k = 0; k < n; ++k) {
    const Mission& m = missions[k];
    v[k].s = VesselState{m.start_lon_deg, m.start_lat_deg, m.start_unix_s};
    v[k].centre_m =
        GreatCircleDistanceM(m.start_lon_deg, m.start_lat_deg, m.target.lon_deg, m.target.lat_deg);
    res.vessels[k].min_distance_m = std::max(0.0, v[k].centre_m - m.target.radius_m);
    if (v[k].centre_m <= m.target.radius_m) {
      v[k].arrived = true;
      res.vessels[k].status = Status::kSuccess;
      res.vessels[k].arrival_unix_s = m.start_unix_s;
    }
  }
  double t = m0.start_unix_s;
  const double t_end = m0.start_unix_s + m0.t_max_s;
  const std::vector<double> issues = IssueTimes(t, t_end, o.sim);
  size_t next_issue = 0;
  std::string last_cycle_id;
  fleet::EdgeState edges;
  fleet::IpmAccumulator ipm;

  // The metrics of the active vessels now; returns their indices.
  auto measure = [&](FleetStep* step) -> absl::StatusOr<std::vector<int>> {
    std::vector<int> active;
    std::vector<double> lon, lat;
    for (size_t k = 0; k < n; ++k) {
      if (v[k].lost) continue;
      active.push_back(static_cast<int>(k));
      lon.push_back(v[k].s.lon_deg);
      lat.push_back(v[k].s.lat_deg);
    }
    step->t_unix_s = t;
    step->active = static_cast<int>(active.size());
    if (active.empty()) return active;
    const fleet::PairGeometry g = fleet::ComputePairGeometry(lon, lat);
    auto c = fleet::CommunicationGraph(g, o.flocking.r_com_m);
    if (!c.ok()) return c.status();
    step->lambda2 = c->lambda2;
    step->components = c->components;
    step->isolated = g.n >= 2 ? static_cast<int>(c->isolated.size()) : 0;
    step->collisions = static_cast<int>(fleet::CollisionPairs(g, o.flocking.r_coll_m).size());
    step->min_pair_m = c->closest_m;
    step->centre_to_target_m = fleet::DistanceToTargetEdgeM(
        fleet::FlockCentre(lon, lat), m0.target.lon_deg, m0.target.lat_deg, m0.target.radius_m);
    if (absl::Status s = ipm.Add(t, step->isolated); !s.ok()) return s;
    res.collision |= step->collisions > 0;
    if (g.n >= 2) {
      res.disconnected |= step->components > 1;
      res.lambda2_min = std::min(res.lambda2_min, step->lambda2);
    }
    res.min_pair_m = std::min(res.min_pair_m, step->min_pair_m);
    res.d_min_m = std::min(res.d_min_m, step->centre_to_target_m);
    return active;
  };

  for (;;) {
    while (next_issue < issues.size() && issues[next_issue] <= t + 1e-6) {
      auto cycle = forecasts.CycleIssuedAt(issues[next_issue]);
      if (!cycle.ok()) return cycle.status();
      ++next_issue;
      if (!last_cycle_id.empty() && cycle->id == last_cycle_id) continue;
      last_cycle_id = cycle->id;
      for (size_t k = 0; k < n; ++k) {
        if (v[k].lost) continue;
        if (absl::Status s = policies[k]->OnForecast(*cycle, missions[k]); !s.ok()) return s;
        res.vessels[k].forecast_issues_seen.push_back(cycle->issue_unix_s);
      }
    }
    FleetStep step;
    auto active = measure(&step);
    if (!active.ok()) return active.status();
    bool all_done = true;
    for (int k : *active) all_done &= v[k].arrived;
    if (active->empty() || all_done || t >= t_end - 1e-6) {
      res.steps.push_back(step);
      break;
    }
    // u_perf of every active vessel, then the coordination.
    std::vector<fleet::FleetVesselInput> in;
    for (int k : *active) {
      // A vessel that arrived has no performance control left (see the contract).
      Control c = v[k].arrived ? Control{} : policies[k]->Decide(v[k].s, missions[k]);
      if (!std::isfinite(c.heading_deg) || !std::isfinite(c.thrust_fraction)) c = Control{};
      c.thrust_fraction = std::clamp(c.thrust_fraction, 0.0, 1.0);
      in.push_back(fleet::FleetVesselInput{.id = ids[k],
                                           .lon_deg = v[k].s.lon_deg,
                                           .lat_deg = v[k].s.lat_deg,
                                           .perf_heading_deg = c.heading_deg,
                                           .perf_thrust_fraction = c.thrust_fraction});
    }
    absl::StatusOr<fleet::FleetAnswer> ans;
    switch (o.coordination) {
      case Coordination::kUncoordinated:
        ans = fleet::UncoordinatedHeadings(in, o.flocking.r_com_m, o.flocking.max_position_age_s);
        break;
      case Coordination::kReactive:
        // The reactive gain k1 is a speed: as a thrust fraction of the first active vessel's.
        ans = fleet::ReactiveHeadings(in, missions[(*active)[0]].u_max_mps, o.reactive);
        break;
      case Coordination::kLisic:
        ans = fleet::LisicHeadings(in, t, o.flocking, &edges);
        break;
    }
    if (!ans.ok()) return ans.status();
    double c1_sum = 0;
    for (const auto& a : ans->vessels) c1_sum += a.c1;
    step.mean_c1 = c1_sum / static_cast<double>(ans->vessels.size());
    res.steps.push_back(step);
    const double h = std::min(o.sim.dt_s, t_end - t);
    for (size_t q = 0; q < active->size(); ++q) {
      const int k = (*active)[q];
      const Mission& m = missions[k];
      const Control c{ans->vessels[q].heading_deg, ans->vessels[q].thrust_fraction};
      res.vessels[k].track.push_back({v[k].s.lon_deg, v[k].s.lat_deg, t, c});
      const Velocity thrust = ThrustMps(m.u_max_mps, c.thrust_fraction, c.heading_deg);
      bool outside = false;
      const std::optional<LonLat> next =
          Rk4Step(v[k].s.lon_deg, v[k].s.lat_deg, t, h,
                  [&](double lon, double lat, double tt, Velocity* u) {
                    Velocity cur;
                    if (!truth.CoversTime(tt) || !truth.Sample(lon, lat, tt, &cur)) {
                      outside = true;
                      cur = {0, 0};
                    }
                    *u = Velocity{cur.u_mps + thrust.u_mps, cur.v_mps + thrust.v_mps};
                    return true;
                  });
      v[k].s.lon_deg = next->lon_deg;
      v[k].s.lat_deg = next->lat_deg;
      v[k].s.t_unix_s = t + h;
      Result& r = res.vessels[k];
      // A vessel lost after its arrival leaves the fleet but keeps its success.
      if (outside || !truth.grid().Contains(next->lon_deg, next->lat_deg)) {
        v[k].lost = true;
        if (!v[k].arrived) r.status = Status::kOutOfDomain;
      } else if (truth.IsLandAt(next->lon_deg, next->lat_deg)) {
        v[k].lost = true;
        if (!v[k].arrived) r.status = Status::kStranded;
      }
      if (v[k].lost) {
        r.track.push_back({next->lon_deg, next->lat_deg, t + h, {}});
        continue;
      }
      const double prev_centre_m = v[k].centre_m;
      v[k].centre_m =
          GreatCircleDistanceM(next->lon_deg, next->lat_deg, m.target.lon_deg, m.target.lat_deg);
      r.min_distance_m =
          std::min(r.min_distance_m, std::max(0.0, v[k].centre_m - m.target.radius_m));
      if (!v[k].arrived && v[k].centre_m <= m.target.radius_m) {
        const double f = (prev_centre_m - m.target.radius_m) / (prev_centre_m - v[k].centre_m);
        v[k].arrived = true;
        r.status = Status::kSuccess;
        r.arrival_unix_s = t + std::clamp(f, 0.0, 1.0) * h;
      }
    }
    t += h;
  }
  res.end_unix_s = t;
  for (size_t k = 0; k < n; ++k) {
    Result& r = res.vessels[k];
    if (!v[k].lost) r.track.push_back({v[k].s.lon_deg, v[k].s.lat_deg, t, {}});
    if (r.status == Status::kRunning) r.status = Status::kTimeout;
    res.arrived += v[k].arrived;
    res.lost += v[k].lost;
  }
  if (!std::isfinite(res.lambda2_min)) res.lambda2_min = 0;  // never two vessels
  res.ipm = ipm.Value();
  return res;
}

}  // namespace hh::sim
