// The fleet baselines of the seed's Table 8.1: HJR-Reactive (each vessel reacts to its two
// nearest neighbours, after the UPenn reactive rules the seed cites) and uncoordinated (every
// vessel follows its own u_perf).
//
// Contract (docs/numerics.md, "Fleet coordination"):
// - Reactive: for vessel i and each of its two nearest fresh neighbours x (great-circle
//   distance, ties by input order), g_x = d_ix^2 - R^2 with R = r_com_m, and
//   s_x = -1 (repel) when g_x <= -delta_repel^2, +1 (attract) when g_x >= -delta_attract^2,
//   else 0. With the defaults R 9000 m, delta_repel 8800 m, delta_attract 2000 m, delta_achieve
//   500 m: repel below 1887 m, attract above 8775 m.
//   Modes: s_a = s_b = 0: go-to-goal, u_i = u_perf_i. Else, when g_a > -delta_achieve^2 and
//   g_b > -delta_achieve^2 (both neighbours beyond 8986 m): achieve-connectivity,
//   u_i = (k1 / U_max) (s_a n_ia + s_b n_ib) with n_ix the unit vector at i towards x (the seed's
//   -k1 (s_a dg_a/dx_i + s_b dg_b/dx_i), normalised gradients, as a thrust fraction); else
//   maintain-connectivity, u_i = that + k2 u_perf_i. k1 is a speed (0.25 m/s), k2 = 1. The
//   answer is the heading of u_i and thrust min(1, |u_i|). With one neighbour only s_a and g_a
//   count; a lone fresh vessel goes to its goal. c1 is 0 (no blend weight).
// - Uncoordinated: u_perf for every vessel.
// - Both: stale vessels (older than max_position_age_s) keep u_perf and are left out of
//   neighbours and metrics; the fleet fields and the isolated flags are as flocking.h's
//   (communication graph d < r_com_m). Bad input is InvalidArgument.
#ifndef HITCHHIKE_SERVER_PLANNING_FLEET_REACTIVE_H_
#define HITCHHIKE_SERVER_PLANNING_FLEET_REACTIVE_H_

#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/fleet/fleet_input.h"

namespace hh::fleet {

struct ReactiveOptions {
  double r_com_m = 9000;
  double delta_repel_m = 8800;
  double delta_attract_m = 2000;
  double delta_achieve_m = 500;
  double k1_mps = 0.25;
  double k2 = 1;
  double max_position_age_s = 3 * 3600.0;
};

absl::Status CheckReactiveOptions(const ReactiveOptions& o);

absl::StatusOr<FleetAnswer> ReactiveHeadings(const std::vector<FleetVesselInput>& vessels,
                                             double u_max_mps, const ReactiveOptions& options);

absl::StatusOr<FleetAnswer> UncoordinatedHeadings(const std::vector<FleetVesselInput>& vessels,
                                                  double r_com_m, double max_position_age_s);

}  // namespace hh::fleet

#endif  // HITCHHIKE_SERVER_PLANNING_FLEET_REACTIVE_H_
