// Forward reachability from a start: the earliest time a vessel leaving a small disk around the
// start at t0 can be at each node, from one backward fixed-terminal-time solve of the
// time-reversed problem.
//
// Method: a path x(t) from the start at t0 with dx/dt = v(x, t) + u, |u| <= u_max, reaching y at
// t1, run backward as z(s) = x(t0 + t_f - s) with t_f = t0 + horizon, obeys dz/ds = -v(z, t0 +
// t_f - s) - u: the same kind of problem on the flow negated and reversed in time, from y at s =
// t0 + t_f - t1 into the start disk AT t_f. The fixed-terminal-time solve on that flow
// (MakeFixedTimeReachProblem: J = signed distance at t_f, no frozen set, on the planning grid of
// the start disk) gives J(y, s) <= 0 exactly when such a path exists. The earliest forward
// arrival at y is t_f - s*, s* the latest output time with J(y, s*) <= 0, refined linearly to J's
// zero towards the next slice. Unlike a multi-time reachability solve of the reversed problem,
// whose frozen start disk would let the vessel wait there and leave late, every path leaves at t0.
//
// Contract: times in unix seconds; the flow must cover [t0, t0 + horizon_s] (FailedPrecondition
// otherwise); errors of PlanningFlowFor, MakeFixedTimeReachProblem and SolveBackward otherwise.
// Nodes that are land, or that nothing reaches within the horizon, have a NaN arrival.
#ifndef HITCHHIKE_SERVER_PLANNING_HJ_FORWARD_REACH_H_
#define HITCHHIKE_SERVER_PLANNING_HJ_FORWARD_REACH_H_

#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/flow/planning_grid.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/solver.h"

namespace hh {

struct ForwardArrival {
  LonLatGrid grid;                // the reversed solve's planning grid
  std::vector<double> arrival_s;  // per node: earliest arrival after t0, s (NaN: none)
  std::vector<uint8_t> obstacle;  // per node: land or obstacle on that grid
  double arrival_at(int i, int j) const { return arrival_s[grid.index(i, j)]; }
};

// The flow over [t0, t1] negated and reversed in time: slice times s = t0 + t1 - t, in
// increasing order, with the slices that bracket [t0, t1]; land stays land. A one-slice (steady)
// flow stays one slice.
absl::StatusOr<FlowField> TimeReversedFlow(const FlowField& flow, double t0_unix_s,
                                           double t1_unix_s);

absl::StatusOr<ForwardArrival> ForwardReach(const FlowField& flow, const TargetDisk& start,
                                            double u_max_mps, double t0_unix_s, double horizon_s,
                                            const SolverOptions& solver,
                                            const PlanningGridOptions& grid = {});

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_HJ_FORWARD_REACH_H_
