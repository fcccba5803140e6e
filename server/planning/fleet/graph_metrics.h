// Connectivity metrics of a fleet's communication graph (the seed's §8.2): the graph Laplacian,
// its Fiedler value, components, isolated vessels, collisions, the isolated-platform metric IPM
// and the flock centre's distance to a target.
//
// Contract (n vertices 0..n-1, undirected edges (a, b), a != b; duplicates count once):
// - Laplacian L = D - A, row-major n x n, A the 0/1 adjacency.
// - FiedlerValue: the second-smallest eigenvalue of L (Eigen's SelfAdjointEigenSolver,
//   eigenvalues only), clamped to >= 0; exactly 0 when the graph has more than one component (so
//   "disconnected" is lambda2 <= 0 without rounding noise), and 0 for n < 2. Known values: a path
//   of n vertices 2 - 2 cos(pi / n), the complete graph n. O(n^3): about 10 ms at n = 300.
// - ComponentCount (union-find, O(n + |E|)), IsolatedVertices (degree 0, ascending).
// - CollisionPairs: pairs (i < j) closer than r_coll_m in a PairGeometry.
// - IpmAccumulator: the seed's eq. 8.6, IPM = (1/T) * integral over [t0, t0 + T] of the number
//   of isolated vessels, with the count sampled at the start of each step and held over it
//   (left rectangles, as the control is held); T = last time - first time. NaN before two
//   samples; times must not decrease (InvalidArgument).
// - Connectivity: the communication graph of a PairGeometry (an edge for every pair closer than
//   r_com_m) with its Fiedler value, components, isolated vertices and closest pair.
// - FlockCentre: the normalised mean of the vessels' unit vectors on the sphere, as lon/lat
//   (the mean of the lon/lat when that mean vector vanishes). DistanceToTargetEdgeM: great-circle
//   distance from a point to a disk's edge, 0 inside.
#ifndef HITCHHIKE_SERVER_PLANNING_FLEET_GRAPH_METRICS_H_
#define HITCHHIKE_SERVER_PLANNING_FLEET_GRAPH_METRICS_H_

#include <limits>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/planning/fleet/fleet_input.h"

namespace hh::fleet {

using Edge = std::pair<int, int>;

// InvalidArgument for n < 0 or an edge with an end outside [0, n) or a == b.
absl::Status CheckGraph(int n, const std::vector<Edge>& edges);

absl::StatusOr<std::vector<double>> Laplacian(int n, const std::vector<Edge>& edges);
absl::StatusOr<double> FiedlerValue(int n, const std::vector<Edge>& edges);
absl::StatusOr<int> ComponentCount(int n, const std::vector<Edge>& edges);
absl::StatusOr<std::vector<int>> IsolatedVertices(int n, const std::vector<Edge>& edges);

std::vector<Edge> CollisionPairs(const PairGeometry& g, double r_coll_m);

struct Connectivity {
  std::vector<Edge> edges;
  double lambda2 = 0;
  int components = 0;
  std::vector<int> isolated;
  int closest_a = -1, closest_b = -1;  // -1 with fewer than two vertices
  double closest_m = std::numeric_limits<double>::infinity();
};
absl::StatusOr<Connectivity> CommunicationGraph(const PairGeometry& g, double r_com_m);

class IpmAccumulator {
 public:
  absl::Status Add(double t_s, int isolated);
  double Value() const;  // NaN before two samples
  double integral_s() const { return integral_s_; }

 private:
  bool any_ = false;
  double t0_ = 0, t_last_ = 0, integral_s_ = 0;
  int last_count_ = 0;
};

struct LonLatPoint {
  double lon_deg = 0, lat_deg = 0;
};
LonLatPoint FlockCentre(const std::vector<double>& lon_deg, const std::vector<double>& lat_deg);
double DistanceToTargetEdgeM(const LonLatPoint& p, double target_lon_deg, double target_lat_deg,
                             double radius_m);

}  // namespace hh::fleet

#endif  // HITCHHIKE_SERVER_PLANNING_FLEET_GRAPH_METRICS_H_
