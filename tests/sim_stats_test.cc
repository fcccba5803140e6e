// Welch's t-test and the Student t CDF (issue 16 §4: the fleet table's tests of means) against
// closed forms: the t CDF of 1 and 2 degrees of freedom, I_x(a, 1) = x^a, and Welch's t and
// df computed by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "server/sim/stats.h"

namespace hh::sim {
namespace {

TEST(Stats, StudentTCdfMatchesClosedForms) {
  for (double t : {-30.0, -3.0, -0.7, 0.0, 0.4, 1.0, 2.5, 12.0}) {
    EXPECT_NEAR(StudentTCdf(t, 1), 0.5 + std::atan(t) / M_PI, 1e-13) << t;             // Cauchy
    EXPECT_NEAR(StudentTCdf(t, 2), 0.5 + t / (2 * std::sqrt(2 + t * t)), 1e-13) << t;  // df 2
  }
  EXPECT_NEAR(StudentTCdf(2.0, 1e7), 0.5 * std::erfc(-2.0 / std::sqrt(2.0)), 1e-6);  // normal
  EXPECT_TRUE(std::isnan(StudentTCdf(1, 0)));
  for (double x : {0.1, 0.5, 0.93}) {
    EXPECT_NEAR(RegularizedIncompleteBeta(3.5, 1, x), std::pow(x, 3.5), 1e-13);
    EXPECT_NEAR(RegularizedIncompleteBeta(1, 2.5, x), 1 - std::pow(1 - x, 2.5), 1e-13);
  }
}

TEST(Stats, WelchMatchesAHandComputedCase) {
  // a: mean 3, s^2 2.5; b: mean 6, s^2 10. se^2 = 2.5/5 + 10/5 = 2.5, t = -3 / sqrt(2.5);
  // df = 2.5^2 / (0.5^2/4 + 2^2/4) = 6.25 / 1.0625.
  auto w = WelchTTest({1, 2, 3, 4, 5}, {2, 4, 6, 8, 10});
  ASSERT_TRUE(w.ok()) << w.status();
  EXPECT_DOUBLE_EQ(w->mean_a, 3);
  EXPECT_DOUBLE_EQ(w->mean_b, 6);
  EXPECT_NEAR(w->t, -3 / std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(w->df, 6.25 / 1.0625, 1e-12);
  EXPECT_NEAR(w->p_two_sided, 2 * StudentTCdf(w->t, w->df), 1e-12);
  EXPECT_GT(w->p_two_sided, 0.09);
  EXPECT_LT(w->p_two_sided, 0.12);
  // One constant sample: df = n_b - 1 = 2, and the df-2 closed form gives
  // p = 1 - |t| / sqrt(2 + t^2) with t = 3 / sqrt(1/3), t^2 = 27.
  auto c = WelchTTest({5, 5, 5}, {1, 2, 3});
  ASSERT_TRUE(c.ok());
  EXPECT_NEAR(c->t, std::sqrt(27.0), 1e-12);
  EXPECT_NEAR(c->df, 2, 1e-12);
  EXPECT_NEAR(c->p_two_sided, 1 - std::sqrt(27.0 / 29.0), 1e-12);
}

TEST(Stats, WelchDegenerateAndBadSamples) {
  auto same = WelchTTest({2, 2}, {2, 2, 2});
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->t, 0);
  EXPECT_EQ(same->p_two_sided, 1);
  auto apart = WelchTTest({1, 1}, {2, 2});
  EXPECT_EQ(apart->p_two_sided, 0);
  EXPECT_TRUE(std::isinf(apart->t) && apart->t < 0);
  EXPECT_EQ(WelchTTest({1}, {2, 3}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(WelchTTest({1, NAN}, {2, 3}).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace hh::sim
