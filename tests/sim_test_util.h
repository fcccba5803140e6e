// Helpers shared by the closed-loop simulator and controller tests.
#ifndef HITCHHIKE_TESTS_SIM_TEST_UTIL_H_
#define HITCHHIKE_TESTS_SIM_TEST_UTIL_H_

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "server/flow/analytic.h"
#include "server/flow/flow_field.h"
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

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_SIM_TEST_UTIL_H_
