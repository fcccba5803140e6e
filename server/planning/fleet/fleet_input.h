// The fleet query's input and answer, shared by the LISIC controller (flocking.h) and the
// reactive and uncoordinated baselines (reactive.h): one snapshot of a fleet's vessels, each with
// its position, the age of that position and its own performance control u_perf (the heading and
// thrust its mission's value function gives), and the blended answer per vessel and per fleet.
//
// Contract:
// - Positions lon/lat in degrees (lon any finite value, lat in [-90, 90]); headings clockwise
//   from true north in degrees; thrust fractions of u_max in [0, 1]; ages in seconds (>= 0).
// - CheckFleetInput: InvalidArgument, naming the vessel, for an empty or duplicate id, a
//   non-finite or out-of-range field; InvalidArgument for an empty fleet. Never crashes.
// - A vessel whose position is older than max_position_age_s is stale: it is flagged, left out
//   of every pair (it neither pushes nor pulls anyone) and of the fleet metrics, and its answer
//   is its own u_perf with c1 = 0.
// - PairGeometry: great-circle distances (haversine, sphere of kEarthRadiusM, as
//   geo/sphere.h) and, for each ordered pair (i, j), the unit vector in the local east/north
//   tangent plane at i along the initial great-circle bearing from i towards j (the zero vector
//   when the two positions coincide). O(N^2) in time and memory.
#ifndef HITCHHIKE_SERVER_PLANNING_FLEET_FLEET_INPUT_H_
#define HITCHHIKE_SERVER_PLANNING_FLEET_FLEET_INPUT_H_

#include <limits>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace hh::fleet {

struct FleetVesselInput {
  std::string id;
  double lon_deg = 0, lat_deg = 0;
  double perf_heading_deg = 0;      // u_perf: heading from the vessel's own policy
  double perf_thrust_fraction = 0;  // u_perf: thrust fraction of u_max, [0, 1]
  double position_age_s = 0;        // age of the position at the query time
};

struct VesselAnswer {
  std::string id;
  double heading_deg = 0;
  double thrust_fraction = 0;
  double perf_heading_deg = 0;  // u_perf as given
  double perf_thrust_fraction = 0;
  double c1 = 0;          // weight of the safety control in the blend (0: u_perf alone)
  bool stale = false;     // position older than the limit: u_perf, excluded from every pair
  bool isolated = false;  // no edge to any other fresh vessel (fleets of >= 2 fresh vessels)
  std::vector<std::string> at_risk_with;  // partners of this vessel's at-risk pairs, sorted
  std::string mode;  // reactive baseline: "go-to-goal" | "maintain" | "achieve"; else empty
};

struct ClosestPair {
  std::string a, b;  // a < b; empty with fewer than two fresh vessels
  double distance_m = std::numeric_limits<double>::infinity();
};

struct FleetAnswer {
  std::vector<VesselAnswer> vessels;  // in input order
  int fresh_vessels = 0;
  double lambda2 = 0;  // Fiedler value of the fresh vessels' graph (graph_metrics.h)
  int components = 0;  // connected components of that graph
  ClosestPair closest;
};

absl::Status CheckFleetInput(const std::vector<FleetVesselInput>& vessels);

// Distances and directions between n points, row-major n x n (diagonal 0).
struct PairGeometry {
  int n = 0;
  std::vector<double> distance_m;
  // [i * n + j]: the unit vector (east, north) at i towards j.
  std::vector<double> east, north;
  size_t At(int i, int j) const { return static_cast<size_t>(i) * n + j; }
  double Distance(int i, int j) const { return distance_m[At(i, j)]; }
};

PairGeometry ComputePairGeometry(const std::vector<double>& lon_deg,
                                 const std::vector<double>& lat_deg);

// The answer of a vessel that keeps its own control (stale vessels, the uncoordinated baseline).
VesselAnswer PerformanceAnswer(const FleetVesselInput& v);

}  // namespace hh::fleet

#endif  // HITCHHIKE_SERVER_PLANNING_FLEET_FLEET_INPUT_H_
