// Mission generation for the stranding benchmark (`hitchhike eval safety`, the seed's §7.5):
// targets near obstacles, starts from the TRUE backward reachable tube.
//
// Method: mission `index` is drawn from its own random stream (seed, index), as in missions.h,
// on a truth whose land mask already holds the obstacles (land and shallow water).
//  1. Start time uniform in the window (DrawStartTime).
//  2. The target centre: a truth node in the region whose great-circle distance to the nearest
//     obstacle node lies in [target_obstacle_min_deg, target_obstacle_max_deg] (degrees of great
//     circle), drawn uniformly in area (SafetyTargetNodes, DrawNodeByArea), jittered within its
//     cell; a jittered point outside the range or on an obstacle is redrawn.
//  3. One backward multi-time solve on the truth to that target from the start time over t_max
//     (SolveTruth: best in hindsight's value function). The start is a truth node in the region,
//     not an obstacle, at least min_land_distance_km from the obstacles and a cell from the grid
//     edge, whose time-to-reach on that solve at the start time lies in [lead_min, lead_max]
//     (5-9 days by default): uniformly in area over those nodes, jittered within its cell, the
//     jittered point kept if it still has a TTR in the range and the distance (else another node,
//     up to 20 times). No such node: a redraw of target and time.
//  4. Best in hindsight's closed loop on the truth must reach the target (CheckHindsight); the
//     mission's lead is best in hindsight's TTR at the start.
// After max_attempts failed draws: InfeasibleMissionError (IsInfeasibleMission).
#ifndef HITCHHIKE_SERVER_SIM_EVAL_SAFETY_MISSIONS_H_
#define HITCHHIKE_SERVER_SIM_EVAL_SAFETY_MISSIONS_H_

#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/sim/eval/missions.h"

namespace hh::eval {

struct SafetyMissionOptions {
  // Region (targets and starts), window, seed, radius, speed, t_max, the lead range of the
  // starts' TTR, the starts' distance from obstacles, solver and truth grid.
  MissionGenOptions base;
  double target_obstacle_min_deg = 0.025;
  double target_obstacle_max_deg = 3.0;
};

// The base defaults of the benchmark: T_max 240 h, starts 5-9 days out, 0.1 deg targets, starts
// anywhere off the obstacles.
SafetyMissionOptions DefaultSafetyMissionOptions();

// InvalidArgument for a bad distance range (0 <= min < max) on top of CheckMissionGenOptions.
absl::Status CheckSafetyMissionOptions(const FlowField& truth, const SafetyMissionOptions& options);

// Target nodes (step 2) and start nodes (the region's water nodes at least min_land_distance_km
// from obstacles, a cell from the grid's edge); FailedPrecondition when either is empty.
struct SafetyNodes {
  std::vector<size_t> targets;
  std::vector<size_t> starts;
};
absl::StatusOr<SafetyNodes> SafetyMissionNodes(const FlowField& truth,
                                               const SafetyMissionOptions& options);

absl::StatusOr<GeneratedMission> GenerateSafetyMission(const FlowField& truth,
                                                       const SafetyNodes& nodes,
                                                       const SafetyMissionOptions& options,
                                                       int index);

}  // namespace hh::eval

#endif  // HITCHHIKE_SERVER_SIM_EVAL_SAFETY_MISSIONS_H_
