// The synthetic setting of the evaluation tests (eval_missions_test.cc, eval_navigation_test.cc):
// a 3 x 3 deg jet-and-eddy ocean at 0.05 deg with a land block in its north-west corner (seed
// 3, 8 days), its truth (built once per test binary), and mission generation options on it
// (u_max 0.1 m/s, leads 20-60 h, the path draw, WENO3 without nested TTR caps).
#ifndef HITCHHIKE_TESTS_EVAL_TEST_UTIL_H_
#define HITCHHIKE_TESTS_EVAL_TEST_UTIL_H_

#include <gtest/gtest.h>

#include <memory>

#include "server/planning/flow/flow_field.h"
#include "server/sim/eval/missions.h"
#include "server/sim/synth/synthetic_ocean.h"

namespace hh::eval_test {

inline constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z

inline SyntheticOceanOptions SmallOcean() {
  SyntheticOceanOptions o;
  o.lon0_deg = -88;
  o.lat0_deg = 23;
  o.lon1_deg = -85;
  o.lat1_deg = 26;
  // 0.05 deg: at 0.1 deg the solver's TTR on this jet-and-eddy field is off by up to 2x (the
  // closed loop still arrives); see docs/results.md.
  o.resolution_deg = 0.05;
  o.days = 8;
  o.seed = 3;
  // A land block in the north-west corner, so starts must keep their distance from it.
  auto g = SyntheticOceanGrid(o);
  EXPECT_TRUE(g.ok());
  o.land_mask.assign(g->size(), 0);
  for (int j = 0; j < g->nlat; ++j)
    for (int i = 0; i < g->nlon; ++i)
      if (g->lon_deg(i) < -87.3 && g->lat_deg(j) > 25.2) o.land_mask[g->index(i, j)] = 1;
  return o;
}

inline std::shared_ptr<const FlowField> Truth() {
  static auto* truth = [] {
    auto f = SynthesizeTruth(SmallOcean());
    EXPECT_TRUE(f.ok()) << f.status();
    return new std::shared_ptr<const FlowField>(std::make_shared<const FlowField>(*std::move(f)));
  }();
  return *truth;
}

inline eval::MissionGenOptions Gen() {
  eval::MissionGenOptions g;
  g.lon0_deg = -87.8;
  g.lat0_deg = 23.2;
  g.lon1_deg = -85.2;
  g.lat1_deg = 25.8;
  g.window_start_unix_s = kT0;
  g.window_end_unix_s = kT0 + 36 * 3600;
  g.seed = 7;
  g.min_land_distance_km = 30;
  g.u_max_mps = 0.1;
  g.lead_min_s = 20 * 3600;
  g.lead_max_s = 60 * 3600;
  g.t_max_s = 100 * 3600;
  g.solver.scheme = SpatialScheme::kWeno3;
  g.solver.output_interval_s = 1800;
  // The controllers' solves: generation and resumption do not hinge on the nested TTR caps.
  g.solver.nested_ttr_caps = false;
  // The path draw: the checks below walk the recorded path, and the consistency figures are the
  // path draw's. The forward draw has its own test.
  g.draw = eval::MissionDraw::kConstantControl;
  return g;
}

}  // namespace hh::eval_test

#endif  // HITCHHIKE_TESTS_EVAL_TEST_UTIL_H_
