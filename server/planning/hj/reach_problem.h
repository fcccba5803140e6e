// HjProblem: everything the backward HJ solver needs besides the flow field, and builders for
// the two problem families (multi-time reachability now, growth-style running costs later).
//
// The PDE (seed §6.2), solved backward from t_end to t_start on the flow's grid:
//   dJ/dt = -extremum_u [ grad J . f(x, u, t) + l(x, t) ] + J / tau,   f = v(x, t) + u, |u| <=
//   u_max
// where extremum is min for Objective::kMinimize (time-to-reach) and max for kMaximize (growth).
// Nodes in `frozen` have no dynamics: dJ/dt = -frozen_running_cost there (reachability uses
// frozen = target disk and running cost -1, i.e. dJ/dt = 1). Nodes in `obstacle` are never
// updated, never read by a neighbour's stencil, and stored as +infinity.
#ifndef HITCHHIKE_SERVER_PLANNING_HJ_REACH_PROBLEM_H_
#define HITCHHIKE_SERVER_PLANNING_HJ_REACH_PROBLEM_H_

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"

namespace hh {

enum class Objective { kMinimize, kMaximize };

struct TargetDisk {
  double lon_deg = 0;
  double lat_deg = 0;
  double radius_m = 0;
};

struct HjProblem {
  std::string kind = "reach";  // "reach" or "running-cost"
  Objective objective = Objective::kMinimize;
  double u_max_mps = 0;
  double t_start_unix_s = 0;
  double t_end_unix_s = 0;
  TargetDisk target;                   // metadata (and the frozen set for "reach")
  std::vector<double> terminal_value;  // J(x, t_end), one per node
  std::vector<uint8_t> obstacle;       // 1 = obstacle
  std::vector<uint8_t> frozen;         // 1 = frozen dynamics
  double frozen_running_cost = -1.0;   // l inside the frozen set
  // Reachability: free nodes within a few cells of `target` take their value from the exact
  // answer of a locally uniform current (local_reach.h) wherever that model reaches the disk,
  // instead of differencing across the sub-cell disk edge; see numerics.md "Target band".
  bool local_target_band = false;
  // Great-circle signed distance (m) to the target disk's edge, negative inside (metadata; the
  // classic fixed-time controller uses it as its terminal value).
  std::vector<double> target_sdf_m;
  std::vector<double> running_cost;  // static l(x) per node; empty means 0
  // Optional time-varying running cost, called once per RK stage to fill l for every node.
  std::function<void(double t_unix_s, double* l_per_node)> running_cost_at;
  double discount_tau_s = std::numeric_limits<double>::infinity();
  // Reachability: the terminal value is the gap to the disk over this speed (m/s), so that J * it
  // is the closest approach. It is the largest ground speed, u_max + max|v|: J then rises no more
  // steeply outside the reachable set than inside it, which keeps the jump at the edge of a
  // strong current's reachable tube (arrives early vs. just misses) small (numerics.md).
  double gap_speed_mps = 0;
  // Reachability, optional (> 0): time-to-reach capped at this many seconds, J <= t - t_end + cap
  // at every free node and stage. The exact capped value is min(TTR, cap) (an optimal path from
  // a TTR below the cap never meets the cap), so nodes below the cap keep their answer while the
  // jump between "arrives early" and "arrives late or never" is at most the cap. Nodes at the cap
  // mean "not within the cap". SolveReach nests such solves (mission_solve.h).
  double ttr_cap_s = 0;
  // Optional, one per node: J <= value_ceiling at every node and stage (the avoid problem's
  // running minimum of the clearance, avoid.h).
  std::vector<double> value_ceiling;
};

// Multi-time reachability to a target disk: terminal value = great-circle distance to the disk
// over gap_speed_mps = u_max + max|v| (0 inside), frozen set = the disk, obstacles = the flow's
// land mask (plus `extra`). Any radius works, also one smaller than a cell (the band decides the
// nodes around it). Fails on a non-positive speed or radius, a target outside the grid or whose
// nearest node is land, or a time span the flow does not cover.
absl::StatusOr<HjProblem> MakeReachProblem(const FlowField& flow, const TargetDisk& target,
                                           double u_max_mps, double t_start_unix_s,
                                           double horizon_s);

// Fixed terminal time: J(x, t_end) = the great-circle signed distance to the disk's edge (m,
// negative inside), no frozen set, no running cost. J(x, t) <= 0 exactly when a path from (x, t)
// is inside the disk AT t_end (the classic HJ controller's value; forward_reach.h runs it on the
// time-reversed flow). J is Lipschitz, unlike multi-time reachability's, which jumps where the
// time-to-reach does. Fails as MakeReachProblem does.
absl::StatusOr<HjProblem> MakeFixedTimeReachProblem(const FlowField& flow, const TargetDisk& target,
                                                    double u_max_mps, double t_start_unix_s,
                                                    double horizon_s);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_HJ_REACH_PROBLEM_H_
