#include "server/planning/hj/local_reach.h"

#include <algorithm>
#include <cmath>

namespace hh {

std::optional<double> UniformCurrentReachTime(double de, double dn, double r, double u, double ve,
                                              double vn) {
  // Reached when |d - v T| <= r + u T, i.e. f(T) = a T^2 + 2 b T - c >= 0 with
  // a = u^2 - |v|^2, b = d.v + r u, c = |d|^2 - r^2. f(0) = -c < 0 outside the disk; the first
  // root is c / (b + sqrt(b^2 + a c)) for every sign of a (the form that does not cancel).
  const double c = de * de + dn * dn - r * r;
  if (c <= 0) return 0.0;
  const double a = u * u - (ve * ve + vn * vn);
  const double b = de * ve + dn * vn + r * u;
  const double disc = b * b + a * c;
  if (disc < 0) return std::nullopt;
  const double den = b + std::sqrt(disc);
  if (!(den > 0)) return std::nullopt;
  return c / den;
}

double UniformCurrentGapM(double de, double dn, double r, double u, double ve, double vn,
                          double tau) {
  return std::max(0.0, std::hypot(de - ve * tau, dn - vn * tau) - u * tau - r);
}

}  // namespace hh
