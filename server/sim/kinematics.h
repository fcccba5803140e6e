// Vessel kinematics on the sphere: the one place where a velocity in m/s becomes a rate of
// lon/lat in deg/s, and the one RK4 step that the closed loop, the simulator and the controllers'
// path planner integrate with.
//
// Contract:
// - Positions in degrees, times in unix seconds, velocities in m/s (east, north) in the local
//   frame. The sphere has radius kEarthRadiusM: d(lon)/dt = u / (R cos(lat)) and
//   d(lat)/dt = v / R, in degrees per second.
// - Rk4Step is classic RK4 with the weights 1/6, 2/6, 2/6, 1/6 and the stages at t, t + dt/2,
//   t + dt/2, t + dt. The velocity over ground (current plus thrust) comes from the caller; a
//   callback that returns false stops the step at that stage (no later stage is evaluated) and
//   the step returns nullopt. Time is not advanced here: the caller adds dt_s.
// - Deterministic and bit-stable: the arithmetic is that of the three copies it replaced, in the
//   same order, so tracks compare exactly across the change.
#ifndef HITCHHIKE_SERVER_SIM_KINEMATICS_H_
#define HITCHHIKE_SERVER_SIM_KINEMATICS_H_

#include <cmath>
#include <optional>

#include "absl/functional/function_ref.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh::sim {

struct LonLat {
  double lon_deg = 0, lat_deg = 0;
};

// The thrust of a vessel with top speed u_max_mps at `thrust_fraction` of it, steering
// `heading_deg` clockwise from true north, as an (east, north) velocity. Inline so that callers
// that add it to a current keep the arithmetic (and contractions) of the copies it replaced.
inline Velocity ThrustMps(double u_max_mps, double thrust_fraction, double heading_deg) {
  const double hd = heading_deg * kDegToRad;
  return Velocity{u_max_mps * thrust_fraction * std::sin(hd),
                  u_max_mps * thrust_fraction * std::cos(hd)};
}

struct LonLatRate {
  double lon_deg_per_s = 0, lat_deg_per_s = 0;
};

// d(lon, lat)/dt of the velocity over ground `v_mps` at latitude lat_deg.
LonLatRate RateDegPerS(const Velocity& v_mps, double lat_deg);

// The velocity over ground at a position and time; false when it cannot be evaluated there.
using GroundVelocityFn =
    absl::FunctionRef<bool(double lon_deg, double lat_deg, double t_unix_s, Velocity* v_mps)>;

// One RK4 step of length dt_s from (lon_deg, lat_deg) at t_unix_s: the new position, or nullopt
// when `velocity` returned false at a stage.
std::optional<LonLat> Rk4Step(double lon_deg, double lat_deg, double t_unix_s, double dt_s,
                              GroundVelocityFn velocity);

}  // namespace hh::sim

#endif  // HITCHHIKE_SERVER_SIM_KINEMATICS_H_
