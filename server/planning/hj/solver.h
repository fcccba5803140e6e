// SolveBackward: integrates an HjProblem backward in time from t_end to t_start on a FlowField
// and returns the value function sampled at fixed output times.
//
// Method (docs/numerics.md): local Lax-Friedrichs numerical Hamiltonian with first-order, ENO2,
// WENO3 or WENO5 one-sided derivatives, TVD Runge-Kutta 1/2/3 in time, and an adaptive step
// dt = cfl / max_x[(|v_e|+u_max)/dx_e + (|v_n|+u_max)/dy_n], at most max_step_s when set. The last
// step lands on t_start; intermediate output slices are interpolated between steps unless
// exact_output_times is set. Work is split over latitude rows; the result is bit-identical for any
// thread count. Domain edges and obstacle neighbours use linear extrapolation of the free side
// (one-sided stencils), so obstacle values never enter a free node's update.
#ifndef HITCHHIKE_SERVER_PLANNING_HJ_SOLVER_H_
#define HITCHHIKE_SERVER_PLANNING_HJ_SOLVER_H_

#include <atomic>
#include <cstdint>
#include <functional>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/schemes.h"
#include "server/planning/hj/value_function.h"

namespace hh {

struct SolverOptions {
  // WENO3 by default. WENO5 is more accurate on smooth solutions but undershoots in reachable
  // channels a few cells wide, which small targets in strong currents make: on the jet with a
  // one-cell target it reads the TTR 2-4 % short at 1/40-1/80 deg, where WENO3 is within 1e-5
  // (docs/numerics.md, "Which scheme").
  SpatialScheme scheme = SpatialScheme::kWeno3;
  TimeScheme time_scheme = TimeScheme::kRk3;
  double cfl = 0.75;
  int threads = 1;
  double output_interval_s = 3600;
  // If true, steps are shortened to land on every output time. Otherwise (default) only the
  // last step is, and slices in between are linear in time between the two bracketing steps.
  bool exact_output_times = false;
  std::string forecast_id;
  // Width of the reachability target band in cells (0: the stencil half-width + 1).
  double target_band_cells = 0;
  // SolveReach only (mission_solve.h): blend in solves whose TTR is capped at H/2, H/4, ... (while
  // the cap's speed-bound radius spans 10 planning cells), each on the smaller box its cap
  // allows, so that a short TTR is not smeared by the jump to a long one (docs/numerics.md, "TTR
  // across jumps").
  bool nested_ttr_caps = true;
  // Optional (> 0): no time step longer than this, whatever the CFL allows. A running cost that
  // varies faster than the currents (the growth model's diurnal light) needs steps short against
  // its own time scale: RK3 integrates it by Simpson's rule over each step.
  double max_step_s = 0;
  // Guards against runaway solves (both return ResourceExhausted).
  int max_steps = 1000000;
  double max_output_bytes = 16e9;
  // Optional: set to true from another thread to abandon the solve (returns Cancelled).
  const std::atomic<bool>* cancel = nullptr;
  // Optional: called from the solving thread with the fraction of the horizon done, in [0, 1].
  std::function<void(double fraction)> progress;
};

struct SolveStats {
  int steps = 0;
  int64_t cell_stage_updates = 0;
  double wall_s = 0;
};

absl::StatusOr<ValueFunction> SolveBackward(const HjProblem& problem, const FlowField& flow,
                                            const SolverOptions& options,
                                            SolveStats* stats = nullptr);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_HJ_SOLVER_H_
