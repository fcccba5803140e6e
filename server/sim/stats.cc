#include "server/sim/stats.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "absl/strings/str_format.h"

namespace hh::sim {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

absl::StatusOr<Interval> WilsonInterval(int successes, int n, double z) {
  if (n < 0 || successes < 0 || successes > n || !(z > 0)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("Wilson interval needs 0 <= successes <= n and z > 0, got %d of %d, z %g",
                        successes, n, z));
  }
  if (n == 0) return Interval{kNaN, kNaN};
  const double p = static_cast<double>(successes) / n, z2 = z * z;
  const double denom = 1 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / denom;
  return Interval{std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double pos = static_cast<double>(values.size() - 1) * std::clamp(q, 0.0, 1.0);
  const size_t k = static_cast<size_t>(std::floor(pos));
  if (k + 1 >= values.size()) return values.back();
  const double f = pos - static_cast<double>(k);
  // Equal neighbours (both +inf, for an infinitely late follower) would give inf - inf.
  if (f == 0 || values[k] == values[k + 1]) return values[k];
  return values[k] + f * (values[k + 1] - values[k]);
}

}  // namespace hh::sim
