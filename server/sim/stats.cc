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

namespace {

// The continued fraction of I_x(a, b) (modified Lentz), for x < (a + 1) / (a + b + 2).
double BetaContinuedFraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300, kEps = 1e-15;
  const double qab = a + b, qap = a + 1, qam = a - 1;
  double c = 1, d = 1 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= 500; ++m) {
    const int m2 = 2 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < kEps) break;
  }
  return h;
}

}  // namespace

double RegularizedIncompleteBeta(double a, double b, double x) {
  if (!(a > 0) || !(b > 0) || !(x >= 0) || !(x <= 1)) return kNaN;
  if (x == 0) return 0;
  if (x == 1) return 1;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                                a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1) / (a + b + 2)) return front * BetaContinuedFraction(a, b, x) / a;
  return 1 - front * BetaContinuedFraction(b, a, 1 - x) / b;
}

double StudentTCdf(double t, double df) {
  if (!(df > 0) || std::isnan(t)) return kNaN;
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  const double tail = 0.5 * RegularizedIncompleteBeta(df / 2, 0.5, df / (df + t * t));
  return t >= 0 ? 1 - tail : tail;
}

absl::StatusOr<WelchTest> WelchTTest(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() < 2 || b.size() < 2) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "Welch's t-test needs two samples of >= 2 values, got %d and %d", a.size(), b.size()));
  }
  auto moments = [](const std::vector<double>& x, double* mean, double* var) {
    double s = 0;
    for (double v : x) {
      if (!std::isfinite(v)) return false;
      s += v;
    }
    *mean = s / static_cast<double>(x.size());
    double ss = 0;
    for (double v : x) ss += (v - *mean) * (v - *mean);
    *var = ss / static_cast<double>(x.size() - 1);
    return true;
  };
  WelchTest w;
  double va, vb;
  if (!moments(a, &w.mean_a, &va) || !moments(b, &w.mean_b, &vb)) {
    return absl::InvalidArgumentError("Welch's t-test of a sample with a non-finite value");
  }
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  const double qa = va / na, qb = vb / nb, se2 = qa + qb;
  const double diff = w.mean_a - w.mean_b;
  if (!(se2 > 0)) {
    w.df = na + nb - 2;
    w.t = diff == 0 ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), diff);
    w.p_two_sided = diff == 0 ? 1.0 : 0.0;
    return w;
  }
  w.t = diff / std::sqrt(se2);
  w.df = se2 * se2 / (qa * qa / (na - 1) + qb * qb / (nb - 1));
  w.p_two_sided = RegularizedIncompleteBeta(w.df / 2, 0.5, w.df / (w.df + w.t * w.t));
  return w;
}

}  // namespace hh::sim
