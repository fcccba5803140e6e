#include "server/planning/hj/value_function.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_format.h"
#include "server/planning/common/time_util.h"

namespace hh {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Picks the derivative along one axis from the backward (dm) and forward (dp) differences.
// Where both agree in sign the field is monotone and the centred difference is used; otherwise
// the node is a kink and the Godunov (upwind) rule picks the side the optimal motion descends
// (minimise) or ascends (maximise) into, or 0 at a valley.
double UpwindConsistent(bool has_m, double dm, bool has_p, double dp, Objective obj) {
  if (has_m && has_p) {
    if (dm * dp > 0) return 0.5 * (dm + dp);
    const double sign = obj == Objective::kMinimize ? 1.0 : -1.0;
    const double a = std::max(sign * dm, 0.0), b = std::max(-sign * dp, 0.0);
    if (a >= b && a > 0) return dm;
    if (b > 0) return dp;
    return 0.0;
  }
  if (has_m) return dm;
  if (has_p) return dp;
  return 0.0;
}

}  // namespace

ValueFunction::ValueFunction(LonLatGrid grid, std::vector<double> times, std::vector<float> values,
                             std::vector<uint8_t> obstacle, ValueMeta meta)
    : grid_(grid), times_(std::move(times)), meta_(std::move(meta)) {
  struct Owned {
    std::vector<float> values;
    std::vector<uint8_t> obstacle;
  };
  auto owned = std::make_shared<Owned>(Owned{std::move(values), std::move(obstacle)});
  values_ = owned->values;
  obstacle_ = owned->obstacle;
  keepalive_ = std::move(owned);
}

ValueFunction::ValueFunction(LonLatGrid grid, std::vector<double> times,
                             std::span<const float> values, std::span<const uint8_t> obstacle,
                             ValueMeta meta, std::shared_ptr<const void> keepalive)
    : grid_(grid),
      times_(std::move(times)),
      keepalive_(std::move(keepalive)),
      values_(values),
      obstacle_(obstacle),
      meta_(std::move(meta)) {}

ValueFunction ValueFunction::WithMeta(ValueMeta meta) const {
  return ValueFunction(grid_, times_, values_, obstacle_, std::move(meta), keepalive_);
}

absl::Status ValueFunction::CheckQuery(double lon, double lat, double t) const {
  if (!grid_.Contains(lon, lat)) {
    return absl::OutOfRangeError(
        absl::StrFormat("position (%g, %g) is outside the value grid [%g, %g] x [%g, %g]", lon, lat,
                        grid_.lon0_deg, grid_.lon_max_deg(), grid_.lat0_deg, grid_.lat_max_deg()));
  }
  if (!(t >= t_start() - 1e-6 && t <= t_end() + 1e-6)) {
    return absl::OutOfRangeError(absl::StrFormat("time %s is outside the value function's %s .. %s",
                                                 FormatRfc3339(t), FormatRfc3339(t_start()),
                                                 FormatRfc3339(t_end())));
  }
  return absl::OkStatus();
}

bool ValueFunction::IsObstacleAt(double lon, double lat) const {
  const double x = std::clamp(grid_.FracLon(lon), 0.0, grid_.nlon - 1.0);
  const double y = std::clamp(grid_.FracLat(lat), 0.0, grid_.nlat - 1.0);
  const int i0 = std::min(static_cast<int>(x), grid_.nlon - 2);
  const int j0 = std::min(static_cast<int>(y), grid_.nlat - 2);
  const double fx = x - i0, fy = y - j0;
  // Only corners that carry interpolation weight count: a point on a cell edge or node belongs to
  // the nodes it interpolates from.
  for (int q = 0; q < 4; ++q) {
    const int di = q & 1, dj = q >> 1;
    const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy);
    if (w > 0 && !IsObstacleNode(i0 + di, j0 + dj)) return false;
  }
  return true;
}

namespace {
struct Corners {
  int i0, j0;
  double w[4];  // weights for (i0,j0), (i0+1,j0), (i0,j0+1), (i0+1,j0+1), zero on obstacles
};

Corners MakeCorners(const LonLatGrid& g, std::span<const uint8_t> obstacle, double lon,
                    double lat) {
  const double x = std::clamp(g.FracLon(lon), 0.0, g.nlon - 1.0);
  const double y = std::clamp(g.FracLat(lat), 0.0, g.nlat - 1.0);
  Corners c;
  c.i0 = std::min(static_cast<int>(x), g.nlon - 2);
  c.j0 = std::min(static_cast<int>(y), g.nlat - 2);
  const double fx = x - c.i0, fy = y - c.j0;
  c.w[0] = (1 - fx) * (1 - fy);
  c.w[1] = fx * (1 - fy);
  c.w[2] = (1 - fx) * fy;
  c.w[3] = fx * fy;
  double sum = 0;
  for (int q = 0; q < 4; ++q) {
    if (obstacle[g.index(c.i0 + (q & 1), c.j0 + (q >> 1))]) c.w[q] = 0;
    sum += c.w[q];
  }
  if (sum > 0) {
    for (double& w : c.w) w /= sum;
  }
  return c;
}

void TimeWeights(const std::vector<double>& times, double t, int* k0, double* w) {
  const int n = static_cast<int>(times.size());
  if (n == 1 || t <= times.front()) {
    *k0 = 0;
    *w = 0;
    return;
  }
  if (t >= times.back()) {
    *k0 = n - 2;
    *w = 1;
    return;
  }
  const int k1 = static_cast<int>(std::upper_bound(times.begin(), times.end(), t) - times.begin());
  *k0 = k1 - 1;
  *w = (t - times[*k0]) / (times[k1] - times[*k0]);
}
}  // namespace

double ValueFunction::ValueAt(double lon, double lat, double t) const {
  if (IsObstacleAt(lon, lat)) return kInf;
  const Corners c = MakeCorners(grid_, obstacle_, lon, lat);
  int k0;
  double wt;
  TimeWeights(times_, t, &k0, &wt);
  const int k1 = std::min(k0 + 1, num_slices() - 1);
  double v = 0;
  for (int q = 0; q < 4; ++q) {
    if (c.w[q] == 0) continue;
    const size_t idx = grid_.index(c.i0 + (q & 1), c.j0 + (q >> 1));
    v += c.w[q] * ((1 - wt) * slice(k0)[idx] + wt * slice(k1)[idx]);
  }
  return v;
}

MetricGradient ValueFunction::NodeGradient(int k, int i, int j) const {
  const float* s = slice(k);
  const size_t c = grid_.index(i, j);
  auto ok = [&](int ii, int jj) {
    return ii >= 0 && ii < grid_.nlon && jj >= 0 && jj < grid_.nlat &&
           !obstacle_[grid_.index(ii, jj)];
  };
  const double phi = s[c];
  const bool hw = ok(i - 1, j), he = ok(i + 1, j), hs = ok(i, j - 1), hn = ok(i, j + 1);
  const double dx =
      UpwindConsistent(hw, hw ? phi - s[c - 1] : 0, he, he ? s[c + 1] - phi : 0, meta_.objective);
  const double dy = UpwindConsistent(hs, hs ? phi - s[c - grid_.nlon] : 0, hn,
                                     hn ? s[c + grid_.nlon] - phi : 0, meta_.objective);
  MetricGradient g;
  g.east_per_m = dx / (grid_.dlon_deg * grid_.east_m_per_deg(j));
  g.north_per_m = dy / (grid_.dlat_deg * LonLatGrid::north_m_per_deg());
  return g;
}

MetricGradient ValueFunction::GradientAt(double lon, double lat, double t) const {
  MetricGradient out;
  if (IsObstacleAt(lon, lat)) return out;
  const Corners c = MakeCorners(grid_, obstacle_, lon, lat);
  int k0;
  double wt;
  TimeWeights(times_, t, &k0, &wt);
  const int k1 = std::min(k0 + 1, num_slices() - 1);
  for (int q = 0; q < 4; ++q) {
    if (c.w[q] == 0) continue;
    const int i = c.i0 + (q & 1), j = c.j0 + (q >> 1);
    const MetricGradient a = NodeGradient(k0, i, j);
    const MetricGradient b = NodeGradient(k1, i, j);
    out.east_per_m += c.w[q] * ((1 - wt) * a.east_per_m + wt * b.east_per_m);
    out.north_per_m += c.w[q] * ((1 - wt) * a.north_per_m + wt * b.north_per_m);
  }
  return out;
}

}  // namespace hh
