// Tests for the forecast-error statistics (server/sim/synth/forecast_error.h) on hand-computed
// cases.
#include <cmath>
#include <vector>

#include "gtest/gtest.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/sim/synth/forecast_error.h"
#include "server/sim/synth/random.h"

namespace hh {
namespace {

constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z

struct Samples {
  std::vector<double> u, v;
};

Samples RandomSamples(uint64_t seed, int n) {
  synth::Rng rng(seed);
  Samples s;
  for (int k = 0; k < n; ++k) {
    s.u.push_back(rng.Normal());
    s.v.push_back(0.5 * rng.Normal() + 0.3 * s.u.back());
  }
  return s;
}

TEST(VectorCorrelationTest, IdenticalIsTwo) {
  const Samples a = RandomSamples(1, 200);
  EXPECT_NEAR(VectorCorrelation(a.u, a.v, a.u, a.v), 2.0, 1e-9);
}

TEST(VectorCorrelationTest, RotationAndScaleInvariant) {
  const Samples a = RandomSamples(2, 200);
  Samples b;
  for (size_t k = 0; k < a.u.size(); ++k) {  // rotate by 90 degrees and scale by 3
    b.u.push_back(-3 * a.v[k] + 1.0);
    b.v.push_back(3 * a.u[k] - 2.0);
  }
  EXPECT_NEAR(VectorCorrelation(a.u, a.v, b.u, b.v), 2.0, 1e-9);
}

TEST(VectorCorrelationTest, IndependentIsNearZero) {
  const Samples a = RandomSamples(3, 5000), b = RandomSamples(4, 5000);
  const double rho2 = VectorCorrelation(a.u, a.v, b.u, b.v);
  EXPECT_GE(rho2, 0.0);
  EXPECT_LT(rho2, 0.01);
}

TEST(VectorCorrelationTest, OneComponentCorrelatedIsOne) {
  // u2 = u1 and v2 independent of everything: rho^2 = 1 (one of two dimensions explained).
  const Samples a = RandomSamples(5, 20000);
  synth::Rng rng(7);
  std::vector<double> v1, v2;
  for (size_t k = 0; k < a.u.size(); ++k) {
    v1.push_back(rng.Normal());
    v2.push_back(rng.Normal());
  }
  EXPECT_NEAR(VectorCorrelation(a.u, v1, a.u, v2), 1.0, 0.01);
}

TEST(VectorCorrelationTest, DegenerateIsNan) {
  const std::vector<double> c = {1, 1, 1, 1}, x = {1, 2, 3, 4};
  EXPECT_TRUE(std::isnan(VectorCorrelation(c, x, x, x)));
  EXPECT_TRUE(std::isnan(VectorCorrelation({1, 2}, {1, 2}, {1, 2}, {1, 2})));
}

// A 10 x 8 field with a smooth pattern plus `du` offset; nodes in `land` are NaN.
FlowField Field(const std::vector<double>& times, double du, double dv, int land_node = -1,
                double rotate = 0) {
  const LonLatGrid g = *LonLatGrid::Create(-10, 40, 0.1, 0.1, 10, 8);
  std::vector<float> u, v;
  for (double t : times) {
    for (int j = 0; j < g.nlat; ++j) {
      for (int i = 0; i < g.nlon; ++i) {
        const double a = std::sin(0.7 * i + 0.3 * j + t / 86400.0);
        const double b = std::cos(0.4 * i - 0.9 * j);
        const double uu = a * std::cos(rotate) - b * std::sin(rotate);
        const double vv = a * std::sin(rotate) + b * std::cos(rotate);
        const bool is_land = static_cast<int>(g.index(i, j)) == land_node;
        u.push_back(is_land ? NAN : static_cast<float>(uu + du));
        v.push_back(is_land ? NAN : static_cast<float>(vv + dv));
      }
    }
  }
  return *FlowField::Create(g, times, u, v);
}

TEST(ForecastErrorTest, IdenticalFields) {
  const FlowField f = Field({kT0, kT0 + 3600}, 0, 0);
  const std::vector<LeadStats> s = *ForecastErrorByLead(f, f);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].lead_h, 0);
  EXPECT_EQ(s[1].lead_h, 1);
  for (const LeadStats& x : s) {
    EXPECT_NEAR(x.rmse_mps, 0, 1e-7);
    EXPECT_NEAR(x.vector_correlation, 2, 1e-6);
    EXPECT_EQ(x.samples, 80);
  }
}

TEST(ForecastErrorTest, ConstantOffset) {
  const FlowField truth = Field({kT0}, 0, 0), fc = Field({kT0}, 0.1, 0);
  const std::vector<LeadStats> s = *ForecastErrorByLead(truth, fc);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NEAR(s[0].rmse_mps, 0.1, 1e-6);
  EXPECT_NEAR(s[0].vector_correlation, 2, 1e-6);  // an offset is not a decorrelation
}

TEST(ForecastErrorTest, RotatedForecastKeepsCorrelation) {
  const FlowField truth = Field({kT0}, 0, 0), fc = Field({kT0}, 0, 0, -1, kPi / 2);
  const std::vector<LeadStats> s = *ForecastErrorByLead(truth, fc);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NEAR(s[0].vector_correlation, 2, 1e-5);
  EXPECT_GT(s[0].rmse_mps, 0.5);
}

TEST(ForecastErrorTest, LandInEitherIsSkippedAndTruthIsInterpolated) {
  const FlowField truth = Field({kT0, kT0 + 7200}, 0, 0, 5);
  // Forecast at kT0 + 3600 equals the truth's time interpolation; one other land node.
  const FlowField t_mid = Field({kT0, kT0 + 7200}, 0, 0, 6);
  std::vector<float> u(t_mid.grid().size()), v(t_mid.grid().size());
  for (size_t q = 0; q < u.size(); ++q) {
    u[q] = 0.5f * (t_mid.u_slice(0)[q] + t_mid.u_slice(1)[q]);
    v[q] = 0.5f * (t_mid.v_slice(0)[q] + t_mid.v_slice(1)[q]);
    if (t_mid.land_mask()[q]) u[q] = v[q] = NAN;
  }
  u.insert(u.end(), u.begin(), u.end());  // second slice: same values
  v.insert(v.end(), v.begin(), v.end());
  const FlowField fc = *FlowField::Create(t_mid.grid(), {kT0 + 3600, kT0 + 10800}, u, v);
  const std::vector<LeadStats> s = *ForecastErrorByLead(truth, fc, kT0);
  ASSERT_EQ(s.size(), 1u);  // kT0 + 10800 is beyond the truth
  EXPECT_EQ(s[0].lead_h, 1);
  EXPECT_EQ(s[0].samples, 78);
  EXPECT_NEAR(s[0].rmse_mps, 0, 1e-6);
}

TEST(ForecastErrorTest, NoOverlapFails) {
  const FlowField truth = Field({kT0, kT0 + 3600}, 0, 0),
                  fc = Field({kT0 + 86400, kT0 + 90000}, 0, 0);
  EXPECT_FALSE(ForecastErrorByLead(truth, fc).ok());
  // A single-slice truth (a daily mean) is steady: it covers every lead (flow_field.h).
  const absl::StatusOr<std::vector<LeadStats>> steady = ForecastErrorByLead(Field({kT0}, 0, 0), fc);
  ASSERT_TRUE(steady.ok()) << steady.status();
  EXPECT_EQ(steady->size(), 2u);
}

TEST(ForecastErrorTest, AverageByLeadCombinesMse) {
  const std::vector<std::vector<LeadStats>> in = {{{0, 0.1, 1.0, 10}, {3, 0.2, 0.5, 10}},
                                                  {{0, 0.3, 2.0, 30}}};
  const std::vector<LeadStats> out = AverageByLead(in);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].samples, 40);
  EXPECT_NEAR(out[0].rmse_mps, std::sqrt((0.01 * 10 + 0.09 * 30) / 40), 1e-12);
  EXPECT_NEAR(out[0].vector_correlation, 1.5, 1e-12);
  EXPECT_NEAR(out[1].rmse_mps, 0.2, 1e-12);
}

}  // namespace
}  // namespace hh
