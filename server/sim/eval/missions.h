// Mission generation for the navigation evaluation (the seed's §5.3 protocol):
// random missions that are feasible on the TRUE currents.
//
// Method (docs/results.md): mission `index` is drawn from its own random stream (seed, index), so
// a set does not depend on the thread count and a resumed run regenerates the same missions.
//  1. Start time uniform in the window; start point uniform in area over the region's water
//     nodes at least `min_land_distance_km` from land, jittered uniformly within the node's
//     cell; a jittered point closer than `min_land_distance_km` (great circle, to the nearest
//     land node of the truth's grid) is redrawn, so every start keeps the distance itself.
//  2. The target, by `draw`:
//     - kForwardReach (the default, the seed's protocol): one forward reachability solve on the
//       truth from a disk of the target radius around the start
//       (server/planning/hj/forward_reach.h: the earliest arrival at every node, every path leaving
//       at the start time) over lead_max. The target centre is a node whose earliest arrival lies
//       in [lead_min, lead_max], drawn uniformly in area over those nodes (and at least 2 radii
//       from the start), jittered within its cell. Its lead is that earliest arrival. Targets
//       reached only by paths that turn are drawn too, and the leads are distributed as the area of
//       the set is, not uniformly.
//     - kConstantControl (before 2026-12-17; docs/results.md's tables): a lead L uniform in
//       [lead_min, lead_max], and an admissible path
//       integrated on the truth (the simulator's RK4) from the start for L with a constant
//       heading theta ~ U[0, 360) and thrust fraction f = sqrt(U[0, 1]); its end point is the
//       target centre. In a uniform current these endpoints are uniform in area over the
//       reachable disk; in a varying current they miss the part only turning paths reach. Paths
//       that strand or leave the domain, and targets within 2 radii of the start, are redrawn.
//  3. One backward multi-time reachability solve on the truth to that target (from the start
//     time over t_max, on a planning grid where the target spans `truth_grid.min_target_cells`
//     cells, 4 by default against the controllers' 2, without nested TTR caps) gives best in
//     hindsight; the mission is kept
//     only if the best-in-hindsight closed loop (heading from that value function, simulated on the
//     truth) reaches the target within t_max. Otherwise it is redrawn (up to max_attempts).
// The truth solve is returned with the mission: it IS the best-in-hindsight planner, so the
// evaluation solves the truth once per target.
#ifndef HITCHHIKE_SERVER_SIM_EVAL_MISSIONS_H_
#define HITCHHIKE_SERVER_SIM_EVAL_MISSIONS_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/flow/planning_grid.h"
#include "server/planning/hj/solver.h"
#include "server/planning/hj/value_function.h"
#include "server/sim/simulator.h"
#include "server/sim/synth/random.h"

namespace hh::eval {

// The truth solve's planning grid: the target spans at least 4 cells.
inline PlanningGridOptions HindsightGrid() {
  PlanningGridOptions g;
  g.min_target_cells = 4;
  return g;
}

enum class MissionDraw { kForwardReach, kConstantControl };
// "forward" | "paths", and back (InvalidArgument names both).
std::string MissionDrawName(MissionDraw d);
absl::StatusOr<MissionDraw> ParseMissionDraw(const std::string& name);

struct MissionGenOptions {
  double lon0_deg = 0, lat0_deg = 0, lon1_deg = 0, lat1_deg = 0;  // start region
  double window_start_unix_s = 0, window_end_unix_s = 0;          // start times
  uint64_t seed = 1;
  double min_land_distance_km = 20;
  double lead_min_s = 20 * 3600.0, lead_max_s = 120 * 3600.0;
  double target_radius_deg = 0.1;  // of great circle
  double u_max_mps = 0.1;
  double t_max_s = 150 * 3600.0;
  int max_attempts = 50;
  sim::SimOptions sim;   // step of the path and of the hindsight check
  SolverOptions solver;  // the truth solve
  // Its planning grid: finer than the controllers' (docs/results.md, "Best in hindsight").
  PlanningGridOptions truth_grid = HindsightGrid();
  MissionDraw draw = MissionDraw::kForwardReach;
};

struct GeneratedMission {
  int index = 0;
  sim::Mission mission;
  // The lead the target was drawn at: its earliest arrival by the forward solve, or the
  // duration of the admissible path it came from (MissionDraw).
  double lead_s = 0;
  sim::Control path_control;   // kConstantControl: the path's heading and thrust fraction
  double hindsight_ttr_s = 0;  // TTR at the start on the truth solve
  int attempts = 0;            // draws used (1 = the first was feasible)
  sim::Result hindsight;       // the best-in-hindsight closed loop (a success)
  std::shared_ptr<const ValueFunction> truth_value;  // best in hindsight's value function
};

// InvalidArgument unless lon0 < lon1, lat0 < lat1 and the region lies inside the grid's
// extent (the message names both).
absl::Status CheckStartRegion(const LonLatGrid& grid, const MissionGenOptions& options);

// Everything GenerateMission checks before drawing: the options' ranges (InvalidArgument), the
// truth's time coverage (OutOfRange) and CheckStartRegion. Lets a run refuse bad options before
// it writes anything.
absl::Status CheckMissionGenOptions(const FlowField& truth, const MissionGenOptions& options);

// Nodes of the truth's grid usable as starts: water at least min_land_distance_km from land and
// inside the region. Computed once per run. CheckStartRegion's error for a bad region;
// FailedPrecondition when there is no such node.
absl::StatusOr<std::vector<size_t>> StartNodes(const FlowField& truth,
                                               const MissionGenOptions& options);

// Step 1 of a draw alone: the start point and time (no target, speed or t_max), drawn from `rng`
// exactly as GenerateMission draws them: a start node by area, jittered uniformly within its
// cell, the whole draw repeated while the point is closer than min_land_distance_km to a land
// node of the truth's grid (great circle; after 1000 repeats the node itself is used). A
// default Mission when start_nodes is empty.
sim::Mission DrawStart(const FlowField& truth, const std::vector<size_t>& start_nodes,
                       const MissionGenOptions& options, synth::Rng& rng);

// Mission `index`. The truth must cover [window start, window end + t_max]. After max_attempts
// infeasible draws: ResourceExhausted for which IsInfeasibleMission is true (other errors, e.g.
// a runaway solve's ResourceExhausted, are not "infeasible").
absl::StatusOr<GeneratedMission> GenerateMission(const FlowField& truth,
                                                 const std::vector<size_t>& start_nodes,
                                                 const MissionGenOptions& options, int index);

// True for GenerateMission's "no feasible mission in max_attempts draws" only.
bool IsInfeasibleMission(const absl::Status& status);
// That status, for mission `index` after `attempts` draws (the safety draw returns it too).
absl::Status InfeasibleMissionError(int index, int attempts);

// The pieces of a draw that the safety benchmark's draw (safety_missions.h) shares:
// - DrawNodeByArea: a node of `nodes` (indices into g, non-empty) uniformly in area: uniformly
//   among them, kept with probability cos(lat) / cos_max (cos_max >= every node's cos(lat)).
// - DrawStartTime: the start time, uniform in the window, whole seconds.
// - SolveTruth: step 3's truth solve to m.target from m.start over m.t_max (nested caps off, on
//   options.truth_grid); nullptr when the target cannot be posed (its centre on land at the
//   grid's scale: a redraw), an error for anything else.
// - CheckHindsight: step 3's check: the start reachable on `value` and best in hindsight's closed
//   loop on the truth a success; nullopt otherwise. The mission returned has mission,
//   hindsight_ttr_s, hindsight and truth_value set (index, lead and attempts are the caller's).
size_t DrawNodeByArea(const LonLatGrid& g, const std::vector<size_t>& nodes, double cos_max,
                      synth::Rng& rng);
double DrawStartTime(const MissionGenOptions& options, synth::Rng& rng);
absl::StatusOr<std::shared_ptr<const ValueFunction>> SolveTruth(const FlowField& truth,
                                                                const sim::Mission& m,
                                                                const MissionGenOptions& options);
absl::StatusOr<std::optional<GeneratedMission>> CheckHindsight(
    const FlowField& truth, const sim::Mission& m, std::shared_ptr<const ValueFunction> value,
    const MissionGenOptions& options);

// Best in hindsight: the heading from one fixed value function (the truth solve); forecasts are
// ignored. Falls back to naive where the value function cannot answer.
class FixedValueController : public sim::Controller {
 public:
  explicit FixedValueController(std::shared_ptr<const ValueFunction> vf,
                                std::string name = "hindsight")
      : vf_(std::move(vf)), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  absl::Status OnForecast(const sim::ForecastCycle&, const sim::Mission&) override {
    return absl::OkStatus();
  }
  sim::Control Decide(const sim::VesselState& s, const sim::Mission& m) override;

 private:
  std::shared_ptr<const ValueFunction> vf_;
  std::string name_;
};

}  // namespace hh::eval

#endif  // HITCHHIKE_SERVER_SIM_EVAL_MISSIONS_H_
