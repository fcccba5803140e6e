// sim/error_calibration.h: forecasts whose error grows linearly with lead give, against each
// other's first day, an RMSE per lead bin equal to the growth times the issue gap; steady or
// lone forecasts give no calibration; the lead-scaled error model is the Fourier model scaled.
#include <gtest/gtest.h>

#include <cmath>

#include "server/planning/flow/flow_field.h"
#include "server/sim/error_calibration.h"
#include "server/sim/stranding.h"
#include "tests/test_util.h"

namespace hh::sim {
namespace {

using test::kT0;
constexpr double kDay = 86400;
constexpr double kGrowthMps = 0.1;  // error per day of lead

// Forecast k, issued kT0 + k days, covering 5 days at 6-hourly steps: u = 0.5 + 0.1 * lead in
// days, v = 0, on a small grid with one land node.
CalibrationForecast Forecast(int k, bool steady = false) {
  const double issue = kT0 + k * kDay;
  CalibrationForecast f;
  f.id = "F" + std::to_string(k);
  f.issue_unix_s = issue;
  f.valid_start_unix_s = issue;
  f.valid_end_unix_s = steady ? issue : issue + 5 * kDay;
  f.load = [issue, steady]() -> absl::StatusOr<FlowField> {
    auto grid = LonLatGrid::Create(0, 0, 0.5, 0.5, 6, 5);
    std::vector<double> times;
    for (double t = issue; t <= issue + (steady ? 0 : 5 * kDay) + 1; t += 6 * 3600) {
      times.push_back(t);
    }
    std::vector<float> u, v;
    for (double t : times) {
      for (size_t q = 0; q < grid->size(); ++q) {
        u.push_back(q == 7 ? NAN : static_cast<float>(0.5 + kGrowthMps * (t - issue) / kDay));
        v.push_back(q == 7 ? NAN : 0.0f);
      }
    }
    return FlowField::Create(*grid, times, std::move(u), std::move(v));
  };
  return f;
}

TEST(ErrorCalibration, TheRmsePerLeadBinIsTheGrowthTimesTheIssueGap) {
  std::vector<CalibrationForecast> fs;
  for (int k = 3; k >= 0; --k) fs.push_back(Forecast(k));  // any order
  auto c = CalibrateForecastError("cf", fs);
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_TRUE(c->has_value());
  // A pair k days apart differs by 0.1 k m/s at every time, at A's leads [k, k + 1) days.
  EXPECT_EQ((*c)->pairs, 6);
  ASSERT_EQ((*c)->lead_h, (std::vector<double>{36, 60, 84}));
  EXPECT_NEAR((*c)->rmse_mps[0], 1 * kGrowthMps, 1e-6);
  EXPECT_NEAR((*c)->rmse_mps[1], 2 * kGrowthMps, 1e-6);
  EXPECT_NEAR((*c)->rmse_mps[2], 3 * kGrowthMps, 1e-6);
  // Linear between bin centres, held outside.
  EXPECT_NEAR((*c)->RmseAt(48 * 3600), 1.5 * kGrowthMps, 1e-6);
  EXPECT_NEAR((*c)->RmseAt(0), kGrowthMps, 1e-6);
  EXPECT_NEAR((*c)->RmseAt(200 * 3600), 3 * kGrowthMps, 1e-6);
  // RMS over 36..60 h of a linear 0.1..0.2: sqrt of the mean square of 25 hourly samples.
  double sum = 0;
  for (int h = 0; h <= 24; ++h) sum += std::pow(kGrowthMps * (1 + h / 24.0), 2);
  EXPECT_NEAR((*c)->RmsOver(36 * 3600, 24 * 3600), std::sqrt(sum / 25), 1e-6);
  EXPECT_NE((*c)->Describe().find("6 forecast pairs of cf"), std::string::npos) << (*c)->Describe();
}

TEST(ErrorCalibration, LoneSteadyOrDisjointForecastsGiveNone) {
  auto lone = CalibrateForecastError("cf", {Forecast(0)});
  ASSERT_TRUE(lone.ok());
  EXPECT_FALSE(lone->has_value());
  auto steady = CalibrateForecastError("cf", {Forecast(0, true), Forecast(1, true)});
  ASSERT_TRUE(steady.ok());
  EXPECT_FALSE(steady->has_value());
  auto disjoint = CalibrateForecastError("cf", {Forecast(0), Forecast(9)});  // 9 days later
  ASSERT_TRUE(disjoint.ok());
  EXPECT_FALSE(disjoint->has_value());
  CalibrationForecast broken = Forecast(1);
  broken.load = []() -> absl::StatusOr<FlowField> { return absl::DataLossError("bad blob"); };
  EXPECT_EQ(CalibrateForecastError("cf", {Forecast(0), broken}).status().code(),
            absl::StatusCode::kDataLoss);
}

TEST(ErrorCalibration, TheLeadScaledModelIsTheFourierModelScaled) {
  const ErrorModel fourier = FourierErrorModel(0.3, 11, -60, 30, kT0, 4);
  const ErrorModel scaled =
      LeadScaledErrorModel([](double) { return 0.3; }, kT0 - kDay, 11, -60, 30, kT0, 4);
  const ErrorModel growing = LeadScaledErrorModel([](double lead_s) { return 0.1 * lead_s / kDay; },
                                                  kT0 - kDay, 11, -60, 30, kT0, 4);
  for (int k = 1; k <= 4; ++k) {
    const Velocity a = fourier(k, -59.7, 30.2, kT0 + 7200);
    const Velocity b = scaled(k, -59.7, 30.2, kT0 + 7200);
    EXPECT_NEAR(a.u_mps, b.u_mps, 1e-12);
    EXPECT_NEAR(a.v_mps, b.v_mps, 1e-12);
    ASSERT_GT(std::hypot(a.u_mps, a.v_mps), 0);
    // At a lead of 3 days the growing model (0.1 m/s per day) is the constant 0.3 one.
    const Velocity c = growing(k, -59.7, 30.2, kT0 + 2 * kDay);
    const Velocity d = scaled(k, -59.7, 30.2, kT0 + 2 * kDay);
    EXPECT_NEAR(c.u_mps, d.u_mps, 1e-12);
  }
  EXPECT_EQ(scaled(0, -59.7, 30.2, kT0).u_mps, 0);  // member 0 is the forecast itself
}

}  // namespace
}  // namespace hh::sim
