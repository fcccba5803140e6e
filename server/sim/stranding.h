// Stranding risk of one vessel over a horizon: the vessel's policy run in closed loop on the
// forecast itself and on an ensemble of forecast-error members, counting the members that enter
// an obstacle (land, or a mask added to the field such as shallow water).
//
// Contract:
// - Positions in degrees, times in unix seconds, speeds in m/s. Every track starts at
//   (lon, lat, t0) and runs RK4 (kinematics.h) in steps of dt_s until t0 + horizon_s, whether or
//   not it reaches a target on the way (the risk is over the horizon). A track strands at the end
//   of the first step whose end point is an obstacle of `forecast` (FlowField::IsLandAt); that
//   time minus t0 is its time to strand. A track that leaves the grid stops there and does not
//   strand (counted in left_domain).
// - The thrust is `policy(lon, lat, t)` read at the start of each step and held over it; a null
//   policy floats. ValueFunctionPolicy gives the mission's optimal heading at full thrust where
//   the value function answers and floats elsewhere (past its time span, outside its grid).
// - Member k = 1..members runs on forecast + errors(k, lon, lat, t); the forecast track has no
//   perturbation. probability = stranded / members with its 95 % Wilson interval. The time to
//   strand quantiles (type 7) are over all members, with +inf for members that do not strand;
//   a quantile that is +inf (fewer than that fraction strand) is reported as nullopt.
// - A start on an obstacle is `already_stranded`: probability 1, time to strand 0, no tracks.
// - nearest_obstacle_m is the great-circle distance from the start to the nearest obstacle node
//   of `forecast` (nullopt when there is none), and its bearing clockwise from north.
// - Deterministic: the same inputs give the same answer bit for bit. No threads.
#ifndef HITCHHIKE_SERVER_SIM_STRANDING_H_
#define HITCHHIKE_SERVER_SIM_STRANDING_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/hj/value_function.h"
#include "server/sim/stats.h"

namespace hh::sim {

// The thrust velocity (east, north) in m/s at a position and time.
using ThrustPolicy = std::function<Velocity(double lon_deg, double lat_deg, double t_unix_s)>;
// The forecast error of member k >= 1 at a position and time, in m/s.
using ErrorModel =
    std::function<Velocity(int member, double lon_deg, double lat_deg, double t_unix_s)>;

// The optimal heading of `vf` at u_max_mps times its thrust fraction; zero thrust where QueryPoint
// fails (outside the value function's time span or grid). `vf` must outlive the policy.
ThrustPolicy ValueFunctionPolicy(const ValueFunction& vf, double u_max_mps);

// PointPerturbation (ensemble.h) of each member about the start, with this rmse and seed.
ErrorModel FourierErrorModel(double rmse_mps, uint64_t seed, double lon0_deg, double lat0_deg,
                             double t0_unix_s, int members);

struct StrandingOptions {
  int members = 64;
  double horizon_s = 72 * 3600.0;
  double dt_s = 600.0;
};

struct StrandingRisk {
  bool already_stranded = false;
  std::optional<double> forecast_time_to_strand_s;  // the unperturbed track
  int members = 0;
  int stranded = 0;
  int left_domain = 0;
  double probability = 0;
  Interval probability_ci95;
  std::optional<double> time_to_strand_p10_s, time_to_strand_p50_s, time_to_strand_p90_s;
  std::optional<double> nearest_obstacle_m;
  double nearest_obstacle_bearing_deg = 0;
  // Member k's time to strand at [k - 1] (+inf when it does not strand; empty when already
  // stranded), and whether it left the domain: the regional map counts them per horizon.
  std::vector<double> member_time_to_strand_s;
  std::vector<bool> member_left_domain;
};

// InvalidArgument for members < 1, horizon_s <= 0, dt_s outside [1, 3600], a start outside the
// forecast's grid or non-finite; `cancelled` (optional) is polled once per member.
absl::StatusOr<StrandingRisk> EstimateStrandingRisk(
    const FlowField& forecast, const ThrustPolicy& policy, const ErrorModel& errors, double lon_deg,
    double lat_deg, double t0_unix_s, const StrandingOptions& options,
    const std::function<bool()>& cancelled = nullptr);

// The unperturbed track alone (EstimateStrandingRisk's forecast_time_to_strand_s, by the same
// steps): its time to strand, nullopt when it does not strand within the horizon; 0 on an
// obstacle. Same argument checks; `members` is not used.
absl::StatusOr<std::optional<double>> ForecastTimeToStrand(const FlowField& forecast,
                                                           const ThrustPolicy& policy,
                                                           double lon_deg, double lat_deg,
                                                           double t0_unix_s,
                                                           const StrandingOptions& options);

struct NearestObstacle {
  double distance_m = 0;
  double bearing_deg = 0;
};

// The obstacle node of `flow` nearest to (lon, lat) by great circle, searched in rings of grid
// cells outwards until no closer node can exist; nullopt when the field has no obstacle.
std::optional<NearestObstacle> FindNearestObstacle(const FlowField& flow, double lon_deg,
                                                   double lat_deg);

}  // namespace hh::sim

#endif  // HITCHHIKE_SERVER_SIM_STRANDING_H_
