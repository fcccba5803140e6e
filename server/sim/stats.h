// Small statistics shared by the simulation layer's reports: the Wilson score interval of a
// proportion and the type-7 sample quantile. Pure functions, thread-safe.
//
// Contract:
// - WilsonInterval(successes, n, z): c = (p + z^2/2n) / (1 + z^2/n),
//   h = z sqrt(p(1-p)/n + z^2/4n^2) / (1 + z^2/n), [c - h, c + h] with p = successes / n, clamped
//   to [0, 1]. Not empty at p = 0 or 1 (the normal interval is). Both ends NaN when n = 0;
//   InvalidArgument when n < 0, successes < 0 or successes > n, or z <= 0.
// - Quantile(values, q): Hyndman-Fan type 7 (numpy's default), Q(q) = r_k + f (r_{k+1} - r_k)
//   over the sorted values with k = floor((n-1) q), f = (n-1) q - k; q is clamped to [0, 1];
//   NaN when empty. +inf values are allowed: the quantile is +inf from the first of them on,
//   never NaN.
#ifndef HITCHHIKE_SERVER_SIM_STATS_H_
#define HITCHHIKE_SERVER_SIM_STATS_H_

#include <vector>

#include "absl/status/statusor.h"

namespace hh::sim {

struct Interval {
  double lo = 0.0, hi = 0.0;
};

inline constexpr double kZ95 = 1.959964;

absl::StatusOr<Interval> WilsonInterval(int successes, int n, double z = kZ95);

double Quantile(std::vector<double> values, double q);

}  // namespace hh::sim

#endif  // HITCHHIKE_SERVER_SIM_STATS_H_
