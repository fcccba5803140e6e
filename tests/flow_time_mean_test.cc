// TimeMeanFlow (server/planning/flow/time_mean.h) against closed forms: a current linear in time
// averages to its value at the window's midpoint; a daily tide averages out over whole days;
// land, a steady field and bad windows.
#include <gtest/gtest.h>

#include <cmath>

#include "server/planning/flow/analytic.h"
#include "server/planning/flow/time_mean.h"

namespace hh {
namespace {

constexpr double kT0 = 1704067200;
constexpr double kDay = 86400;

TEST(TimeMean, LinearInTimeAveragesToTheMidpoint) {
  const LonLatGrid g = *LonLatGrid::Create(0, 0, 0.5, 0.5, 4, 3);
  const std::vector<double> times = EvenTimes(kT0, 10 * kDay, 3 * 3600);
  std::vector<float> u, v;
  for (double t : times) {
    u.insert(u.end(), g.size(), static_cast<float>(0.2 + 0.05 * (t - kT0) / kDay));
    v.insert(v.end(), g.size(), static_cast<float>(-0.1 * (t - kT0) / kDay));
  }
  u[g.index(1, 1)] = NAN;  // land at one node
  auto f = FlowField::Create(g, times, u, v);
  ASSERT_TRUE(f.ok());
  auto m = TimeMeanFlow(*f, 3 * kDay);
  ASSERT_TRUE(m.ok()) << m.status();
  // Windows [0, 3), [3, 6), [6, 9), [9, 10] days; stamps t0, 4.5, 7.5 days, t1.
  ASSERT_EQ(m->num_times(), 4);
  EXPECT_DOUBLE_EQ(m->times_unix_s()[0], kT0);
  EXPECT_DOUBLE_EQ(m->times_unix_s()[1], kT0 + 4.5 * kDay);
  EXPECT_DOUBLE_EQ(m->times_unix_s()[2], kT0 + 7.5 * kDay);
  EXPECT_DOUBLE_EQ(m->times_unix_s()[3], kT0 + 10 * kDay);
  const double mid[4] = {1.5, 4.5, 7.5, 9.5};
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(m->u_slice(k)[g.index(2, 2)], 0.2 + 0.05 * mid[k], 1e-6) << k;
    EXPECT_NEAR(m->v_slice(k)[g.index(0, 0)], -0.1 * mid[k], 1e-6) << k;
  }
  EXPECT_TRUE(m->IsLandNode(1, 1));
  EXPECT_FALSE(m->IsLandNode(0, 1));
  EXPECT_TRUE(m->CoversTime(kT0) && m->CoversTime(kT0 + 10 * kDay));
}

TEST(TimeMean, TideAveragesOutAndShortTailsJoin) {
  const LonLatGrid g = *LonLatGrid::Create(0, 0, 1, 1, 2, 2);
  auto f = SampleFlow(UniformOscillatingFlow(0.3, 0.0, 0.5, 0.2, kDay, kT0), g,
                      EvenTimes(kT0, 4.15 * kDay, 3600));
  ASSERT_TRUE(f.ok());
  // 2-day windows: [0, 2), [2, 4.15] (the 0.15-day tail, under a tenth of a window, joins).
  auto m = TimeMeanFlow(*f, 2 * kDay);
  ASSERT_TRUE(m.ok());
  ASSERT_EQ(m->num_times(), 2);
  EXPECT_NEAR(m->u_slice(0)[0], 0.3, 1e-6);
  EXPECT_NEAR(m->v_slice(0)[0], 0.0, 1e-6);
  // The second window holds 2.15 days: the extra 0.15 day of tide does not cancel.
  const double extra = 0.5 * (1 - std::cos(2 * M_PI * 0.15)) / (2 * M_PI) / 2.15;
  EXPECT_NEAR(m->u_slice(1)[0], 0.3 + extra, 2e-4);
  // One window over everything: steady, stamped at both ends.
  auto one = TimeMeanFlow(*f, 30 * kDay);
  ASSERT_TRUE(one.ok());
  ASSERT_EQ(one->num_times(), 2);
  EXPECT_EQ(one->u_slice(0)[0], one->u_slice(1)[0]);
}

TEST(TimeMean, SteadyAndBadWindow) {
  const LonLatGrid g = *LonLatGrid::Create(0, 0, 1, 1, 2, 2);
  auto f = SampleFlow(UniformFlow(0.1, 0.2), g, {kT0});
  ASSERT_TRUE(f.ok());
  auto m = TimeMeanFlow(*f, kDay);
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE(m->steady());
  EXPECT_FALSE(TimeMeanFlow(*f, 0).ok());
  EXPECT_FALSE(TimeMeanFlow(*f, NAN).ok());
}

}  // namespace
}  // namespace hh
