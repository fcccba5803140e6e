#include "server/planning/fleet/graph_metrics.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "absl/strings/str_cat.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/geo/sphere.h"

namespace hh::fleet {
namespace {

std::vector<int> Degrees(int n, const std::vector<Edge>& edges, std::vector<char>* adjacency) {
  adjacency->assign(static_cast<size_t>(n) * n, 0);
  std::vector<int> degree(n, 0);
  for (const auto& [a, b] : edges) {
    char& e = (*adjacency)[static_cast<size_t>(a) * n + b];
    if (e) continue;  // a duplicate
    e = (*adjacency)[static_cast<size_t>(b) * n + a] = 1;
    ++degree[a];
    ++degree[b];
  }
  return degree;
}

int Find(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

absl::Status CheckGraph(int n, const std::vector<Edge>& edges) {
  if (n < 0) return absl::InvalidArgumentError(absl::StrCat("a graph of ", n, " vertices"));
  for (const auto& [a, b] : edges) {
    if (a < 0 || b < 0 || a >= n || b >= n || a == b) {
      return absl::InvalidArgumentError(
          absl::StrCat("edge (", a, ", ", b, ") is not an edge of a graph of ", n, " vertices"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<double>> Laplacian(int n, const std::vector<Edge>& edges) {
  if (absl::Status s = CheckGraph(n, edges); !s.ok()) return s;
  std::vector<char> adj;
  const std::vector<int> degree = Degrees(n, edges, &adj);
  std::vector<double> l(static_cast<size_t>(n) * n, 0.0);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const size_t k = static_cast<size_t>(i) * n + j;
      l[k] = i == j ? degree[i] : -static_cast<double>(adj[k]);
    }
  }
  return l;
}

absl::StatusOr<int> ComponentCount(int n, const std::vector<Edge>& edges) {
  if (absl::Status s = CheckGraph(n, edges); !s.ok()) return s;
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  int components = n;
  for (const auto& [a, b] : edges) {
    const int ra = Find(parent, a), rb = Find(parent, b);
    if (ra != rb) {
      parent[ra] = rb;
      --components;
    }
  }
  return components;
}

absl::StatusOr<double> FiedlerValue(int n, const std::vector<Edge>& edges) {
  auto components = ComponentCount(n, edges);
  if (!components.ok()) return components.status();
  if (n < 2 || *components > 1) return 0.0;
  auto l = Laplacian(n, edges);
  if (!l.ok()) return l.status();
  const Eigen::Map<const Eigen::MatrixXd> m(l->data(), n, n);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(m, Eigen::EigenvaluesOnly);
  if (solver.info() != Eigen::Success) {
    return absl::InternalError("the Laplacian's eigenvalues did not converge");
  }
  return std::max(0.0, solver.eigenvalues()(1));  // ascending
}

absl::StatusOr<std::vector<int>> IsolatedVertices(int n, const std::vector<Edge>& edges) {
  if (absl::Status s = CheckGraph(n, edges); !s.ok()) return s;
  std::vector<char> adj;
  const std::vector<int> degree = Degrees(n, edges, &adj);
  std::vector<int> out;
  for (int i = 0; i < n; ++i) {
    if (degree[i] == 0) out.push_back(i);
  }
  return out;
}

std::vector<Edge> CollisionPairs(const PairGeometry& g, double r_coll_m) {
  std::vector<Edge> out;
  for (int i = 0; i < g.n; ++i) {
    for (int j = i + 1; j < g.n; ++j) {
      if (g.Distance(i, j) < r_coll_m) out.emplace_back(i, j);
    }
  }
  return out;
}

absl::StatusOr<Connectivity> CommunicationGraph(const PairGeometry& g, double r_com_m) {
  Connectivity c;
  for (int i = 0; i < g.n; ++i) {
    for (int j = i + 1; j < g.n; ++j) {
      const double d = g.Distance(i, j);
      if (d < r_com_m) c.edges.emplace_back(i, j);
      if (d < c.closest_m) {
        c.closest_m = d;
        c.closest_a = i;
        c.closest_b = j;
      }
    }
  }
  auto components = ComponentCount(g.n, c.edges);
  if (!components.ok()) return components.status();
  c.components = *components;
  auto lambda2 = FiedlerValue(g.n, c.edges);
  if (!lambda2.ok()) return lambda2.status();
  c.lambda2 = *lambda2;
  auto isolated = IsolatedVertices(g.n, c.edges);
  if (!isolated.ok()) return isolated.status();
  c.isolated = *std::move(isolated);
  return c;
}

absl::Status IpmAccumulator::Add(double t_s, int isolated) {
  if (!std::isfinite(t_s) || isolated < 0) {
    return absl::InvalidArgumentError("IPM sample needs a finite time and a count >= 0");
  }
  if (any_) {
    if (t_s < t_last_) {
      return absl::InvalidArgumentError(
          absl::StrCat("IPM sample at ", t_s, " s is before the previous one at ", t_last_, " s"));
    }
    integral_s_ += last_count_ * (t_s - t_last_);
  } else {
    t0_ = t_s;
    any_ = true;
  }
  t_last_ = t_s;
  last_count_ = isolated;
  return absl::OkStatus();
}

double IpmAccumulator::Value() const {
  if (!any_ || !(t_last_ > t0_)) return std::numeric_limits<double>::quiet_NaN();
  return integral_s_ / (t_last_ - t0_);
}

LonLatPoint FlockCentre(const std::vector<double>& lon_deg, const std::vector<double>& lat_deg) {
  const size_t n = std::min(lon_deg.size(), lat_deg.size());
  if (n == 0) return {};
  double x = 0, y = 0, z = 0, lon_sum = 0, lat_sum = 0;
  for (size_t k = 0; k < n; ++k) {
    const double p = lat_deg[k] * kDegToRad, l = lon_deg[k] * kDegToRad;
    x += std::cos(p) * std::cos(l);
    y += std::cos(p) * std::sin(l);
    z += std::sin(p);
    lon_sum += lon_deg[k];
    lat_sum += lat_deg[k];
  }
  const double h = std::hypot(x, y);
  if (std::hypot(h, z) < 1e-12 * static_cast<double>(n)) {
    return {lon_sum / static_cast<double>(n), lat_sum / static_cast<double>(n)};
  }
  return {std::atan2(y, x) * kRadToDeg, std::atan2(z, h) * kRadToDeg};
}

double DistanceToTargetEdgeM(const LonLatPoint& p, double target_lon_deg, double target_lat_deg,
                             double radius_m) {
  return std::max(
      0.0, GreatCircleDistanceM(p.lon_deg, p.lat_deg, target_lon_deg, target_lat_deg) - radius_m);
}

}  // namespace hh::fleet
