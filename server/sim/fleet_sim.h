// Multi-vessel closed loop: N vessels integrated together on the TRUE currents, each with its
// own performance policy (a sim::Controller that sees only the forecasts issued so far), their
// controls coordinated at every step (uncoordinated, the reactive baseline or LISIC;
// planning/fleet), with the fleet's connectivity metrics recorded per step.
//
// Contract:
// - The simulator's conventions (simulator.h): RK4 on the truth (kinematics.h) at a fixed step,
//   the control held over the step, forecasts delivered to every policy before the first
//   decision at or after their issue time (one cycle id once), the statuses checked after every
//   step in the simulator's order (stranded on the first step into land, out of domain, success
//   when inside the target disk, arrival interpolated along the step).
// - Every vessel starts at the same time with the same t_max (InvalidArgument otherwise);
//   missions[k] is vessel k's (its start, target and u_max). Ids are "v0", "v1", ... unless given.
// - Each step: the policies' controls are u_perf; the coordination turns the controls of the
//   fleet's active vessels into theirs (positions are current: age 0). Active = not lost: a
//   vessel that stranded or left the domain is out of the fleet from then on; a vessel that
//   arrived stays in the fleet with u_perf = 0 (its mission is done): it floats with the current
//   under the coordination's control alone (uncoordinated: it drifts; LISIC: c1 u_safe), so that
//   the others' connectivity and collisions are measured with it. Steering arrived vessels on at
//   the target would pile them onto its centre, and freezing them there would leave fixed
//   obstacles on the best way in: both count collisions no navigation would make. A vessel that
//   strands after arriving leaves the fleet and keeps its success. The run ends when every vessel
//   has arrived or is lost, or at start + t_max; each
//   vessel's Result then ends with a sample at the run's end (status timeout when it neither
//   arrived nor was lost).
// - Metrics, at the start of every step and at the end, over the active vessels: the
//   communication graph (d < flocking.r_com_m), lambda2 and components, isolated vessels,
//   collisions (pairs closer than flocking.r_coll_m), the closest pair, and the distance from
//   the flock centre to the target disk's edge (of missions[0]; graph_metrics.h). Summary:
//   collision (any pair below R_coll at any sample), disconnected (more than one component at a
//   sample with >= 2 active vessels), lambda2_min, IPM (eq. 8.6 over the run), the closest
//   pair over the run and d_min (the least flock-centre distance).
// - Deterministic: no randomness, no threads.
#ifndef HITCHHIKE_SERVER_SIM_FLEET_SIM_H_
#define HITCHHIKE_SERVER_SIM_FLEET_SIM_H_

#include <limits>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/fleet/flocking.h"
#include "server/planning/fleet/reactive.h"
#include "server/sim/simulator.h"

namespace hh::sim {

enum class Coordination { kUncoordinated, kReactive, kLisic };
// "uncoordinated" | "reactive" | "lisic", and back (InvalidArgument lists them).
std::string CoordinationName(Coordination c);
absl::StatusOr<Coordination> ParseCoordination(const std::string& name);
const std::vector<std::string>& CoordinationNames();

struct FleetSimOptions {
  SimOptions sim;
  Coordination coordination = Coordination::kLisic;
  fleet::FlockingOptions flocking;  // also R_com and R_coll of the metrics
  fleet::ReactiveOptions reactive;
};

struct FleetStep {
  double t_unix_s = 0;
  int active = 0;
  double lambda2 = 0;
  int components = 0;
  int isolated = 0;
  int collisions = 0;  // pairs closer than R_coll
  double min_pair_m = std::numeric_limits<double>::infinity();
  double centre_to_target_m = std::numeric_limits<double>::infinity();
  double mean_c1 = 0;  // LISIC: the mean blend weight of the active vessels
};

struct FleetSimResult {
  std::vector<Result> vessels;  // per vessel, as Simulate's (status, track, arrival, min dist)
  std::vector<FleetStep> steps;
  double end_unix_s = 0;
  bool collision = false;
  bool disconnected = false;
  double lambda2_min = std::numeric_limits<double>::infinity();
  double ipm = std::numeric_limits<double>::quiet_NaN();
  double min_pair_m = std::numeric_limits<double>::infinity();
  double d_min_m = std::numeric_limits<double>::infinity();
  int arrived = 0, lost = 0;
};

absl::StatusOr<FleetSimResult> SimulateFleet(const std::vector<Mission>& missions,
                                             const FlowField& truth, ForecastSource& forecasts,
                                             const std::vector<Controller*>& policies,
                                             const FleetSimOptions& options,
                                             const std::vector<std::string>& ids = {});

}  // namespace hh::sim

#endif  // HITCHHIKE_SERVER_SIM_FLEET_SIM_H_
