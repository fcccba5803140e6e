// Spatial and temporal discretisation choices for the HJ solver, and the one-sided derivative
// reconstructions (first-order upwind, ENO2, WENO3, WENO5).
//
// Contract: a reconstruction takes six first differences around node i,
//   v[0..5] = D_{i-3}, D_{i-2}, D_{i-1}, D_i, D_{i+1}, D_{i+2},   D_k = phi_{k+1} - phi_k,
// (so v[2] is the backward and v[3] the forward difference, both per cell, not per metre) and
// returns the left-biased (dm) and right-biased (dp) derivative approximations in the same units.
// Lower-order schemes ignore the outer entries. Formulas follow Osher & Fedkiw (2003), ch. 3.
// WENO5 drops to the WENO3 pair at a node where none of its substencils is smooth
// (OneSidedRobust, Weno5Rough).
#ifndef HITCHHIKE_SERVER_PLANNING_HJ_SCHEMES_H_
#define HITCHHIKE_SERVER_PLANNING_HJ_SCHEMES_H_

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace hh {

enum class SpatialScheme { kFirstOrder, kEno2, kWeno3, kWeno5 };
enum class TimeScheme { kRk1, kRk2, kRk3 };

absl::StatusOr<SpatialScheme> ParseSpatialScheme(std::string_view name);  // first|eno2|weno3|weno5
std::string SchemeName(SpatialScheme s);
absl::StatusOr<TimeScheme> ParseTimeScheme(std::string_view name);  // rk1|rk2|rk3
std::string SchemeName(TimeScheme s);
// Number of nodes the stencil reaches on each side of the centre.
int StencilHalfWidth(SpatialScheme s);

namespace schemes {

// Jiang-Shu smoothness indicators of the three WENO5 substencils of (v1..v5), and the largest
// squared difference (the scale of eps).
struct Weno5Smoothness {
  double s1, s2, s3, vmax;
};

inline Weno5Smoothness Weno5Indicators(double v1, double v2, double v3, double v4, double v5) {
  const double a = v1 - 2 * v2 + v3, b = v1 - 4 * v2 + 3 * v3;
  const double c = v2 - 2 * v3 + v4, d = v2 - v4;
  const double e = v3 - 2 * v4 + v5, f = 3 * v3 - 4 * v4 + v5;
  return {13.0 / 12.0 * a * a + 0.25 * b * b, 13.0 / 12.0 * c * c + 0.25 * d * d,
          13.0 / 12.0 * e * e + 0.25 * f * f,
          std::max(std::max(std::max(v1 * v1, v2 * v2), std::max(v3 * v3, v4 * v4)), v5 * v5)};
}

// True when even the smoothest substencil is rough on the scale of the differences themselves:
// min_k beta_k > theta * max v^2. Then every substencil crosses a jump or a kink (a channel a few
// cells wide between unreachable regions, typical of narrow jets) and WENO5 has no smooth
// candidate left; its weights then extrapolate across the jump and the solution undershoots. At a
// smooth extremum of the gradient the ratio is at most 0.16 (a parabola: beta = h^4 J''^2 against
// vmax = 6.25 h^4 J''^2), and a jump in every substencil makes it >= 1, so theta = 0.5 separates
// the two without touching smooth solutions (docs/numerics.md).
inline constexpr double kWeno5RoughTheta = 0.5;
inline bool Weno5Rough(const Weno5Smoothness& b) {
  return std::min(b.s1, std::min(b.s2, b.s3)) > kWeno5RoughTheta * b.vmax;
}
// The same test on the six differences of a node, for either side.
inline bool Weno5Rough(const double* v) {
  return Weno5Rough(Weno5Indicators(v[0], v[1], v[2], v[3], v[4])) ||
         Weno5Rough(Weno5Indicators(v[5], v[4], v[3], v[2], v[1]));
}

inline double Weno5Side(double v1, double v2, double v3, double v4, double v5,
                        const Weno5Smoothness& b) {
  const double p1 = v1 / 3.0 - 7.0 / 6.0 * v2 + 11.0 / 6.0 * v3;
  const double p2 = -v2 / 6.0 + 5.0 / 6.0 * v3 + v4 / 3.0;
  const double p3 = v3 / 3.0 + 5.0 / 6.0 * v4 - v5 / 6.0;
  const double eps = 1e-6 * b.vmax + 1e-30;
  // Weights a_k = d_k / (s_k + eps)^2, normalised; multiplied through by the product of the
  // squared denominators so that one division remains.
  const double q1 = (b.s1 + eps) * (b.s1 + eps), q2 = (b.s2 + eps) * (b.s2 + eps);
  const double q3 = (b.s3 + eps) * (b.s3 + eps);
  const double a1 = 0.1 * q2 * q3, a2 = 0.6 * q1 * q3, a3 = 0.3 * q1 * q2;
  return (a1 * p1 + a2 * p2 + a3 * p3) / (a1 + a2 + a3);
}

// Third-order WENO for HJ (Osher & Fedkiw eq. 3.28 family): central part minus a weighted
// second-difference correction. `outer` is the difference on the biased side.
inline double Weno3Side(double outer, double back, double fwd, double eps_scale) {
  const double s_outer = back - outer;  // second difference on the biased side
  const double s_mid = fwd - back;      // centred second difference
  const double eps = 1e-6 * eps_scale + 1e-99;
  // w = 1 / (1 + 2 r^2) with r = (eps + s_outer^2) / (eps + s_mid^2), without the inner division.
  const double num = eps + s_outer * s_outer, den = eps + s_mid * s_mid;
  const double w = den * den / (den * den + 2.0 * num * num);
  return 0.5 * (back + fwd) - 0.5 * w * (s_mid - s_outer);
}

// Nodes each reconstruction reads on each side of the centre.
template <SpatialScheme S>
inline constexpr int kHalfWidth = S == SpatialScheme::kFirstOrder ? 1
                                  : S == SpatialScheme::kWeno5    ? 3
                                                                  : 2;

template <SpatialScheme S>
inline void OneSided(const double* v, double* dm, double* dp) {
  if constexpr (S == SpatialScheme::kFirstOrder) {
    *dm = v[2];
    *dp = v[3];
  } else if constexpr (S == SpatialScheme::kEno2) {
    const double sl = v[2] - v[1], sc = v[3] - v[2], sr = v[4] - v[3];
    *dm = v[2] + 0.5 * (std::abs(sl) <= std::abs(sc) ? sl : sc);
    *dp = v[3] - 0.5 * (std::abs(sr) <= std::abs(sc) ? sr : sc);
  } else if constexpr (S == SpatialScheme::kWeno3) {
    const double scale =
        std::max(std::max(v[1] * v[1], v[2] * v[2]), std::max(v[3] * v[3], v[4] * v[4]));
    *dm = Weno3Side(v[1], v[2], v[3], scale);
    // Mirror for the right-biased side: swap roles of backward and forward differences.
    *dp = Weno3Side(v[4], v[3], v[2], scale);
  } else {
    const Weno5Smoothness bm = Weno5Indicators(v[0], v[1], v[2], v[3], v[4]);
    const Weno5Smoothness bp = Weno5Indicators(v[5], v[4], v[3], v[2], v[1]);
    *dm = Weno5Side(v[0], v[1], v[2], v[3], v[4], bm);
    *dp = Weno5Side(v[5], v[4], v[3], v[2], v[1], bp);
  }
}

// WENO5's OneSided that also says whether the node is rough (Weno5Rough), from the same
// indicators.
inline bool Weno5OneSidedFlagged(const double* v, double* dm, double* dp) {
  const Weno5Smoothness bm = Weno5Indicators(v[0], v[1], v[2], v[3], v[4]);
  const Weno5Smoothness bp = Weno5Indicators(v[5], v[4], v[3], v[2], v[1]);
  *dm = Weno5Side(v[0], v[1], v[2], v[3], v[4], bm);
  *dp = Weno5Side(v[5], v[4], v[3], v[2], v[1], bp);
  // Bitwise on ints, not `||`: a short-circuit stops GCC from vectorising the solver's row loop
  // (3x slower), and clang's -Wbitwise-instead-of-logical objects to `|` on bools.
  return (static_cast<int>(Weno5Rough(bm)) | static_cast<int>(Weno5Rough(bp))) != 0;
}

// OneSided, except that WENO5 uses the WENO3 pair where Weno5Rough(v): no smooth substencil on
// one side, so the third-order pair, whose candidates are narrower, keeps the scheme
// non-oscillatory (both sides alike, so dm and dp stay paired). The solver's vectorised row loop
// uses plain OneSided and redoes the rough nodes with this.
template <SpatialScheme S>
inline void OneSidedRobust(const double* v, double* dm, double* dp) {
  if constexpr (S == SpatialScheme::kWeno5) {
    // One set of indicators for both the test and the reconstruction.
    if (Weno5OneSidedFlagged(v, dm, dp)) OneSided<SpatialScheme::kWeno3>(v, dm, dp);
  } else {
    OneSided<S>(v, dm, dp);
  }
}

// The solver's reconstruction (OneSidedRobust) for a scheme chosen at run time.
void OneSidedDynamic(SpatialScheme s, const double* v, double* dm, double* dp);

}  // namespace schemes
}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_HJ_SCHEMES_H_
