#include "server/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "absl/strings/str_format.h"
#include "server/planning/geo/sphere.h"
#include "server/sim/kinematics.h"

namespace hh::sim {

std::string StatusName(Status s) {
  switch (s) {
    case Status::kSuccess:
      return "success";
    case Status::kTimeout:
      return "timeout";
    case Status::kStranded:
      return "stranded";
    case Status::kOutOfDomain:
      return "out-of-domain";
    case Status::kRunning:
      return "running";
  }
  return "?";
}

RunOutline OutlineRun(const Result& r, double interval_s) {
  RunOutline out;
  out.end_unix_s = r.status == Status::kSuccess ? r.arrival_unix_s
                   : r.track.empty()            ? std::numeric_limits<double>::quiet_NaN()
                                                : r.track.back().t_unix_s;
  double next_t = -std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < r.track.size(); ++k) {
    const TrackSample& s = r.track[k];
    if (s.t_unix_s + 1e-6 < next_t && k + 1 != r.track.size()) continue;
    out.track.push_back(s);
    next_t = s.t_unix_s + interval_s;
  }
  return out;
}

absl::StatusOr<FlowField> PersistenceForecast(const FlowField& truth, double issue,
                                              double horizon_s, double step_s) {
  if (!truth.CoversTime(issue)) {
    return absl::OutOfRangeError(
        absl::StrFormat("the truth does not cover the issue time %.0f", issue));
  }
  if (!(horizon_s > 0) || !(step_s > 0)) {
    return absl::InvalidArgumentError("horizon_s and step_s must be > 0");
  }
  const LonLatGrid& g = truth.grid();
  const TimeBracket b = truth.Bracket(issue);
  const size_t n = g.size();
  std::vector<float> u0(n), v0(n);
  for (size_t q = 0; q < n; ++q) {
    if (truth.land_mask()[q]) {
      u0[q] = v0[q] = std::numeric_limits<float>::quiet_NaN();
      continue;
    }
    u0[q] = static_cast<float>((1 - b.w) * truth.u_slice(b.k0)[q] + b.w * truth.u_slice(b.k1)[q]);
    v0[q] = static_cast<float>((1 - b.w) * truth.v_slice(b.k0)[q] + b.w * truth.v_slice(b.k1)[q]);
  }
  std::vector<double> times;
  for (double t = issue; t <= issue + horizon_s + 1e-6; t += step_s) times.push_back(t);
  std::vector<float> u, v;
  u.reserve(n * times.size());
  v.reserve(n * times.size());
  for (size_t k = 0; k < times.size(); ++k) {
    u.insert(u.end(), u0.begin(), u0.end());
    v.insert(v.end(), v0.begin(), v0.end());
  }
  return FlowField::Create(g, std::move(times), std::move(u), std::move(v),
                           absl::StrFormat("persistence(%s)@%.0f", truth.source_id(), issue));
}

absl::StatusOr<ForecastCycle> PersistenceSource::CycleIssuedAt(double issue) {
  auto f = PersistenceForecast(*truth_, issue, horizon_s_);
  if (!f.ok()) return f.status();
  return ForecastCycle{absl::StrFormat("persistence-%.0f", issue), issue,
                       std::make_shared<const FlowField>(*std::move(f))};
}

absl::StatusOr<ForecastCycle> TruthSource::CycleIssuedAt(double issue) {
  return ForecastCycle{absl::StrFormat("truth-%.0f", issue), issue, truth_};
}

std::vector<double> IssueTimes(double t0, double t1, const SimOptions& o) {
  const double offset = o.forecast_hour_utc * 3600.0;
  double first = std::floor((t0 - offset) / o.forecast_interval_s) * o.forecast_interval_s + offset;
  std::vector<double> out;
  for (double t = first; t <= t1 + 1e-6; t += o.forecast_interval_s) out.push_back(t);
  return out;
}

namespace {

double EdgeDistanceM(double lon, double lat, const TargetDisk& target, double* centre_m) {
  *centre_m = GreatCircleDistanceM(lon, lat, target.lon_deg, target.lat_deg);
  return std::max(0.0, *centre_m - target.radius_m);
}

}  // namespace

absl::StatusOr<Result> Simulate(const Mission& m, const FlowField& truth, ForecastSource& forecasts,
                                Controller& controller, const SimOptions& o) {
  if (!(o.dt_s > 0) || !(m.t_max_s > 0) || !(m.u_max_mps >= 0) || !(m.target.radius_m > 0)) {
    return absl::InvalidArgumentError("dt_s, t_max_s and the target radius must be > 0");
  }
  if (!truth.grid().Contains(m.start_lon_deg, m.start_lat_deg) ||
      !truth.CoversTime(m.start_unix_s)) {
    return absl::OutOfRangeError("the start is outside the truth's grid or time span");
  }
  if (truth.IsLandAt(m.start_lon_deg, m.start_lat_deg)) {
    return absl::InvalidArgumentError("the start is on land in the truth");
  }
  Result res;
  VesselState s{m.start_lon_deg, m.start_lat_deg, m.start_unix_s};
  const double t_end = m.start_unix_s + m.t_max_s;
  const std::vector<double> issues = IssueTimes(m.start_unix_s, t_end, o);
  size_t next_issue = 0;
  std::string last_cycle_id;
  double centre_m;
  res.min_distance_m = EdgeDistanceM(s.lon_deg, s.lat_deg, m.target, &centre_m);
  if (centre_m <= m.target.radius_m) {
    res.status = Status::kSuccess;
    res.arrival_unix_s = s.t_unix_s;
    res.track.push_back({s.lon_deg, s.lat_deg, s.t_unix_s, {}});
    return res;
  }
  for (;;) {
    while (next_issue < issues.size() && issues[next_issue] <= s.t_unix_s + 1e-6) {
      auto cycle = forecasts.CycleIssuedAt(issues[next_issue]);
      if (!cycle.ok()) return cycle.status();
      ++next_issue;
      // A source with a missing cycle hands back the newest older one: nothing new to plan on.
      if (!last_cycle_id.empty() && cycle->id == last_cycle_id) continue;
      last_cycle_id = cycle->id;
      if (absl::Status st = controller.OnForecast(*cycle, m); !st.ok()) return st;
      res.forecast_issues_seen.push_back(cycle->issue_unix_s);
    }
    if (s.t_unix_s >= t_end - 1e-6) {
      res.status = Status::kTimeout;
      res.track.push_back({s.lon_deg, s.lat_deg, s.t_unix_s, {}});
      break;
    }
    Control c = controller.Decide(s, m);
    if (!std::isfinite(c.heading_deg) || !std::isfinite(c.thrust_fraction)) c = Control{};
    c.thrust_fraction = std::clamp(c.thrust_fraction, 0.0, 1.0);
    res.track.push_back({s.lon_deg, s.lat_deg, s.t_unix_s, c});
    const Velocity thrust = ThrustMps(m.u_max_mps, c.thrust_fraction, c.heading_deg);
    const double h = std::min(o.dt_s, t_end - s.t_unix_s);
    const double t = s.t_unix_s;
    // Off the truth's grid or time span, a stage sees still water; the step is then out of domain.
    bool outside = false;
    const std::optional<LonLat> next =
        Rk4Step(s.lon_deg, s.lat_deg, t, h, [&](double lon, double lat, double tt, Velocity* v) {
          Velocity cur;
          if (!truth.CoversTime(tt) || !truth.Sample(lon, lat, tt, &cur)) {
            outside = true;
            cur = {0, 0};
          }
          *v = Velocity{cur.u_mps + thrust.u_mps, cur.v_mps + thrust.v_mps};
          return true;
        });
    const double nx = next->lon_deg, ny = next->lat_deg;
    const double prev_centre_m = centre_m;
    s.lon_deg = nx;
    s.lat_deg = ny;
    s.t_unix_s = t + h;
    if (outside || !truth.grid().Contains(nx, ny)) {
      res.status = Status::kOutOfDomain;
      res.track.push_back({nx, ny, s.t_unix_s, {}});
      break;
    }
    if (truth.IsLandAt(nx, ny)) {
      res.status = Status::kStranded;
      res.track.push_back({nx, ny, s.t_unix_s, {}});
      break;
    }
    res.min_distance_m = std::min(res.min_distance_m, EdgeDistanceM(nx, ny, m.target, &centre_m));
    if (centre_m <= m.target.radius_m) {
      const double f = (prev_centre_m - m.target.radius_m) / (prev_centre_m - centre_m);
      res.status = Status::kSuccess;
      res.arrival_unix_s = t + std::clamp(f, 0.0, 1.0) * h;
      res.track.push_back({nx, ny, s.t_unix_s, {}});
      break;
    }
  }
  return res;
}

}  // namespace hh::sim
