// Forecast-error ensembles (sim/ensemble.h): the perturbation has the asked RMSE over water, is
// zero on land, deterministic in (seed, member), differs between members and is divergence-free
// on the sphere.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "server/planning/flow/analytic.h"
#include "server/sim/ensemble.h"
#include "tests/test_util.h"

namespace hh::sim {
namespace {

using test::kT0;

// A 0.05 deg field over 90..87 W, 24..26 N for 48 h (3-hourly): a uniform 0.2 m/s eastward
// current with a land block in the middle.
FlowField Base(double u = 0.2) {
  auto grid = LonLatGrid::FromBounds(-90, -87, 24, 26, 61, 41);
  EXPECT_TRUE(grid.ok());
  auto flow = SampleFlow(UniformFlow(u, 0), *grid, EvenTimes(kT0, 48 * 3600.0, 3 * 3600.0));
  EXPECT_TRUE(flow.ok());
  const size_t n = grid->size();
  std::vector<float> uu, vv;
  for (int k = 0; k < flow->num_times(); ++k) {
    for (size_t q = 0; q < n; ++q) {
      const int i = static_cast<int>(q % grid->nlon), j = static_cast<int>(q / grid->nlon);
      const bool land = i >= 25 && i < 35 && j >= 15 && j < 25;
      uu.push_back(land ? std::numeric_limits<float>::quiet_NaN() : flow->u_slice(k)[q]);
      vv.push_back(land ? std::numeric_limits<float>::quiet_NaN() : flow->v_slice(k)[q]);
    }
  }
  auto f = FlowField::Create(*grid, flow->times_unix_s(), std::move(uu), std::move(vv), "base");
  EXPECT_TRUE(f.ok()) << f.status();
  return *std::move(f);
}

TEST(EnsembleTest, RmseOverWaterIsTheRequestedOne) {
  const FlowField base = Base();
  for (double rmse : {0.05, 0.1, 0.3}) {
    for (int member : {1, 2, 7}) {
      auto p = PerturbFlow(base, rmse, 42, member);
      ASSERT_TRUE(p.ok()) << p.status();
      EXPECT_NEAR(FlowRmseMps(base, *p), rmse, 0.01 * rmse) << "member " << member;
    }
  }
}

TEST(EnsembleTest, ZeroOnLandAndTheLandMaskIsKept) {
  const FlowField base = Base();
  auto p = PerturbFlow(base, 0.1, 1, 1);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->land_mask(), base.land_mask());
  EXPECT_GT(base.land_fraction(), 0.0);
  for (int k = 0; k < p->num_times(); ++k) {
    for (size_t q = 0; q < base.grid().size(); ++q) {
      if (!base.land_mask()[q]) continue;
      EXPECT_EQ(p->u_slice(k)[q], base.u_slice(k)[q]);
      EXPECT_EQ(p->v_slice(k)[q], base.v_slice(k)[q]);
    }
  }
}

TEST(EnsembleTest, MemberZeroIsTheBase) {
  const FlowField base = Base();
  auto p = PerturbFlow(base, 0.3, 5, 0);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(FlowRmseMps(base, *p), 0.0);
}

TEST(EnsembleTest, DeterministicInSeedAndMemberAndDifferentOtherwise) {
  const FlowField base = Base();
  auto a = PerturbFlow(base, 0.1, 7, 1);
  auto b = PerturbFlow(base, 0.1, 7, 1);
  auto c = PerturbFlow(base, 0.1, 7, 2);
  auto d = PerturbFlow(base, 0.1, 8, 1);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok() && d.ok());
  EXPECT_EQ(FlowRmseMps(*a, *b), 0.0);
  // Independent perturbations of RMSE e differ by about sqrt(2) e.
  EXPECT_GT(FlowRmseMps(*a, *c), 0.05);
  EXPECT_GT(FlowRmseMps(*a, *d), 0.05);
}

TEST(EnsembleTest, ChangesOverTime) {
  const FlowField base = Base();
  auto p = PerturbFlow(base, 0.1, 3, 1);
  ASSERT_TRUE(p.ok());
  const size_t n = base.grid().size();
  double diff2 = 0;
  for (size_t q = 0; q < n; ++q) {
    const double du = (p->u_slice(0)[q] - base.u_slice(0)[q]) -
                      (p->u_slice(p->num_times() - 1)[q] - base.u_slice(p->num_times() - 1)[q]);
    diff2 += du * du;
  }
  EXPECT_GT(std::sqrt(diff2 / n), 0.005);
}

TEST(EnsembleTest, DivergenceFreeOnTheSphere) {
  const FlowField base = Base(0.0);
  auto p = PerturbFlow(base, 0.2, 11, 3);
  ASSERT_TRUE(p.ok());
  const LonLatGrid& g = base.grid();
  const double dl = g.dlon_deg * kDegToRad, dp = g.dlat_deg * kDegToRad;
  double div2 = 0, term2 = 0;
  int count = 0;
  for (int k = 0; k < p->num_times(); k += 4) {
    const float* u = p->u_slice(k);
    const float* v = p->v_slice(k);
    for (int j = 1; j + 1 < g.nlat; ++j) {
      for (int i = 1; i + 1 < g.nlon; ++i) {
        bool near_land = false;
        for (int dj = -1; dj <= 1; ++dj) {
          for (int di = -1; di <= 1; ++di) near_land |= p->IsLandNode(i + di, j + dj);
        }
        if (near_land) continue;
        const double cj = std::cos(g.lat_deg(j) * kDegToRad);
        const double cn = std::cos(g.lat_deg(j + 1) * kDegToRad);
        const double cs = std::cos(g.lat_deg(j - 1) * kDegToRad);
        const double dudl = (u[g.index(i + 1, j)] - u[g.index(i - 1, j)]) / (2 * dl);
        const double dvcdp = (v[g.index(i, j + 1)] * cn - v[g.index(i, j - 1)] * cs) / (2 * dp);
        const double div = (dudl + dvcdp) / (kEarthRadiusM * cj);
        const double scale = std::fabs(dudl) / (kEarthRadiusM * cj);
        div2 += div * div;
        term2 += scale * scale;
        ++count;
      }
    }
  }
  ASSERT_GT(count, 1000);
  // Centred differences of a field with >= 50 km wavelengths on a ~5 km grid: the truncation
  // error is ~1 %; a divergent field would give a ratio of order 1.
  EXPECT_LT(std::sqrt(div2 / term2), 0.03) << "rms div " << std::sqrt(div2 / count);
}

TEST(EnsembleTest, RejectsBadArguments) {
  const FlowField base = Base();
  EXPECT_FALSE(PerturbFlow(base, -1, 1, 1).ok());
  EXPECT_FALSE(PerturbFlow(base, 0.1, 1, -1).ok());
}

}  // namespace
}  // namespace hh::sim
