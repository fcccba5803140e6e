// Small statistics shared by the simulation layer's reports: the Wilson score interval of a
// proportion, the type-7 sample quantile and Welch's t-test (with the Student t CDF). Pure
// functions, thread-safe.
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
// - RegularizedIncompleteBeta(a, b, x) = I_x(a, b) for a, b > 0, x in [0, 1] (continued fraction,
//   modified Lentz, relative accuracy ~1e-14); NaN outside that domain.
// - StudentTCdf(t, df): P(T <= t) for Student's t with df > 0 degrees of freedom (real df),
//   1 - I_{df/(df+t^2)}(df/2, 1/2) / 2 for t >= 0 and its mirror below; NaN for df <= 0.
// - WelchTTest(a, b): Welch's unequal-variance t-test of mean(a) - mean(b),
//   t = (m_a - m_b) / sqrt(s_a^2/n_a + s_b^2/n_b) (s^2 the unbiased variances),
//   df = (s_a^2/n_a + s_b^2/n_b)^2 / ((s_a^2/n_a)^2/(n_a-1) + (s_b^2/n_b)^2/(n_b-1)),
//   p_two_sided = 2 (1 - StudentTCdf(|t|, df)) = I_{df/(df+t^2)}(df/2, 1/2). Both variances zero: t
//   = 0 and p = 1 when the means are equal, else t = +-inf and p = 0, with df = n_a + n_b - 2.
//   InvalidArgument for a sample of fewer than 2 values or a non-finite value.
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

double RegularizedIncompleteBeta(double a, double b, double x);
double StudentTCdf(double t, double df);

struct WelchTest {
  double mean_a = 0, mean_b = 0;
  double t = 0, df = 0;
  double p_two_sided = 1;
};
absl::StatusOr<WelchTest> WelchTTest(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace hh::sim

#endif  // HITCHHIKE_SERVER_SIM_STATS_H_
