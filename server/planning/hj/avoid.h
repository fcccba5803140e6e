// The inevitable set of a forecast: the states (x, t) from which no control keeps the vessel off
// every obstacle until t_end (seed ch 7, "obstacles in every plan").
//
// Method: the avoid value V(x, t) = max over controls of the smallest clearance met on [t, t_end],
// clearance(x) the signed distance to the obstacles (m, <= 0 on them). It solves
//   V(x, t_end) = clearance(x),   dV/dt = -max_u grad V . (v + u),   then V <= clearance(x)
// at every stage (HjProblem::value_ceiling), with the obstacle nodes as ordinary nodes of zero
// current, not walls, so that their clearance reaches the water. V(x, t) <= 0 exactly when every
// control meets an obstacle before t_end: "inevitable".
//
// Contract: clearance_m has one entry per node of flow's grid (AvoidClearanceM builds it from the
// flow's land mask and a distance map); the result is a ValueFunction of kind "avoid" on the
// flow's grid with V in metres, hourly slices like a reach solve, and no obstacle mask (every
// node carries a value). Inevitable(vf, lon, lat, t) reads it (bilinear in space, linear in time).
#ifndef HITCHHIKE_SERVER_PLANNING_HJ_AVOID_H_
#define HITCHHIKE_SERVER_PLANNING_HJ_AVOID_H_

#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/hj/solver.h"
#include "server/planning/hj/value_function.h"

namespace hh {

// Clearance from distances: dist_to_obstacle_m per node (0 on obstacle nodes, +inf with none)
// gives dist - half a cell in water (the coast lies between an obstacle node and its water
// neighbour) and -half a cell on obstacle nodes.
std::vector<double> AvoidClearanceM(const FlowField& flow,
                                    const std::vector<float>& dist_to_obstacle_km);

absl::StatusOr<ValueFunction> SolveAvoid(const FlowField& flow,
                                         const std::vector<double>& clearance_m, double u_max_mps,
                                         double t_start_unix_s, double horizon_s,
                                         const SolverOptions& options);

// True when the avoid value at (lon, lat, t) is at most 0; false outside its grid or times.
bool Inevitable(const ValueFunction& avoid, double lon_deg, double lat_deg, double t_unix_s);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_HJ_AVOID_H_
