// LISIC, the low-interference safe interaction controller (the seed's eqs. 8.7-8.12 and 8.16):
// each vessel's performance control u_perf blended with a flocking safety control that keeps the
// fleet within radio range (R_com) and apart (R_coll).
//
// Contract (docs/numerics.md, "Fleet coordination"):
// - Distances d_ij are great-circle metres; the potentials are evaluated with d in km (the seed's
//   unit), so psi' is per km and rho is compared with |sum grad psi| in those units.
//   Connected pairs (sigma_ij = 1): psi = kappa R / (d (R - d)),
//     psi'(d) = -kappa R (R - 2d) / (d^2 (R - d)^2): negative below R/2 (repulsion), positive above
//     (attraction), zero at R/2.
//   Disconnected pairs (sigma_ij = 0): psi = sqrt(d - R + eps), psi' = 1 / (2 sqrt(d - R + eps)).
//   Near the singularities (d < clip, d > R - clip for connected pairs; d - R + eps < clip for
//   disconnected ones) |psi'| is held at its value at the clip distance, so nothing is infinite.
// - Gradients in the local tangent plane at vessel i: grad_i psi_ij = -psi'(d_ij) n_ij with n_ij
//   the east/north unit vector at i along the great circle towards j (fleet_input.h), summed over
//   every other fresh vessel: G_i = sum_j grad_i psi_ij.
// - u_safe_i = -U_max G_i / |G_i| (thrust fraction 1 along -G_i).
// - Blend: u_i = c1 u_safe_i + (1 - c1) u_perf_i (vectors: thrust fraction along the heading),
//   c1 = e^a / (e^a + e^rho) with a = |G_i|, computed as the logistic of (a - rho), which is exact
//   and finite for any a (1 for a = +inf, 0 for a - rho below about -745). rho defaults to the
//   seed's softmax: |u_perf_i| (its thrust fraction); a fixed rho replaces it. G_i = 0 (a lone
//   fresh vessel) has no safety direction: c1 = 0 and u_i = u_perf_i. The answer is the heading of
//   u_i and thrust fraction min(1, |u_i|) (u_perf's heading at zero thrust when u_i = 0).
// - Edge state sigma_ij with hysteresis (eq. 8.9): a connected pair stays connected while
//   d < R_com; a disconnected pair is connected again only when d < R_com - eps; a pair with no
//   state starts connected iff d < R_com. The state is data the caller keeps (EdgeState) and
//   passes back: with its update time, so that a server can persist it. A state older than
//   edge_state_max_age_s at the query time is discarded (every pair starts afresh); a query
//   before the state's update time is InvalidArgument. After a query the state holds the pairs
//   of the fresh vessels and keeps, unchanged, those of stale vessels still in the fleet; pairs
//   of vessels not in the query are dropped.
// - Flags: isolated (no communication edge, d < R_com, to any other fresh vessel in a fleet of
//   >= 2 fresh vessels); at_risk_with: partners j with d_ij < at_risk_collision_m or a connected
//   pair with d_ij >= R_com - eps. Fleet: lambda2, components and closest pair of the fresh
//   vessels' communication graph (graph_metrics.h).
// - Bad input (fleet_input.h's CheckFleetInput, bad options, a non-finite time) is
//   InvalidArgument; never a crash. Deterministic: the same input and state give the same answer.
//   O(N^2) pairs and O(N^3) for lambda2 (docs/performance.md).
#ifndef HITCHHIKE_SERVER_PLANNING_FLEET_FLOCKING_H_
#define HITCHHIKE_SERVER_PLANNING_FLEET_FLOCKING_H_

#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/planning/fleet/fleet_input.h"

namespace hh::fleet {

struct FlockingOptions {
  double r_com_m = 9000;                                  // radio range
  double r_coll_m = 100;                                  // collision distance
  double epsilon_m = 300;                                 // hysteresis
  double kappa = 2;                                       // weight of the connected potential
  double rho = std::numeric_limits<double>::quiet_NaN();  // NaN: |u_perf| (the seed's softmax)
  double grad_clip_m = 10;                   // |psi'| held constant this close to a singularity
  double max_position_age_s = 3 * 3600.0;    // older positions are stale
  double edge_state_max_age_s = 6 * 3600.0;  // an older EdgeState is discarded
  double at_risk_collision_m = 300;          // pairs closer than this are at risk
};

absl::Status CheckFlockingOptions(const FlockingOptions& o);

// The per-pair edge state sigma_ij and its time; keys are (smaller id, larger id).
struct EdgeState {
  double updated_unix_s = std::numeric_limits<double>::quiet_NaN();  // NaN: never updated
  std::map<std::pair<std::string, std::string>, bool> connected;
};

// The potentials and their slopes (per km), with the clipping of the contract.
double ConnectedPotential(double d_m, const FlockingOptions& o);
double ConnectedSlopePerKm(double d_m, const FlockingOptions& o);
double DisconnectedPotential(double d_m, const FlockingOptions& o);
double DisconnectedSlopePerKm(double d_m, const FlockingOptions& o);

// sigma after a step at distance d_m, from the prior state (nullopt-like: has_prior false).
bool NextEdgeState(bool has_prior, bool prior_connected, double d_m, const FlockingOptions& o);

// c1 = e^a / (e^a + e^rho), as the logistic of a - rho.
double BlendWeight(double a, double rho);

// One LISIC query at now_unix_s. `state` may be null (no memory: every pair starts afresh).
absl::StatusOr<FleetAnswer> LisicHeadings(const std::vector<FleetVesselInput>& vessels,
                                          double now_unix_s, const FlockingOptions& options,
                                          EdgeState* state);

// The fresh vessels' indices (position age <= max_position_age_s) and their geometry.
struct FreshFleet {
  std::vector<int> index;  // into the input
  PairGeometry geometry;
};
FreshFleet SelectFresh(const std::vector<FleetVesselInput>& vessels, double max_position_age_s);

// Fills answer's fleet fields (lambda2, components, closest) and the vessels' isolated flags
// from the fresh vessels' communication graph.
absl::Status SetFleetMetrics(const std::vector<FleetVesselInput>& vessels, const FreshFleet& fresh,
                             double r_com_m, FleetAnswer* answer);

}  // namespace hh::fleet

#endif  // HITCHHIKE_SERVER_PLANNING_FLEET_FLOCKING_H_
