// The one-sided reconstructions and the LLF dissipation bound, on their own.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "server/hj/hamiltonian.h"
#include "server/hj/schemes.h"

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
