// Helpers shared by the closed-loop simulator and controller tests.
#ifndef HITCHHIKE_TESTS_SIM_TEST_UTIL_H_
#define HITCHHIKE_TESTS_SIM_TEST_UTIL_H_

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "server/planning/flow/analytic.h"
#include "server/planning/flow/flow_field.h"
#include "server/sim/simulator.h"
#include "tests/test_util.h"

namespace hh::test {

// An analytic flow sampled on [lon0, lon1] x [lat0, lat1] every d_deg, hourly from kT0 for
// `hours`.
inline std::shared_ptr<const FlowField> Sampled(const AnalyticFlow& a, double lon0, double lon1,
                                                double lat0, double lat1, double d_deg,
                                                double hours) {
  auto g = LonLatGrid::FromBounds(lon0, lon1, lat0, lat1,
                                  static_cast<int>(std::lround((lon1 - lon0) / d_deg)) + 1,
                                  static_cast<int>(std::lround((lat1 - lat0) / d_deg)) + 1);
  EXPECT_TRUE(g.ok());
  auto f = SampleFlow(a, *g, EvenTimes(kT0, hours * 3600, 3600));
  EXPECT_TRUE(f.ok()) << f.status();
  return std::make_shared<const FlowField>(*std::move(f));
}

// The current-highway case: still water except an eastward 1 m/s highway between 0.2 and 0.4 N.
// The target (10 km) is 2 deg east of the start: straight at 0.5 m/s takes ~118 h > T_max = 100 h,
// riding the highway ~70 h, so naive-to-target times out where a planner succeeds. The planning
// grid makes cells of at most half the target radius: 10 km keeps it at the truth's 0.05 deg (a
// 5 km target refined it to 0.0225 deg, 9x the work).
inline std::shared_ptr<const FlowField> HighwayTruth() {
  return Sampled(HighwayFlow(0.2, 0.4, 1.0, 0), -0.5, 2.5, -0.5, 1.0, 0.05, 160);
}
inline sim::Mission HighwayMission() {
  sim::Mission m;
  m.start_lon_deg = 0;
  m.start_lat_deg = 0;
  m.start_unix_s = kT0;
  m.target = TargetDisk{2.0, 0, 10000};
  m.u_max_mps = 0.5;
  m.t_max_s = 100 * 3600;
  return m;
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_SIM_TEST_UTIL_H_
