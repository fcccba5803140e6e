// One place that turns a controller name into a sim::Controller, shared by `hitchhike eval
// navigation`, the what-if service and the benchmarks.
//
// Contract:
// - Names: "mtr", "naive", "floating", "waypoint", "classic" (ControllerNames(), in this order).
//   Unknown names fail with InvalidArgument listing the known ones.
// - ControllerConfig.solver is used by every HJ controller for its per-forecast solves.
// - Each call returns a fresh, single-threaded controller (one per simulated vessel).
#ifndef HITCHHIKE_SERVER_SIM_CONTROLLER_FACTORY_H_
#define HITCHHIKE_SERVER_SIM_CONTROLLER_FACTORY_H_

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/hj/solver.h"
#include "server/sim/simulator.h"
#include "server/sim/solve_cache.h"

namespace hh::sim {

struct ControllerConfig {
  SolverOptions solver;
  // Waypoint tracking: the vessel steers at the planned path's point this far ahead in time.
  double waypoint_lookahead_s = 3 * 3600.0;
  // Optional: multi-time solves shared by the controllers of one mission (solve_cache.h).
  std::shared_ptr<SolveCache> cache;
};

const std::vector<std::string>& ControllerNames();

absl::StatusOr<std::unique_ptr<Controller>> MakeController(std::string_view name,
                                                           const ControllerConfig& config = {});

}  // namespace hh::sim

#endif  // HITCHHIKE_SERVER_SIM_CONTROLLER_FACTORY_H_
