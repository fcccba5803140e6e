#include "server/sim/stranding.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "server/planning/geo/sphere.h"
#include "server/planning/hj/heading.h"
#include "server/sim/ensemble.h"
#include "server/sim/kinematics.h"

namespace hh::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct TrackEnd {
  std::optional<double> time_to_strand_s;
  bool left_domain = false;
};

TrackEnd RunTrack(const FlowField& forecast, const ThrustPolicy& policy, const ErrorModel* errors,
                  int member, double lon, double lat, double t0, const StrandingOptions& o) {
  TrackEnd end;
  const int steps = static_cast<int>(std::ceil(o.horizon_s / o.dt_s - 1e-9));
  double t = t0;
  for (int s = 0; s < steps; ++s) {
    const double dt = std::min(o.dt_s, t0 + o.horizon_s - t);
    const Velocity thrust = policy ? policy(lon, lat, t) : Velocity{};
    auto ground = [&](double x, double y, double tt, Velocity* v) {
      if (!forecast.Sample(x, y, tt, v)) return false;
      if (errors != nullptr) {
        const Velocity e = (*errors)(member, x, y, tt);
        v->u_mps += e.u_mps;
        v->v_mps += e.v_mps;
      }
      v->u_mps += thrust.u_mps;
      v->v_mps += thrust.v_mps;
      return true;
    };
    std::optional<LonLat> next = Rk4Step(lon, lat, t, dt, ground);
    if (!next || !forecast.grid().Contains(next->lon_deg, next->lat_deg)) {
      end.left_domain = true;
      return end;
    }
    lon = next->lon_deg;
    lat = next->lat_deg;
    t += dt;
    if (forecast.IsLandAt(lon, lat)) {
      end.time_to_strand_s = t - t0;
      return end;
    }
  }
  return end;
}

std::optional<double> FiniteOrNone(double q) {
  return std::isfinite(q) ? std::optional<double>(q) : std::nullopt;
}

}  // namespace

ThrustPolicy ValueFunctionPolicy(const ValueFunction& vf, double u_max_mps) {
  return [&vf, u_max_mps](double lon, double lat, double t) {
    absl::StatusOr<PointAnswer> a = QueryPoint(vf, lon, lat, t);
    if (!a.ok() || !a->heading_deg) return Velocity{};
    return ThrustMps(u_max_mps, a->thrust_fraction, *a->heading_deg);
  };
}

ErrorModel FourierErrorModel(double rmse_mps, uint64_t seed, double lon0_deg, double lat0_deg,
                             double t0_unix_s, int members) {
  auto table = std::make_shared<std::vector<PointPerturbation>>();
  for (int k = 0; k <= members; ++k) {
    table->emplace_back(rmse_mps, seed, k, lon0_deg, lat0_deg, t0_unix_s);
  }
  return [table](int member, double lon, double lat, double t) {
    if (member < 0 || member >= static_cast<int>(table->size())) return Velocity{};
    return (*table)[member].At(lon, lat, t);
  };
}

std::optional<NearestObstacle> FindNearestObstacle(const FlowField& flow, double lon_deg,
                                                   double lat_deg) {
  const LonLatGrid& g = flow.grid();
  const std::vector<uint8_t>& land = flow.land_mask();
  const int ci = std::clamp(static_cast<int>(std::lround(g.FracLon(lon_deg))), 0, g.nlon - 1);
  const int cj = std::clamp(static_cast<int>(std::lround(g.FracLat(lat_deg))), 0, g.nlat - 1);
  // The shortest step between nodes anywhere on the grid bounds the distance of ring r below.
  const double max_abs_lat = std::max(std::abs(g.lat0_deg), std::abs(g.lat_max_deg()));
  const double cell_m =
      std::max(1.0, std::min(std::abs(g.dlat_deg) * GreatCircleDistanceM(0, 0, 0, 1),
                             std::abs(g.dlon_deg) * GreatCircleDistanceM(0, 0, 1, 0) *
                                 std::cos(std::min(max_abs_lat, 89.9) * kDegToRad)));
  double best = kInf;
  int bi = -1, bj = -1;
  const int rmax = std::max(g.nlon, g.nlat);
  for (int r = 0; r <= rmax; ++r) {
    if ((r - 1) * cell_m > best) break;
    for (int j = cj - r; j <= cj + r; ++j) {
      if (j < 0 || j >= g.nlat) continue;
      const bool edge_row = (j == cj - r || j == cj + r);
      for (int i = ci - r; i <= ci + r; i += (edge_row || r == 0) ? 1 : 2 * r) {
        if (i < 0 || i >= g.nlon || !land[g.index(i, j)]) continue;
        const double d = GreatCircleDistanceM(lon_deg, lat_deg, g.lon_deg(i), g.lat_deg(j));
        if (d < best) {
          best = d;
          bi = i;
          bj = j;
        }
      }
    }
  }
  if (bi < 0) return std::nullopt;
  return NearestObstacle{
      best, NormalizeBearingDeg(InitialBearingDeg(lon_deg, lat_deg, g.lon_deg(bi), g.lat_deg(bj)))};
}

namespace {

absl::Status CheckTrackArgs(const FlowField& forecast, double lon_deg, double lat_deg,
                            double t0_unix_s, const StrandingOptions& o) {
  if (!(o.horizon_s > 0) || !std::isfinite(o.horizon_s)) {
    return absl::InvalidArgumentError("the horizon must be > 0");
  }
  if (!(o.dt_s >= 1 && o.dt_s <= 3600)) {
    return absl::InvalidArgumentError("dt_s must be in [1, 3600]");
  }
  if (!std::isfinite(lon_deg) || !std::isfinite(lat_deg) || !std::isfinite(t0_unix_s) ||
      !forecast.grid().Contains(lon_deg, lat_deg)) {
    return absl::InvalidArgumentError("the start lies outside the forecast's grid");
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::optional<double>> ForecastTimeToStrand(const FlowField& forecast,
                                                           const ThrustPolicy& policy,
                                                           double lon_deg, double lat_deg,
                                                           double t0_unix_s,
                                                           const StrandingOptions& o) {
  if (absl::Status s = CheckTrackArgs(forecast, lon_deg, lat_deg, t0_unix_s, o); !s.ok()) {
    return s;
  }
  if (forecast.IsLandAt(lon_deg, lat_deg)) return std::optional<double>(0.0);
  return RunTrack(forecast, policy, nullptr, 0, lon_deg, lat_deg, t0_unix_s, o).time_to_strand_s;
}

absl::StatusOr<StrandingRisk> EstimateStrandingRisk(const FlowField& forecast,
                                                    const ThrustPolicy& policy,
                                                    const ErrorModel& errors, double lon_deg,
                                                    double lat_deg, double t0_unix_s,
                                                    const StrandingOptions& o,
                                                    const std::function<bool()>& cancelled) {
  if (o.members < 1) return absl::InvalidArgumentError("members must be >= 1");
  if (absl::Status s = CheckTrackArgs(forecast, lon_deg, lat_deg, t0_unix_s, o); !s.ok()) {
    return s;
  }
  StrandingRisk r;
  r.members = o.members;
  if (auto near = FindNearestObstacle(forecast, lon_deg, lat_deg)) {
    r.nearest_obstacle_m = near->distance_m;
    r.nearest_obstacle_bearing_deg = near->bearing_deg;
  }
  if (forecast.IsLandAt(lon_deg, lat_deg)) {
    r.already_stranded = true;
    r.forecast_time_to_strand_s = 0;
    r.stranded = o.members;
    r.probability = 1;
    r.probability_ci95 = *WilsonInterval(o.members, o.members);
    r.time_to_strand_p10_s = r.time_to_strand_p50_s = r.time_to_strand_p90_s = 0;
    return r;
  }
  r.forecast_time_to_strand_s =
      RunTrack(forecast, policy, nullptr, 0, lon_deg, lat_deg, t0_unix_s, o).time_to_strand_s;
  std::vector<double>& tts = r.member_time_to_strand_s;
  tts.reserve(o.members);
  r.member_left_domain.reserve(o.members);
  for (int k = 1; k <= o.members; ++k) {
    if (cancelled && cancelled()) return absl::CancelledError("the stranding risk was cancelled");
    const TrackEnd e =
        RunTrack(forecast, policy, errors ? &errors : nullptr, k, lon_deg, lat_deg, t0_unix_s, o);
    if (e.left_domain) ++r.left_domain;
    if (e.time_to_strand_s) ++r.stranded;
    tts.push_back(e.time_to_strand_s.value_or(kInf));
    r.member_left_domain.push_back(e.left_domain);
  }
  r.probability = static_cast<double>(r.stranded) / o.members;
  r.probability_ci95 = *WilsonInterval(r.stranded, o.members);
  r.time_to_strand_p10_s = FiniteOrNone(Quantile(tts, 0.1));
  r.time_to_strand_p50_s = FiniteOrNone(Quantile(tts, 0.5));
  r.time_to_strand_p90_s = FiniteOrNone(Quantile(tts, 0.9));
  return r;
}

}  // namespace hh::sim
