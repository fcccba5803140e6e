// Closed-loop track of one vessel: RK4 on a "true" current, with the heading re-read from a
// value function at the start of every step and held over the step (replanning at every step).
//
// Contract: positions in degrees, times in unix seconds, speeds in m/s. The track starts at the
// given state and stops on arrival in the target, on entering an obstacle of the true field, at
// t_end, or on leaving the value function's domain; `status` (sim::Status: kSuccess, kStranded,
// kTimeout, kOutOfDomain) says which. The step is sim::Rk4Step (kinematics.h). This is the
// minimum the planning core needs for its own tests, the demo and ttr_follow; the simulator with
// forecast arrivals and controllers is simulator.h.
#ifndef HITCHHIKE_SERVER_SIM_CLOSED_LOOP_H_
#define HITCHHIKE_SERVER_SIM_CLOSED_LOOP_H_

#include <functional>
#include <string>
#include <vector>

#include "server/planning/flow/flow_field.h"
#include "server/planning/hj/value_function.h"
#include "server/sim/simulator.h"

namespace hh {

struct TrackPoint {
  double lon_deg = 0, lat_deg = 0, t_unix_s = 0;
  double heading_deg = 0;  // control applied over the step that starts here (NaN: none)
  double thrust_fraction = 0;
  double ttr_s = 0;  // predicted time-to-reach here (NaN: unreachable)
};

// The closed loop's printed names: sim::StatusName's, except "arrived" for kSuccess (the demo and
// ttr_follow print it, and scripts read it).
std::string TrackStatusName(sim::Status s);

struct Track {
  std::vector<TrackPoint> points;
  sim::Status status = sim::Status::kTimeout;
};

using TrueCurrent = std::function<Velocity(double lon_deg, double lat_deg, double t_unix_s)>;
// True if (lon, lat) is land or an obstacle in the truth (never entered by a valid track).
using TrueObstacle = std::function<bool(double lon_deg, double lat_deg)>;

Track SimulateClosedLoop(const ValueFunction& vf, const TrueCurrent& truth,
                         const TrueObstacle& is_obstacle, double lon_deg, double lat_deg,
                         double t_unix_s, double t_end_unix_s, double dt_s = 600.0);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_SIM_CLOSED_LOOP_H_
