#include "server/sim/controllers.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/heading.h"
#include "server/planning/hj/mission_solve.h"
#include "server/planning/hj/reach_problem.h"
#include "server/sim/kinematics.h"

namespace hh::sim {

namespace {

// Step of the planned path (waypoint controller).
constexpr double kPathStepS = 600;
// Shortest fixed-terminal-time horizon the classic controller solves.
constexpr double kMinFixedHorizonS = 600;

VesselState StartState(const Mission& m) {
  return VesselState{m.start_lon_deg, m.start_lat_deg, m.start_unix_s};
}

bool InTarget(double lon, double lat, const TargetDisk& t) {
  return GreatCircleDistanceM(lon, lat, t.lon_deg, t.lat_deg) <= t.radius_m;
}

// The time-optimal path on the forecast: RK4 of dx/dt = v(x, t) + u*(x, t) with u* from the
// value function's gradient (naive bearing where it gives none, no thrust inside the target),
// from `from` until inside the target, off the forecast (grid or land) or at the horizon.
std::vector<Waypoint> PlanPath(const ValueFunction& vf, const FlowField& flow, const Mission& m,
                               const VesselState& from) {
  std::vector<Waypoint> path;
  double x = from.lon_deg, y = from.lat_deg;
  double t = std::clamp(from.t_unix_s, vf.t_start(), vf.t_end());
  if (!flow.grid().Contains(x, y) || flow.IsLandAt(x, y)) return path;
  path.push_back({x, y, t});
  // Unlike the simulator's held control, the heading is re-read at every RK4 stage.
  auto ground = [&](double lon, double lat, double tt, Velocity* v) {
    Velocity c;
    if (!flow.grid().Contains(lon, lat) || !flow.Sample(lon, lat, tt, &c)) return false;
    double hd = InitialBearingDeg(lon, lat, m.target.lon_deg, m.target.lat_deg), thrust = 1.0;
    auto a = QueryPoint(vf, lon, lat, std::clamp(tt, vf.t_start(), vf.t_end()));
    if (a.ok() && a->heading_deg) {
      hd = *a->heading_deg;
      thrust = a->thrust_fraction;
    } else if (a.ok() && (a->in_target || a->obstacle)) {
      thrust = 0;
    }
    const Velocity u = ThrustMps(m.u_max_mps, thrust, hd);
    *v = Velocity{c.u_mps + u.u_mps, c.v_mps + u.v_mps};
    return true;
  };
  while (t < vf.t_end() - 1e-6 && !InTarget(x, y, m.target)) {
    const double h = std::min(kPathStepS, vf.t_end() - t);
    const std::optional<LonLat> next = Rk4Step(x, y, t, h, ground);
    if (!next) break;
    const double nx = next->lon_deg, ny = next->lat_deg;
    if (!flow.grid().Contains(nx, ny) || flow.IsLandAt(nx, ny)) break;
    x = nx;
    y = ny;
    t += h;
    path.push_back({x, y, t});
  }
  return path;
}

// The path point at time t: linear between waypoints, clamped to the ends.
Waypoint PointAt(const std::vector<Waypoint>& path, double t) {
  if (t <= path.front().t_unix_s) return path.front();
  if (t >= path.back().t_unix_s) return path.back();
  const auto it = std::upper_bound(path.begin(), path.end(), t,
                                   [](double tt, const Waypoint& w) { return tt < w.t_unix_s; });
  const Waypoint& b = *it;
  const Waypoint& a = *(it - 1);
  const double w = (t - a.t_unix_s) / (b.t_unix_s - a.t_unix_s);
  return {a.lon_deg + w * (b.lon_deg - a.lon_deg), a.lat_deg + w * (b.lat_deg - a.lat_deg), t};
}

}  // namespace

absl::StatusOr<std::shared_ptr<const ValueFunction>> PlanMultiTime(const ForecastCycle& cycle,
                                                                   const Mission& m,
                                                                   double now_unix_s,
                                                                   const SolverOptions& solver,
                                                                   SolveCache* cache) {
  const FlowField& f = *cycle.flow;
  // Plan from the arrival (the simulator delivers a cycle at the first step at or after its
  // issue time, which is also "now" for this solve).
  const double t0 = std::max({cycle.issue_unix_s, f.times_unix_s().front(), now_unix_s});
  const double t1 = f.steady() ? m.start_unix_s + m.t_max_s : f.times_unix_s().back();
  if (t1 - t0 < 3600) return nullptr;
  const std::string key = SolveCache::Key(cycle.id, t0, m.target, m.u_max_mps);
  if (cache) {
    if (auto hit = cache->Find(key)) return hit;
  }
  SolverOptions o = solver;
  o.forecast_id = cycle.id;
  auto vf = SolveReach(f, m.target, m.u_max_mps, t0, t1 - t0, o);
  if (!vf.ok()) return vf.status();
  auto out = std::make_shared<const ValueFunction>(*std::move(vf));
  if (cache) cache->Put(key, out);
  return out;
}

Control NaiveController::Decide(const VesselState& s, const Mission& m) {
  return Control{InitialBearingDeg(s.lon_deg, s.lat_deg, m.target.lon_deg, m.target.lat_deg), 1.0};
}

Control GradientControl(const ValueFunction* vf, const VesselState& s, const Mission& m) {
  if (vf != nullptr) {
    auto a = QueryPoint(*vf, s.lon_deg, s.lat_deg, s.t_unix_s);
    if (a.ok() && a->heading_deg) return Control{*a->heading_deg, a->thrust_fraction};
  }
  return NaiveController().Decide(s, m);
}

absl::Status MtrController::OnForecast(const ForecastCycle& cycle, const Mission& m) {
  auto vf = PlanMultiTime(cycle, m, now_unix_s_, solver_, cache_.get());
  if (!vf.ok()) return vf.status();
  if (!*vf) return absl::OkStatus();  // too short to plan on; keep the previous plan
  vf_ = *std::move(vf);
  ++replans_;
  return absl::OkStatus();
}

Control MtrController::Decide(const VesselState& s, const Mission& m) {
  now_unix_s_ = s.t_unix_s;
  return GradientControl(vf_.get(), s, m);
}

std::optional<double> CrabHeadingDeg(double bearing_deg, double ce, double cn, double speed) {
  if (!(speed > 0)) return std::nullopt;
  const double sb = std::sin(bearing_deg * kDegToRad), cb = std::cos(bearing_deg * kDegToRad);
  const double along = ce * sb + cn * cb;   // current along the bearing
  const double across = ce * cb - cn * sb;  // and to its right
  if (std::abs(across) > speed) return std::nullopt;
  const double ua = std::sqrt(speed * speed - across * across);
  if (!(along + ua > 0)) return std::nullopt;
  // Thrust = ua along the bearing, -across to its right: the sum has no cross component.
  const double ue = ua * sb - across * cb, un = ua * cb + across * sb;
  return NormalizeBearingDeg(std::atan2(ue, un) * kRadToDeg);
}

absl::Status WaypointController::OnForecast(const ForecastCycle& cycle, const Mission& m) {
  const VesselState from = last_ ? *last_ : StartState(m);
  flow_ = cycle.flow;
  auto vf = PlanMultiTime(cycle, m, from.t_unix_s, solver_, cache_.get());
  if (!vf.ok()) return vf.status();
  if (!*vf) return absl::OkStatus();  // too short to plan on; keep the previous plan
  ++solves_;
  path_ = PlanPath(**vf, *cycle.flow, m, from);
  return absl::OkStatus();
}

Control WaypointController::Decide(const VesselState& s, const Mission& m) {
  last_ = s;
  if (path_.empty()) return NaiveController().Decide(s, m);
  const Waypoint p = PointAt(path_, s.t_unix_s + lookahead_s_);
  if (GreatCircleDistanceM(s.lon_deg, s.lat_deg, p.lon_deg, p.lat_deg) < 1.0) {
    return NaiveController().Decide(s, m);
  }
  const double bearing = InitialBearingDeg(s.lon_deg, s.lat_deg, p.lon_deg, p.lat_deg);
  Velocity c;
  if (!flow_ || !flow_->Sample(s.lon_deg, s.lat_deg, s.t_unix_s, &c)) c = Velocity{};
  return Control{CrabHeadingDeg(bearing, c.u_mps, c.v_mps, m.u_max_mps).value_or(bearing), 1.0};
}

absl::Status ClassicHjController::Plan(const VesselState& s, const Mission& m) {
  vf_.reset();
  spent_ = true;  // until a plan succeeds
  // (a) Earliest arrival on this forecast.
  auto mt = PlanMultiTime(*cycle_, m, s.t_unix_s, solver_, cache_.get());
  if (!mt.ok()) return mt.status();
  if (!*mt) return absl::OkStatus();
  ++solves_;
  const ValueFunction& reach = **mt;
  const double t0 = reach.t_start(), t1 = reach.t_end();
  auto a = QueryPoint(reach, s.lon_deg, s.lat_deg, std::clamp(s.t_unix_s, t0, t1));
  if (!a.ok()) return absl::OkStatus();  // not on this forecast's grid: naive
  double t_star = a->reachable && a->arrival_unix_s ? *a->arrival_unix_s : t1;
  t_star = std::clamp(t_star, std::min(t0 + kMinFixedHorizonS, t1), t1);
  // (b) Fixed terminal time: J(x, T*) = signed distance to the disk's edge, no frozen set.
  const FlowField& f = *cycle_->flow;
  auto p = MakeFixedTimeReachProblem(f, m.target, m.u_max_mps, t0, t_star - t0);
  if (!p.ok()) return p.status();
  SolverOptions o = solver_;
  o.forecast_id = cycle_->id;
  auto vf = SolveBackward(*p, f, o);
  if (!vf.ok()) return vf.status();
  ++solves_;
  ++plans_;
  vf_ = *std::move(vf);
  t_star_ = t_star;
  spent_ = false;
  return absl::OkStatus();
}

absl::Status ClassicHjController::OnForecast(const ForecastCycle& cycle, const Mission& m) {
  cycle_ = cycle;
  return Plan(last_ ? *last_ : StartState(m), m);
}

Control ClassicHjController::Decide(const VesselState& s, const Mission& m) {
  last_ = s;
  if (vf_ && !spent_ && s.t_unix_s > t_star_) {
    // Not there by T*: the forecast was wrong. Re-plan from here on the latest forecast.
    if (!Plan(s, m).ok()) vf_.reset();
  }
  return GradientControl(vf_ ? &*vf_ : nullptr, s, m);
}

}  // namespace hh::sim
