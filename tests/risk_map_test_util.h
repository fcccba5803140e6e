// A small regional risk map for tests: 5 x 4 cells of 0.5 deg from (10 E, 20 N), three starts a
// day apart from t = 1000 s, horizons 1 and 3 days, 20 members; probabilities linear in cell,
// start and horizon (Linear), p50 = 1000 s + q (naming its cell and start), other fields 0.
#ifndef HITCHHIKE_TESTS_RISK_MAP_TEST_UTIL_H_
#define HITCHHIKE_TESTS_RISK_MAP_TEST_UTIL_H_

#include <vector>

#include "server/planning/risk/risk_map.h"

namespace hh::test {

// p(i, j, s, h) = 0.05 + 0.01 i + 0.02 j + 0.1 s + 0.05 h on a 0.5-degree grid from (10, 20).
inline double Linear(double i, double j, double s, double h) {
  return 0.05 + 0.01 * i + 0.02 * j + 0.1 * s + 0.05 * h;
}

inline RiskMap MakeMap() {
  RiskMap m;
  m.grid = *LonLatGrid::Create(10, 20, 0.5, 0.5, 5, 4);
  m.starts_unix_s = {1000, 1000 + 86400.0, 1000 + 2 * 86400.0};
  m.horizons_s = {86400, 3 * 86400.0};
  m.members = 20;
  const size_t n = m.grid.size();
  m.probability.resize(3 * 2 * n);
  for (int s = 0; s < 3; ++s) {
    for (int h = 0; h < 2; ++h) {
      for (int j = 0; j < 4; ++j) {
        for (int i = 0; i < 5; ++i) {
          m.probability[m.ProbabilityIndex(s, h, m.grid.index(i, j))] =
              static_cast<float>(Linear(i, j, s, h));
        }
      }
    }
  }
  for (std::vector<float>* f :
       {&m.time_to_strand_p10_s, &m.time_to_strand_p50_s, &m.time_to_strand_p90_s,
        &m.forecast_time_to_strand_s, &m.left_domain_fraction}) {
    f->assign(3 * n, 0);
  }
  // Each cell's p50 names its cell and start: 1000 * s + q.
  for (int s = 0; s < 3; ++s) {
    for (size_t q = 0; q < n; ++q) m.time_to_strand_p50_s[m.CellIndex(s, q)] = 1000.0f * s + q;
  }
  m.obstacle.assign(n, 0);
  return m;
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_RISK_MAP_TEST_UTIL_H_
