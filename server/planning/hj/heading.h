// Point answers from a ValueFunction: the optimal heading (seed eq. 3.24) and time-to-reach.
//
// Contract: u* = -u_max * g/|g| for minimisation (+ for maximisation), g the metric gradient of
// J. heading_deg is clockwise from true north in [0, 360). thrust_fraction is 0 inside the
// target (dynamics frozen there), at obstacles, and where |g| is numerically zero; `note` says
// which. Reachability fields follow value_function.h.
#ifndef HITCHHIKE_SERVER_PLANNING_HJ_HEADING_H_
#define HITCHHIKE_SERVER_PLANNING_HJ_HEADING_H_

#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "server/planning/hj/value_function.h"

namespace hh {

struct PointAnswer {
  double value = 0;  // J at the point (s for reachability)
  bool obstacle = false;
  bool in_target = false;
  bool reachable = false;
  std::optional<double> ttr_s;  // time-to-reach from t
  std::optional<double> arrival_unix_s;
  std::optional<double> closest_approach_m;  // 0 when reachable
  std::optional<double> heading_deg;
  double thrust_fraction = 0;
  double gradient_norm_per_m = 0;
  std::string note;  // why thrust is 0, if it is
};

// Fails with OutOfRange outside the value function's time span, and outside its grid unless the
// grid is a planning box and the point lies in the forecast it was cut from
// (meta().forecast_box): there the answer is "not reachable".
absl::StatusOr<PointAnswer> QueryPoint(const ValueFunction& vf, double lon_deg, double lat_deg,
                                       double t_unix_s);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_HJ_HEADING_H_
