// A forecast source whose cycles carry obstacles (e.g. shallow water from a bathymetry) added to
// their land mask: what an obstacle-aware planner sees, while the wrapped source stays what a
// planner without obstacles sees.
//
// Contract:
// - CycleIssuedAt(t) asks the wrapped source and returns its cycle with `add_obstacles` applied
//   to a copy of the field (the wrapped cycle is not changed) and the id suffixed with `tag`, so
//   that a SolveCache never mixes the two. Errors of either are returned unchanged.
// - Each cycle id is converted once and shared (shared_ptr<const FlowField>); thread-safe when
//   the wrapped source and add_obstacles are (a conversion runs outside the lock; two callers
//   of a new id may both convert it, the first stored wins).
#ifndef HITCHHIKE_SERVER_SIM_OBSTACLE_SOURCE_H_
#define HITCHHIKE_SERVER_SIM_OBSTACLE_SOURCE_H_

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "absl/status/status.h"
#include "server/planning/flow/flow_field.h"
#include "server/sim/simulator.h"

namespace hh::sim {

using AddObstaclesFn = std::function<absl::Status(FlowField* flow)>;

class ObstacleForecastSource : public ForecastSource {
 public:
  ObstacleForecastSource(std::shared_ptr<ForecastSource> base, AddObstaclesFn add_obstacles,
                         std::string tag)
      : base_(std::move(base)), add_(std::move(add_obstacles)), tag_(std::move(tag)) {}
  absl::StatusOr<ForecastCycle> CycleIssuedAt(double issue_unix_s) override;

 private:
  std::shared_ptr<ForecastSource> base_;
  AddObstaclesFn add_;
  std::string tag_;
  std::mutex mu_;
  std::map<std::string, std::shared_ptr<const FlowField>> converted_;
};

}  // namespace hh::sim

#endif  // HITCHHIKE_SERVER_SIM_OBSTACLE_SOURCE_H_
