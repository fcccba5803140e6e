// SolveReach: the multi-time reachability solve of one mission, as `plan`, the server, the
// evaluation and what-ifs all run it: choose the planning grid
// (server/planning/flow/planning_grid.h), regrid the forecast onto it, build the reach problem and
// solve it backward. Unless solver.nested_ttr_caps is off, up to three more solves with the TTR
// capped at H/2, H/4, H/8 (on the smaller boxes the caps allow) are blended in where their TTR is
// well below their cap, so that a short TTR does not depend on the horizon (docs/numerics.md, "TTR
// across jumps"). solver.progress sees one progress from 0 to 1 over all of them; *stats sums them.
//
// Contract: the value function lives on the planning grid (not the forecast's) and its
// meta().planning_grid says which box and spacing were chosen and why; meta().steady_currents
// says a one-step forecast was held steady over [t_start, t_start + horizon_s]. Errors are those of
// ChoosePlanningGrid, MakeReachProblem and SolveBackward.
#ifndef HITCHHIKE_SERVER_PLANNING_HJ_MISSION_SOLVE_H_
#define HITCHHIKE_SERVER_PLANNING_HJ_MISSION_SOLVE_H_

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/flow/planning_grid.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/solver.h"
#include "server/planning/hj/value_function.h"

namespace hh {

absl::StatusOr<ValueFunction> SolveReach(const FlowField& forecast, const TargetDisk& target,
                                         double u_max_mps, double t_start_unix_s, double horizon_s,
                                         const SolverOptions& solver,
                                         const PlanningGridOptions& grid = {},
                                         SolveStats* stats = nullptr);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_HJ_MISSION_SOLVE_H_
