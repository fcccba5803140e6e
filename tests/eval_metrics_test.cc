#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "gtest/gtest.h"
#include "server/sim/eval/metrics.h"

namespace hh::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

MissionResult Success(double travel_time_s, double rmse_mps = 0.0) {
  return MissionResult{.outcome = Outcome::kSuccess,
                       .travel_time_s = travel_time_s,
                       .min_distance_m = 0.0,
                       .min_distance_deg = 0.0,
                       .forecast_rmse_mps = rmse_mps};
}

MissionResult Failure(Outcome outcome, double min_distance_m = 0.0, double min_distance_deg = 0.0,
                      double rmse_mps = 0.0) {
  return MissionResult{.outcome = outcome,
                       .travel_time_s = kNaN,
                       .min_distance_m = min_distance_m,
                       .min_distance_deg = min_distance_deg,
                       .forecast_rmse_mps = rmse_mps};
}

// ---------------------------------------------------------------------------------------------
// Summarize

TEST(SummarizeTest, RatesRhoAndDistancesByHand) {
  // Six missions (controller | hindsight):
  //   m0  success 120 s | success 100 s   -> rho = 1.2
  //   m1  success 300 s | success 200 s   -> rho = 1.5
  //   m2  success 110 s | success 100 s   -> rho = 1.1
  //   m3  timeout (NaN) | success  90 s   -> excluded (controller failed), 1500 m / 0.0135 deg
  //   m4  success  50 s | stranded        -> excluded (hindsight failed)
  //   m5  stranded(NaN) | success  80 s   -> excluded, 3000 m / 0.027 deg
  const std::vector<MissionResult> ctrl = {Success(120), Success(300),
                                           Success(110), Failure(Outcome::kTimeout, 1500, 0.0135),
                                           Success(50),  Failure(Outcome::kStranded, 3000, 0.027)};
  const std::vector<MissionResult> hindsight = {
      Success(100), Success(200), Success(100), Success(90), Failure(Outcome::kStranded),
      Success(80)};
  absl::StatusOr<ControllerSummary> s = Summarize(ctrl, hindsight);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->missions, 6);
  EXPECT_EQ(s->successes, 4);
  EXPECT_EQ(s->timeouts, 1);
  EXPECT_EQ(s->strandings, 1);
  EXPECT_EQ(s->out_of_domain, 0);
  EXPECT_DOUBLE_EQ(s->success_rate, 4.0 / 6.0);  // 0.6667
  EXPECT_DOUBLE_EQ(s->timeout_rate, 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(s->stranding_rate, 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(s->out_of_domain_rate, 0.0);
  // rho = {1.1, 1.2, 1.5}: mean = 3.8 / 3 = 1.266667; median = middle = 1.2;
  // p90: position (3 - 1) * 0.9 = 1.8 -> 1.2 + 0.8 * (1.5 - 1.2) = 1.44.
  EXPECT_EQ(s->rho_count, 3);
  EXPECT_NEAR(s->rho_mean, 1.266667, 1e-6);
  EXPECT_NEAR(s->rho_median, 1.2, 1e-12);
  EXPECT_NEAR(s->rho_p90, 1.44, 1e-12);
  // Over all six missions: (1500 + 3000) / 6 = 750 m; (0.0135 + 0.027) / 6 = 0.00675 deg.
  EXPECT_NEAR(s->mean_min_distance_m, 750.0, 1e-9);
  EXPECT_NEAR(s->mean_min_distance_deg, 0.00675, 1e-12);
}

TEST(SummarizeTest, OptimalControllerHasRhoOne) {
  const std::vector<MissionResult> r = {Success(100), Success(250), Failure(Outcome::kOutOfDomain)};
  absl::StatusOr<ControllerSummary> s = Summarize(r, r);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->rho_count, 2);
  EXPECT_DOUBLE_EQ(s->rho_mean, 1.0);
  EXPECT_DOUBLE_EQ(s->rho_median, 1.0);
  EXPECT_DOUBLE_EQ(s->rho_p90, 1.0);
  EXPECT_DOUBLE_EQ(s->out_of_domain_rate, 1.0 / 3.0);
}

TEST(SummarizeTest, NaNTravelTimesOfFailuresAreIgnored) {
  // Only failures carry NaN; nothing becomes NaN and no rho pair is formed.
  const std::vector<MissionResult> ctrl = {Failure(Outcome::kTimeout, 10, 0.1),
                                           Failure(Outcome::kStranded, 30, 0.3)};
  const std::vector<MissionResult> hindsight = {Success(100), Failure(Outcome::kTimeout)};
  absl::StatusOr<ControllerSummary> s = Summarize(ctrl, hindsight);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->successes, 0);
  EXPECT_DOUBLE_EQ(s->success_rate, 0.0);
  EXPECT_EQ(s->rho_count, 0);
  EXPECT_TRUE(std::isnan(s->rho_mean));
  EXPECT_TRUE(std::isnan(s->rho_median));
  EXPECT_TRUE(std::isnan(s->rho_p90));
  EXPECT_NEAR(s->mean_min_distance_m, 20.0, 1e-12);   // (10 + 30) / 2
  EXPECT_NEAR(s->mean_min_distance_deg, 0.2, 1e-12);  // (0.1 + 0.3) / 2
}

TEST(SummarizeTest, EmptyGivesNaNRates) {
  absl::StatusOr<ControllerSummary> s = Summarize({}, {});
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->missions, 0);
  EXPECT_TRUE(std::isnan(s->success_rate));
  EXPECT_TRUE(std::isnan(s->mean_min_distance_m));
  EXPECT_EQ(s->rho_count, 0);
}

TEST(SummarizeTest, RejectsSizeMismatch) {
  absl::StatusOr<ControllerSummary> s = Summarize({Success(1), Success(2)}, {Success(1)});
  EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(SummarizeTest, RejectsInvalidResults) {
  // A success must have a finite, positive travel time (controller or hindsight).
  EXPECT_EQ(Summarize({Success(kNaN)}, {Success(1)}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Summarize({Success(1)}, {Success(0)}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(
      Summarize({Success(std::numeric_limits<double>::infinity())}, {Success(1)}).status().code(),
      absl::StatusCode::kInvalidArgument);
  // Distances must be >= 0 and not NaN.
  EXPECT_EQ(Summarize({Failure(Outcome::kTimeout, -1)}, {Success(1)}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Summarize({Failure(Outcome::kTimeout, 0, kNaN)}, {Success(1)}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(QuantileTest, Type7ByHand) {
  // Sorted {1, 2, 3, 4}: q = 0.25 -> position 3 * 0.25 = 0.75 -> 1 + 0.75 * (2 - 1) = 1.75;
  // q = 0.5 -> position 1.5 -> 2.5; the ends are the min and max.
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Quantile({7}, 0.9), 7.0);
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
  // Infinitely late followers (the oracles' never-arrived): +inf at and beyond them, never NaN.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Quantile({1, 2, inf, inf}, 0.9), inf);
  EXPECT_EQ(Quantile({1, 2, inf, inf}, 0.5), inf);  // between 2 and inf
  EXPECT_DOUBLE_EQ(Quantile({1, 2, 3, inf}, 0.5), 2.5);
}

// ---------------------------------------------------------------------------------------------
// WilsonInterval (textbook values, z = 1.96, z^2 = 3.8416)

TEST(Wilson, HalfOfTen) {
  // denom = 1 + 0.38416 = 1.38416, centre = (0.5 + 0.19208) / 1.38416 = 0.5,
  // half = 1.96 sqrt(0.025 + 0.009604) / 1.38416 = 0.26340: [0.2366, 0.7634].
  const Interval w = *WilsonInterval(5, 10, 1.96);
  EXPECT_NEAR(w.lo, 0.2366, 1e-4);
  EXPECT_NEAR(w.hi, 0.7634, 1e-4);
}

TEST(Wilson, NoneAndAllAreNotEmpty) {
  // 0 of 10: centre = half = 0.19208 / 1.38416 = 0.13877, so [0, 0.2775]; 10 of 10 mirrors it.
  const Interval none = *WilsonInterval(0, 10, 1.96), all = *WilsonInterval(10, 10, 1.96);
  EXPECT_NEAR(none.lo, 0.0, 1e-12);
  EXPECT_NEAR(none.hi, 0.2775, 1e-4);
  EXPECT_NEAR(all.lo, 1 - 0.2775, 1e-4);
  EXPECT_NEAR(all.hi, 1.0, 1e-12);
}

TEST(Wilson, EightySixOfHundredAndTheSummaryCarriesIt) {
  // denom = 1.038416, centre = (0.86 + 0.019208) / 1.038416 = 0.84669,
  // half = 1.96 sqrt(0.001204 + 0.00009604) / 1.038416 = 0.068055: [0.7786, 0.9147].
  const Interval w = *WilsonInterval(86, 100, 1.96);
  EXPECT_NEAR(w.lo, 0.7786, 1e-4);
  EXPECT_NEAR(w.hi, 0.9147, 1e-4);
  std::vector<MissionResult> ctrl, hind;
  for (int i = 0; i < 100; ++i) {
    ctrl.push_back(i < 86 ? Success(3600) : Failure(Outcome::kTimeout, 5000));
    hind.push_back(Success(3600));
  }
  const ControllerSummary s = *Summarize(ctrl, hind);
  EXPECT_NEAR(s.success_ci95_lo, 0.7786, 1e-4);  // at the default z = 1.959964
  EXPECT_NEAR(s.success_ci95_hi, 0.9147, 1e-4);
}

TEST(Wilson, RejectsBadCountsAndIsNaNForNone) {
  EXPECT_FALSE(WilsonInterval(11, 10).ok());
  EXPECT_FALSE(WilsonInterval(-1, 10).ok());
  EXPECT_FALSE(WilsonInterval(1, 10, 0).ok());
  EXPECT_TRUE(std::isnan(WilsonInterval(0, 0)->lo));
}

// ---------------------------------------------------------------------------------------------
// OneSidedProportionZTest

TEST(ZTest, NinetyNineVersusEightyFive) {
  // p_a = 0.99, p_b = 0.85, pooled p = 184 / 200 = 0.92.
  // se = sqrt(0.92 * 0.08 * (1/100 + 1/100)) = sqrt(0.001472) = 0.038367.
  // z = 0.14 / 0.038367 = 3.6490.
  // 1 - Phi(3.649): tables give 1 - Phi(3.6) = 1.59e-4, 1 - Phi(3.7) = 1.08e-4; the asymptotic
  // series phi(z)/z (1 - 1/z^2 + 3/z^4 - 15/z^6) with phi(3.649) = 5.13e-4 gives 1.32e-4.
  // So p ~= 1.3e-4.
  absl::StatusOr<ZTest> t = OneSidedProportionZTest(99, 100, 85, 100);
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_NEAR(t->z, 3.6490, 5e-4);
  EXPECT_NEAR(t->p_value, 1.3e-4, 0.05e-4);
}

TEST(ZTest, SixtyVersusFifty) {
  // pooled p = 110 / 200 = 0.55; se = sqrt(0.55 * 0.45 * 0.02) = sqrt(0.00495) = 0.070356;
  // z = 0.10 / 0.070356 = 1.4213. Table: Phi(1.42) = 0.92220, Phi(1.43) = 0.92364, so
  // Phi(1.4213) = 0.92220 + 0.13 * 0.00144 = 0.92239 and p = 0.0776.
  absl::StatusOr<ZTest> t = OneSidedProportionZTest(60, 100, 50, 100);
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_NEAR(t->z, 1.4213, 5e-4);
  EXPECT_NEAR(t->p_value, 0.0776, 5e-4);
}

TEST(ZTest, WrongDirectionGivesLargePValue) {
  // Same numbers swapped: z = -3.6490, p = 1 - 1.3e-4 = 0.99987.
  absl::StatusOr<ZTest> t = OneSidedProportionZTest(85, 100, 99, 100);
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_NEAR(t->z, -3.6490, 5e-4);
  EXPECT_NEAR(t->p_value, 0.99987, 0.5e-5);
}

TEST(ZTest, EqualRatesGiveHalf) {
  // 30/60 = 10/20 = 0.5: z = 0, p = 1 - Phi(0) = 0.5.
  absl::StatusOr<ZTest> t = OneSidedProportionZTest(30, 60, 10, 20);
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_DOUBLE_EQ(t->z, 0.0);
  EXPECT_DOUBLE_EQ(t->p_value, 0.5);
}

TEST(ZTest, PooledZeroOrOneGivesHalf) {
  // se = 0 here; documented as z = 0, p = 0.5.
  for (auto [sa, na, sb, nb] : {std::array{100, 100, 20, 20}, std::array{0, 10, 0, 30}}) {
    absl::StatusOr<ZTest> t = OneSidedProportionZTest(sa, na, sb, nb);
    ASSERT_TRUE(t.ok()) << t.status();
    EXPECT_DOUBLE_EQ(t->z, 0.0);
    EXPECT_DOUBLE_EQ(t->p_value, 0.5);
  }
}

TEST(ZTest, RejectsInvalidCounts) {
  EXPECT_EQ(OneSidedProportionZTest(0, 0, 5, 10).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(OneSidedProportionZTest(5, 10, 0, 0).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(OneSidedProportionZTest(11, 10, 5, 10).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(OneSidedProportionZTest(5, 10, -1, 10).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(OneSidedProportionZTest(1, -3, 1, 10).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// ---------------------------------------------------------------------------------------------
// BinByForecastRmse

TEST(BinByForecastRmseTest, FourMissionsThreeBinsByHand) {
  // RMSE 0.00 S, 0.05 S, 0.15 F, 0.30 S; range [0, 0.3], 3 bins of width 0.1:
  //   bin 0 [0.0, 0.1): 0.00, 0.05 -> count 2, rate 1, centre 0.05
  //   bin 1 [0.1, 0.2): 0.15       -> count 1, rate 0, centre 0.15
  //   bin 2 [0.2, 0.3]: 0.30 (max) -> count 1, rate 1, centre 0.25
  // Weighted fit, weights 2, 1, 1 (W = 4):
  //   xbar = (2 * 0.05 + 0.15 + 0.25) / 4 = 0.125, ybar = (2 + 0 + 1) / 4 = 0.75
  //   dx = -0.075, 0.025, 0.125; dy = 0.25, -0.75, 0.25
  //   Sxx = 2 * 0.005625 + 0.000625 + 0.015625 = 0.0275
  //   Sxy = 2 * (-0.01875) - 0.01875 + 0.03125 = -0.025
  //   Syy = 2 * 0.0625 + 0.5625 + 0.0625 = 0.75
  //   slope = -0.025 / 0.0275 = -10/11 = -0.909091 per m/s
  //   intercept = 0.75 + (10/11) * 0.125 = 19/22 = 0.863636
  //   r2 = Sxy^2 / (Sxx Syy) = 0.000625 / 0.020625 = 1/33 = 0.030303
  // (An unweighted fit through the centres would give slope 0: the weights matter.)
  const std::vector<MissionResult> r = {Success(1, 0.00), Success(1, 0.05),
                                        Failure(Outcome::kTimeout, 5, 0.1, 0.15), Success(1, 0.30)};
  absl::StatusOr<RmseBinning> b = BinByForecastRmse(r, 3);
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(b->bins.size(), 3u);
  const double lo[] = {0.0, 0.1, 0.2};
  const double hi[] = {0.1, 0.2, 0.3};
  const double centre[] = {0.05, 0.15, 0.25};
  const int count[] = {2, 1, 1};
  const double rate[] = {1.0, 0.0, 1.0};
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE(k);
    EXPECT_NEAR(b->bins[k].lo_mps, lo[k], 1e-12);
    EXPECT_NEAR(b->bins[k].hi_mps, hi[k], 1e-12);
    EXPECT_NEAR(b->bins[k].centre_mps, centre[k], 1e-12);
    EXPECT_EQ(b->bins[k].count, count[k]);
    EXPECT_DOUBLE_EQ(b->bins[k].success_rate, rate[k]);
  }
  EXPECT_DOUBLE_EQ(b->bins[2].hi_mps, 0.30);  // Exactly the max.
  ASSERT_TRUE(b->fit.valid);
  EXPECT_NEAR(b->fit.slope_per_mps, -0.909091, 1e-6);
  EXPECT_NEAR(b->fit.intercept, 0.863636, 1e-6);
  EXPECT_NEAR(b->fit.r2, 0.030303, 1e-6);
}

TEST(BinByForecastRmseTest, EmptyBinsAreSkippedInTheFit) {
  // RMSE 0.0 S, 0.0 S, 0.4 F, 0.4 S over 4 bins of 0.1: bins 1 and 2 are empty (rate NaN).
  // Two points (0.05, 1) and (0.35, 0.5), weight 2 each: the line passes through both,
  // slope = (0.5 - 1) / 0.3 = -1.666667, intercept = 1 + 1.666667 * 0.05 = 1.083333, r2 = 1.
  const std::vector<MissionResult> r = {Success(1, 0.0), Success(1, 0.0),
                                        Failure(Outcome::kStranded, 0, 0, 0.4), Success(1, 0.4)};
  absl::StatusOr<RmseBinning> b = BinByForecastRmse(r, 4);
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(b->bins.size(), 4u);
  EXPECT_EQ(b->bins[0].count, 2);
  EXPECT_EQ(b->bins[1].count, 0);
  EXPECT_EQ(b->bins[2].count, 0);
  EXPECT_EQ(b->bins[3].count, 2);
  EXPECT_TRUE(std::isnan(b->bins[1].success_rate));
  EXPECT_TRUE(std::isnan(b->bins[2].success_rate));
  EXPECT_DOUBLE_EQ(b->bins[3].success_rate, 0.5);
  ASSERT_TRUE(b->fit.valid);
  EXPECT_NEAR(b->fit.slope_per_mps, -1.666667, 1e-6);
  EXPECT_NEAR(b->fit.intercept, 1.083333, 1e-6);
  EXPECT_NEAR(b->fit.r2, 1.0, 1e-12);
}

TEST(BinByForecastRmseTest, FlatRatesGiveZeroSlopeAndR2One) {
  // All successes: rates 1 in both non-empty bins, Syy = 0 -> slope 0, intercept 1, r2 = 1.
  absl::StatusOr<RmseBinning> b = BinByForecastRmse({Success(1, 0.1), Success(1, 0.3)}, 2);
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_TRUE(b->fit.valid);
  EXPECT_DOUBLE_EQ(b->fit.slope_per_mps, 0.0);
  EXPECT_DOUBLE_EQ(b->fit.intercept, 1.0);
  EXPECT_DOUBLE_EQ(b->fit.r2, 1.0);
}

TEST(BinByForecastRmseTest, DefaultTwentyBins) {
  // Range [0, 2] in 20 bins of 0.1: 0.55 lands in bin 5 ([0.5, 0.6)), 2.0 in the last.
  absl::StatusOr<RmseBinning> b =
      BinByForecastRmse({Success(1, 0.0), Success(1, 0.55), Failure(Outcome::kTimeout, 1, 0, 2.0)});
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(b->bins.size(), 20u);
  EXPECT_EQ(b->bins[0].count, 1);
  EXPECT_EQ(b->bins[5].count, 1);
  EXPECT_EQ(b->bins[19].count, 1);
  EXPECT_NEAR(b->bins[5].centre_mps, 0.55, 1e-12);
}

TEST(BinByForecastRmseTest, OneNonEmptyBinMakesTheFitInvalid) {
  // All RMSEs equal: zero width, everything in bin 0.
  absl::StatusOr<RmseBinning> b =
      BinByForecastRmse({Success(1, 0.2), Failure(Outcome::kTimeout, 1, 0, 0.2)}, 5);
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(b->bins.size(), 5u);
  EXPECT_EQ(b->bins[0].count, 2);
  EXPECT_DOUBLE_EQ(b->bins[0].success_rate, 0.5);
  EXPECT_DOUBLE_EQ(b->bins[0].lo_mps, 0.2);
  EXPECT_DOUBLE_EQ(b->bins[0].hi_mps, 0.2);
  EXPECT_FALSE(b->fit.valid);
  EXPECT_TRUE(std::isnan(b->fit.slope_per_mps));
  // A single bin cannot carry a line either.
  absl::StatusOr<RmseBinning> one = BinByForecastRmse({Success(1, 0.1), Success(1, 0.9)}, 1);
  ASSERT_TRUE(one.ok()) << one.status();
  EXPECT_EQ(one->bins[0].count, 2);
  EXPECT_NEAR(one->bins[0].centre_mps, 0.5, 1e-12);
  EXPECT_FALSE(one->fit.valid);
}

TEST(BinByForecastRmseTest, RejectsBadInput) {
  const std::vector<MissionResult> r = {Success(1, 0.1), Success(1, 0.2)};
  EXPECT_EQ(BinByForecastRmse(r, 0).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(BinByForecastRmse(r, -3).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(BinByForecastRmse({}, 20).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(BinByForecastRmse({Success(1, kNaN)}, 20).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(BinByForecastRmse({Success(1, -0.1)}, 20).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace hh::eval
