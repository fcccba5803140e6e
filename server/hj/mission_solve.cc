#include "server/hj/mission_solve.h"

#include <utility>

namespace hh {

absl::StatusOr<ValueFunction> SolveReach(const FlowField& forecast, const TargetDisk& target,
                                         double u_max_mps, double t_start, double horizon_s,
                                         const SolverOptions& solver,
                                         const PlanningGridOptions& grid, SolveStats* stats) {
  auto pf = PlanningFlowFor(forecast, target.lon_deg, target.lat_deg, target.radius_m, u_max_mps,
                            horizon_s, grid);
  if (!pf.ok()) return pf.status();
  auto problem = MakeReachProblem(pf->flow, target, u_max_mps, t_start, horizon_s);
  if (!problem.ok()) return problem.status();
  auto vf = SolveBackward(*problem, pf->flow, solver, stats);
  if (!vf.ok()) return vf.status();
  ValueMeta meta = vf->meta();
  meta.planning_grid = pf->plan.note;
  meta.forecast_box = forecast.grid().Box();
  return vf->WithMeta(std::move(meta));
}

}  // namespace hh
