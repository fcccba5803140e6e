#include "server/sim/escape.h"

#include <cmath>

#include "server/planning/geo/sphere.h"
#include "server/sim/stranding.h"

namespace hh::sim {
namespace {

constexpr double kTieM = 1e-3;

// Angle between two bearings, in [0, 180].
double AngleBetweenDeg(double a, double b) {
  const double d = std::fmod(std::fabs(a - b), 360.0);
  return d > 180 ? 360 - d : d;
}

}  // namespace

std::optional<double> EscapeHeadingDeg(const FlowField& obstacles, double lon_deg, double lat_deg,
                                       Velocity current, double u_max_mps, double step_s) {
  if (!obstacles.grid().Contains(lon_deg, lat_deg)) return std::nullopt;
  const std::optional<NearestObstacle> near = FindNearestObstacle(obstacles, lon_deg, lat_deg);
  if (!near) return std::nullopt;
  const double away_deg = NormalizeBearingDeg(near->bearing_deg + 180);
  double best_heading = 0, best_distance = -1, best_angle = 0;
  for (int k = 0; k < kEscapeDirections; ++k) {
    const double heading = k * 360.0 / kEscapeDirections;
    const double hd = heading * kDegToRad;
    const double east_m = (current.u_mps + u_max_mps * std::sin(hd)) * step_s;
    const double north_m = (current.v_mps + u_max_mps * std::cos(hd)) * step_s;
    double lon = lon_deg, lat = lat_deg;
    const double length_m = std::hypot(east_m, north_m);
    if (length_m > 0) {
      DestinationPoint(lon_deg, lat_deg, std::atan2(east_m, north_m) * kRadToDeg, length_m, &lon,
                       &lat);
    }
    const std::optional<NearestObstacle> there = FindNearestObstacle(obstacles, lon, lat);
    const double d = there ? there->distance_m : 0;
    const double angle = AngleBetweenDeg(heading, away_deg);
    if (d > best_distance + kTieM ||
        (std::fabs(d - best_distance) <= kTieM && angle < best_angle)) {
      best_heading = heading;
      best_distance = d;
      best_angle = angle;
    }
  }
  return best_heading;
}

std::optional<Control> EscapeControl(const FlowField& obstacles, double lon_deg, double lat_deg,
                                     Velocity current, double u_max_mps,
                                     const EscapeOptions& options) {
  if (!obstacles.grid().Contains(lon_deg, lat_deg)) return std::nullopt;
  const std::optional<NearestObstacle> near = FindNearestObstacle(obstacles, lon_deg, lat_deg);
  if (!near || !(near->distance_m < options.escape_distance_m)) return std::nullopt;
  const std::optional<double> heading =
      EscapeHeadingDeg(obstacles, lon_deg, lat_deg, current, u_max_mps, options.step_s);
  if (!heading) return std::nullopt;
  return Control{*heading, 1.0};
}

absl::Status SwitchingController::OnForecast(const ForecastCycle& cycle, const Mission& m) {
  forecast_ = cycle.flow;
  return inner_->OnForecast(cycle, m);
}

Control SwitchingController::Decide(const VesselState& s, const Mission& m) {
  const Control planned = inner_->Decide(s, m);
  if (!obstacles_) return planned;
  Velocity current;
  if (!forecast_ || !forecast_->Sample(s.lon_deg, s.lat_deg, s.t_unix_s, &current)) {
    current = Velocity{};
  }
  const std::optional<Control> escape =
      EscapeControl(*obstacles_, s.lon_deg, s.lat_deg, current, m.u_max_mps, options_);
  if (!escape) return planned;
  ++escape_steps_;
  return *escape;
}

}  // namespace hh::sim
