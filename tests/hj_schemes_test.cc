// The one-sided reconstructions and the LLF dissipation bound, on their own.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "server/planning/hj/hamiltonian.h"
#include "server/planning/hj/schemes.h"

namespace hh {
namespace {

// Six first differences (per cell, h = 1 unit) of f around x, spacing h, scaled back to df/dx.
template <typename F>
void Derivs(SpatialScheme s, F f, double x, double h, double* dm, double* dp) {
  double v[6];
  for (int k = -3; k <= 2; ++k) v[k + 3] = f(x + (k + 1) * h) - f(x + k * h);
  schemes::OneSidedDynamic(s, v, dm, dp);
  *dm /= h;
  *dp /= h;
}

TEST(Schemes, ExactOnPolynomialsOfTheirOrder) {
  auto lin = [](double x) { return 3.0 * x - 1.0; };
  auto quad = [](double x) { return 0.7 * x * x - 2.0 * x + 5.0; };
  for (SpatialScheme s : {SpatialScheme::kFirstOrder, SpatialScheme::kEno2, SpatialScheme::kWeno3,
                          SpatialScheme::kWeno5}) {
    double dm, dp;
    Derivs(s, lin, 0.3, 0.1, &dm, &dp);
    EXPECT_NEAR(dm, 3.0, 1e-12) << SchemeName(s);
    EXPECT_NEAR(dp, 3.0, 1e-12) << SchemeName(s);
    if (s == SpatialScheme::kFirstOrder) continue;
    Derivs(s, quad, 0.3, 0.1, &dm, &dp);
    EXPECT_NEAR(dm, 1.4 * 0.3 - 2.0, 1e-9) << SchemeName(s);
    EXPECT_NEAR(dp, 1.4 * 0.3 - 2.0, 1e-9) << SchemeName(s);
  }
}

TEST(Schemes, ConvergenceOrderOnSmoothData) {
  auto f = [](double x) { return std::sin(x); };
  struct Case {
    SpatialScheme s;
    double min_order;
  };
  for (const Case& c : {Case{SpatialScheme::kFirstOrder, 0.9}, Case{SpatialScheme::kEno2, 1.9},
                        Case{SpatialScheme::kWeno3, 2.8}, Case{SpatialScheme::kWeno5, 4.5}}) {
    double e[2];
    for (int r = 0; r < 2; ++r) {
      const double h = 0.05 / (1 << r);
      double dm, dp;
      Derivs(c.s, f, 0.4, h, &dm, &dp);
      e[r] = std::max(std::abs(dm - std::cos(0.4)), std::abs(dp - std::cos(0.4)));
    }
    EXPECT_GE(std::log2(e[0] / e[1]), c.min_order) << SchemeName(c.s);
  }
}

// WENO5 (Jiang & Shu 1996; Osher & Fedkiw eq. 3.28-3.38) written out from the formulas, for the
// left-biased side of (v1..v5): candidates p_k, indicators beta_k, eps = 1e-6 max v^2 + 1e-30
// (docs/numerics.md), weights alpha_k = d_k / (eps + beta_k)^2 normalised.
double ReferenceWeno5(double v1, double v2, double v3, double v4, double v5) {
  const double p[3] = {v1 / 3 - 7 * v2 / 6 + 11 * v3 / 6, -v2 / 6 + 5 * v3 / 6 + v4 / 3,
                       v3 / 3 + 5 * v4 / 6 - v5 / 6};
  const double beta[3] = {
      13.0 / 12 * std::pow(v1 - 2 * v2 + v3, 2) + 0.25 * std::pow(v1 - 4 * v2 + 3 * v3, 2),
      13.0 / 12 * std::pow(v2 - 2 * v3 + v4, 2) + 0.25 * std::pow(v2 - v4, 2),
      13.0 / 12 * std::pow(v3 - 2 * v4 + v5, 2) + 0.25 * std::pow(3 * v3 - 4 * v4 + v5, 2)};
  double vmax = 0;
  for (double v : {v1, v2, v3, v4, v5}) vmax = std::max(vmax, v * v);
  const double eps = 1e-6 * vmax + 1e-30, d[3] = {0.1, 0.6, 0.3};
  double num = 0, den = 0;
  for (int k = 0; k < 3; ++k) {
    const double a = d[k] / ((eps + beta[k]) * (eps + beta[k]));
    num += a * p[k];
    den += a;
  }
  return num / den;
}

// The production reconstruction equals the formulas on random differences of every scale, also
// where eps and the indicators are of one size (tiny, mixed and near-critical data): a changed
// coefficient, weight or eps shows. Rough stencils (the WENO3 fallback) are excluded here.
TEST(Schemes, Weno5MatchesTheFormulasOnRandomData) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  int compared = 0;
  for (int n = 0; n < 20000; ++n) {
    const double scale = std::pow(10.0, -8 + 8 * (u(rng) + 1) / 2);
    double v[6];
    const int kind = n % 4;
    for (int k = 0; k < 6; ++k) {
      // 0: noise; 1: smooth (a slope with curvature); 2: near-critical (slope ~ 0); 3: one
      // outlier among small values.
      const double x = k - 2.5;
      v[k] = kind == 0   ? u(rng)
             : kind == 1 ? 1 + 0.1 * x * u(rng) + 0.01 * x * x * u(rng)
             : kind == 2 ? 0.05 * x + 0.001 * u(rng)
                         : (k == n % 6 ? 1.0 : 1e-3 * u(rng));
      v[k] *= scale;
    }
    if (schemes::Weno5Rough(v)) continue;
    double dm, dp;
    schemes::OneSidedDynamic(SpatialScheme::kWeno5, v, &dm, &dp);
    const double rm = ReferenceWeno5(v[0], v[1], v[2], v[3], v[4]);
    const double rp = ReferenceWeno5(v[5], v[4], v[3], v[2], v[1]);
    ASSERT_NEAR(dm, rm, 1e-10 * scale) << n;
    ASSERT_NEAR(dp, rp, 1e-10 * scale) << n;
    ++compared;
  }
  EXPECT_GT(compared, 10000);
}

// Where no substencil is smooth (a channel between two jumps) WENO5 gives the WENO3 pair, and
// where one is, it does not.
TEST(Schemes, Weno5FallsBackOnlyWhereEverySubstencilIsRough) {
  const double channel[6] = {0.0, -100.0, 0.1, 0.1, 100.0, 0.0};
  EXPECT_TRUE(schemes::Weno5Rough(channel));
  double dm, dp, m3, p3;
  schemes::OneSidedDynamic(SpatialScheme::kWeno5, channel, &dm, &dp);
  schemes::OneSidedDynamic(SpatialScheme::kWeno3, channel, &m3, &p3);
  EXPECT_EQ(dm, m3);
  EXPECT_EQ(dp, p3);
  EXPECT_LT(std::abs(dm), 1.0);  // between the data's small slopes, not pulled by the jumps
  const double one_jump[6] = {0.1, 0.1, 0.1, 0.1, 0.1, 100.0};
  EXPECT_FALSE(schemes::Weno5Rough(one_jump));
  double x[6];
  for (int k = 0; k < 6; ++k) x[k] = std::sin(0.3 * k);  // smooth, through an extremum
  EXPECT_FALSE(schemes::Weno5Rough(x));
}

TEST(Schemes, EnoAndWenoDoNotOscillateAcrossAKink) {
  // |x| sampled around x = 0.05 (kink between nodes): the left-biased derivative on the right
  // of the kink must stay within the range of the data's slopes [-1, 1].
  auto f = [](double x) { return std::abs(x); };
  for (SpatialScheme s : {SpatialScheme::kEno2, SpatialScheme::kWeno3, SpatialScheme::kWeno5}) {
    double dm, dp;
    Derivs(s, f, 0.105, 0.1, &dm, &dp);
    EXPECT_LE(std::abs(dm), 1.0 + 1e-12) << SchemeName(s);
    EXPECT_NEAR(dp, 1.0, 1e-12) << SchemeName(s);  // the right-biased stencil is smooth
  }
}

TEST(Dissipation, BoundsTheCharacteristicSpeedOverTheBox) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 2000; ++trial) {
    const double am = U(rng), ap = U(rng), bm = U(rng), bp = U(rng);
    const double va = 2 * U(rng), su = (trial % 2 ? 1.0 : -1.0) * 0.7;
    const double alpha = DissipationRate(am, ap, bm, bp, va, su);
    EXPECT_LE(alpha, std::abs(va) + std::abs(su) + 1e-12);
    // Dense sampling of the box never exceeds it.
    for (int q = 0; q < 49; ++q) {  // a 7 x 7 lattice over the box
      const double a = std::min(am, ap) + (std::abs(ap - am)) * (q % 7) / 6.0;
      const double b = std::min(bm, bp) + (std::abs(bp - bm)) * (q / 7) / 6.0;
      const double h = std::hypot(a, b);
      if (h == 0) continue;
      ASSERT_LE(std::abs(va + su * a / h), alpha + 1e-12)
          << am << " " << ap << " " << bm << " " << bp << " va " << va << " su " << su << " a " << a
          << " b " << b;
    }
  }
}

}  // namespace
}  // namespace hh
