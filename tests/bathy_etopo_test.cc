// Bathymetry on the real shared files: NOAA ETOPO5 regional cuts and the RTOFS WA-coast land
// mask (HH_SHARED_DATA_DIR, read in place).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/ingest/bathy/bathymetry.h"
#include "server/ingest/bathy/coarsen.h"
#include "server/ingest/bathy/distance.h"
#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/ingest/reader.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh {
namespace {

using ::testing::HasSubstr;

const std::string kWa = HH_SHARED_DATA_DIR "/bathymetry/etopo5_wa-coast.nc";
const std::string kRtofs =
    HH_SHARED_DATA_DIR "/hycom/rtofs_global_wa-coast_20241028-20241105_3h.nc";
// ETOPO05_X step in the files (not 1/12 deg): (237.918870108821 - 231.002139384117) / 83.
constexpr double kEtopoDlonDeg = 0.0833341051169252;

double Fraction(const std::vector<uint8_t>& m) {
  return static_cast<double>(std::count(m.begin(), m.end(), 1)) / m.size();
}

class EtopoWaTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<Bathymetry> b = ReadBathymetry(kWa);
    ASSERT_TRUE(b.ok()) << b.status();
    bathy_ = *std::move(b);
  }
  float At(int i, int j) const { return bathy_.elevation_m[bathy_.grid.index(i, j)]; }
  Bathymetry bathy_;
};

TEST_F(EtopoWaTest, DecodesNoaaValues) {
  ASSERT_EQ(bathy_.grid.nlon, 84);
  ASSERT_EQ(bathy_.grid.nlat, 73);
  // ROSE[ETOPO05_Y][ETOPO05_X] from `ncdump -v ROSE` (rows already south to north).
  EXPECT_FLOAT_EQ(At(0, 0), -2802);
  EXPECT_FLOAT_EQ(At(83, 0), 1226);
  EXPECT_FLOAT_EQ(At(0, 72), -152);
  EXPECT_FLOAT_EQ(At(83, 72), 1251);
  EXPECT_FLOAT_EQ(At(42, 36), -227);
  EXPECT_FLOAT_EQ(At(60, 40), -95);
  EXPECT_FLOAT_EQ(At(58, 24), -3);  // 47N, the last sea node west of the coast
  EXPECT_FLOAT_EQ(At(59, 24), 8);
  EXPECT_EQ(bathy_.source, "etopo5_wa-coast.nc:ROSE");
  EXPECT_THAT(bathy_.sign_convention_note, HasSubstr("positive up (variable name 'ROSE')"));
  // Whole-file counts: 2253 of 6132 nodes at or above 0 m, 3175 shallower than 150 m.
  const std::vector<uint8_t> land = ObstacleMask(bathy_.elevation_m, 0);
  const std::vector<uint8_t> shallow = ObstacleMask(bathy_.elevation_m, 150);
  EXPECT_EQ(std::count(land.begin(), land.end(), 1), 2253);
  EXPECT_EQ(std::count(shallow.begin(), shallow.end(), 1), 3175);
  for (size_t c = 0; c < land.size(); ++c) EXPECT_TRUE(!land[c] || shallow[c]) << c;
}

TEST_F(EtopoWaTest, LongitudeRangeAndSpacing) {
  // 231.002139384117..237.918870108821 E, read as -128.997860615883..-122.081129891179.
  EXPECT_NEAR(bathy_.grid.lon0_deg, 231.002139384117 - 360, 1e-9);
  EXPECT_NEAR(bathy_.grid.lon_max_deg(), 237.918870108821 - 360, 1e-9);
  EXPECT_NEAR(bathy_.grid.dlon_deg, kEtopoDlonDeg, 1e-12);
  EXPECT_GT(std::abs(bathy_.grid.dlon_deg - 1.0 / 12), 7e-7);  // not the nominal 5'
  EXPECT_NEAR(bathy_.grid.dlat_deg, 1.0 / 12, 1e-12);
  EXPECT_DOUBLE_EQ(bathy_.grid.lat0_deg, 45);
  EXPECT_NEAR(bathy_.grid.lat_max_deg(), 51, 1e-9);

  absl::StatusOr<Bathymetry> east =
      ReadBathymetry(HH_SHARED_DATA_DIR "/bathymetry/etopo5_north-atlantic-east.nc");
  ASSERT_TRUE(east.ok()) << east.status();
  EXPECT_DOUBLE_EQ(east->grid.lon0_deg, 0);  // already in [-180, 180)
  EXPECT_NEAR(east->grid.dlon_deg, kEtopoDlonDeg, 1e-12);
  absl::StatusOr<Bathymetry> west =
      ReadBathymetry(HH_SHARED_DATA_DIR "/bathymetry/etopo5_north-atlantic-west.nc");
  ASSERT_TRUE(west.ok()) << west.status();
  EXPECT_NEAR(west->grid.lon0_deg, 260.002407964807 - 360, 1e-9);
  EXPECT_NEAR(west->grid.lon_max_deg(), 359.92 - 360, 1e-6);
  EXPECT_EQ(west->grid.nlon, 1200);
}

TEST_F(EtopoWaTest, PlanningGridOnTheNodesReproducesThemIn0To360AndMinus180To180) {
  const LonLatGrid& g = bathy_.grid;
  for (double lon0 : {g.lon0_deg, g.lon0_deg + 360}) {
    const LonLatGrid p =
        *LonLatGrid::Create(lon0, g.lat0_deg, g.dlon_deg, g.dlat_deg, g.nlon, g.nlat);
    absl::StatusOr<std::vector<float>> c = CoarsenShallowest(bathy_, p);
    ASSERT_TRUE(c.ok()) << c.status();
    EXPECT_EQ(*c, bathy_.elevation_m) << "lon0 " << lon0;
  }
}

absl::StatusOr<std::vector<float>> CoarsenBy(const Bathymetry& b, int k, LonLatGrid* p) {
  const LonLatGrid& g = b.grid;
  *p = *LonLatGrid::Create(g.lon0_deg, g.lat0_deg, k * g.dlon_deg, k * g.dlat_deg,
                           (g.nlon - 1) / k + 1, (g.nlat - 1) / k + 1);
  return CoarsenShallowest(b, *p);
}

TEST_F(EtopoWaTest, CoarseNodeIsTheMaximumOverItsCell) {
  const LonLatGrid& g = bathy_.grid;
  for (int k : {2, 3, 5, 8}) {
    LonLatGrid p;
    absl::StatusOr<std::vector<float>> c = CoarsenBy(bathy_, k, &p);
    ASSERT_TRUE(c.ok()) << c.status();
    // Brute force over every fine node: never deeper than any of them, and equal to one.
    for (int j = 0; j < p.nlat; ++j) {
      for (int i = 0; i < p.nlon; ++i) {
        float max_in_cell = -1e9f;
        for (int jj = 0; jj < g.nlat; ++jj) {
          if (std::abs(g.lat_deg(jj) - p.lat_deg(j)) > 0.5 * p.dlat_deg + 1e-9) continue;
          for (int ii = 0; ii < g.nlon; ++ii) {
            if (std::abs(g.lon_deg(ii) - p.lon_deg(i)) > 0.5 * p.dlon_deg + 1e-9) continue;
            max_in_cell = std::max(max_in_cell, At(ii, jj));
          }
        }
        ASSERT_EQ((*c)[p.index(i, j)], max_in_cell) << "k=" << k << " node " << i << "," << j;
      }
    }
  }
}

TEST_F(EtopoWaTest, LandFractionGrowsWithNestedCoarsening) {
  // Nested grids (factors 1, 2, 4, 8 on the same origin): each coarse node is at a node of the
  // finer grid and its cell contains that node's cell, so it is at least as shallow there.
  std::vector<float> prev = bathy_.elevation_m;
  LonLatGrid prev_grid = bathy_.grid;
  double prev_land = Fraction(ObstacleMask(prev, 0));
  double prev_shallow = Fraction(ObstacleMask(prev, 150));
  for (int k : {2, 4, 8}) {
    LonLatGrid p;
    absl::StatusOr<std::vector<float>> c = CoarsenBy(bathy_, k, &p);
    ASSERT_TRUE(c.ok()) << c.status();
    for (int j = 0; j < p.nlat; ++j) {
      for (int i = 0; i < p.nlon; ++i) {
        ASSERT_GE((*c)[p.index(i, j)], prev[prev_grid.index(2 * i, 2 * j)]) << k;
      }
    }
    const double land = Fraction(ObstacleMask(*c, 0));
    const double shallow = Fraction(ObstacleMask(*c, 150));
    std::printf("coarsening x%d: land %.3f, shallower than 150 m %.3f\n", k, land, shallow);
    EXPECT_GE(land, prev_land) << "k=" << k;
    EXPECT_GE(shallow, prev_shallow) << "k=" << k;
    EXPECT_GE(shallow, land);
    prev = *std::move(c);
    prev_grid = p;
    prev_land = land;
    prev_shallow = shallow;
  }
  EXPECT_GT(prev_land, Fraction(ObstacleMask(bathy_.elevation_m, 0)) + 0.05);
}

// The RTOFS (HYCOM) land mask on its own 1/12-deg grid against ETOPO5 coarsened onto that grid.
class RtofsMaskTest : public EtopoWaTest {
 protected:
  void SetUp() override {
    EtopoWaTest::SetUp();
    absl::StatusOr<FlowField> f = ReadCurrents({kRtofs}, {.u_var = "water_u", .v_var = "water_v"});
    ASSERT_TRUE(f.ok()) << f.status();
    flow_ = *std::move(f);
  }
  FlowField flow_;
};

// Outer Washington coast: south of the Strait of Juan de Fuca entrance (48.4N). North of it,
// RTOFS masks the Strait and the Vancouver Island sounds wholesale where ETOPO5 has water.
constexpr double kOuterCoastMaxLatDeg = 48.2;
// The coastal band: nodes within this distance of the other class in the RTOFS mask.
constexpr float kBandKm = 20;

TEST_F(RtofsMaskTest, OuterCoastDisagreesByAtMostOneCellAndTheUnionHoldsBoth) {
  const LonLatGrid& p = flow_.grid();
  ASSERT_EQ(p.nlon, 34);
  ASSERT_EQ(p.nlat, 38);
  absl::StatusOr<std::vector<float>> c = CoarsenShallowest(bathy_, p);
  ASSERT_TRUE(c.ok()) << c.status();
  const std::vector<uint8_t> etopo_land = ObstacleMask(*c, 0);
  const std::vector<uint8_t>& model_land = flow_.land_mask();
  std::vector<uint8_t> model_water(model_land.size());
  for (size_t n = 0; n < model_land.size(); ++n) model_water[n] = !model_land[n];
  const std::vector<float> to_land_km = DistanceToObstacleKm(p, model_land);
  const std::vector<float> to_water_km = DistanceToObstacleKm(p, model_water);

  int band = 0, band_disagree = 0, outer_far_disagree = 0;
  int all_disagree = 0, etopo_only = 0;
  float max_disagree_km = 0;
  float max_disagree_abs_m = 0;
  int outer_model_land_not_11m = 0;
  const std::vector<uint8_t> etopo_11m = ObstacleMask(*c, 11);
  for (int j = 0; j < p.nlat; ++j) {
    for (int i = 0; i < p.nlon; ++i) {
      const size_t n = p.index(i, j);
      const bool disagree = etopo_land[n] != model_land[n];
      all_disagree += disagree;
      etopo_only += etopo_land[n] && !model_land[n];
      if (p.lat_deg(j) > kOuterCoastMaxLatDeg) continue;
      const float to_other_km = model_land[n] ? to_water_km[n] : to_land_km[n];
      if (to_other_km <= kBandKm) {
        ++band;
        band_disagree += disagree;
        if (disagree) {
          max_disagree_km = std::max(max_disagree_km, to_other_km);
          max_disagree_abs_m = std::max(max_disagree_abs_m, std::abs((*c)[n]));
        }
        outer_model_land_not_11m += model_land[n] && !etopo_11m[n];
      } else {
        outer_far_disagree += disagree;
      }
    }
  }
  const double frac = static_cast<double>(band_disagree) / band;
  std::printf(
      "RTOFS vs ETOPO5 land at 0 m, outer coast (lat <= %.1f): %d of %d nodes within %.0f km of "
      "the RTOFS coast disagree (%.3f), all within %.1f km of it and at |ETOPO5| <= %.0f m; "
      "whole grid: %d of %zu disagree, %d of them ETOPO-only land\n",
      kOuterCoastMaxLatDeg, band_disagree, band, kBandKm, frac, max_disagree_km, max_disagree_abs_m,
      all_disagree, p.size(), etopo_only);
  // Measured: 14 of 126 (0.111). Two coastlines drawn independently on 1/12-deg grids differ by
  // about one cell, i.e. about one node per row of a band that holds ~7 nodes per row within
  // 20 km: nonzero, below 1/5, and nothing disagrees further out. The disagreeing nodes are the
  // shore itself (13 RTOFS land where ETOPO5 says -1..-10 m, incl. Grays Harbor and Willapa Bay,
  // one ETOPO5 +23 m node that RTOFS keeps wet): all within 25 m of sea level, so an 11 m
  // threshold already covers the RTOFS land there.
  EXPECT_GT(band_disagree, 0);
  EXPECT_LT(frac, 0.2);
  EXPECT_EQ(outer_far_disagree, 0);
  EXPECT_LE(max_disagree_abs_m, 25.0f);
  EXPECT_EQ(outer_model_land_not_11m, 0);
  // Over the whole grid RTOFS is the more conservative mask: ETOPO5 adds at most a few nodes.
  EXPECT_LE(etopo_only, 3);
  EXPECT_GT(etopo_only, 0);

  // The union contains both masks, at 0 m and at the default 150 m threshold.
  FlowField merged = flow_;
  ASSERT_TRUE(AddBathymetryObstacles(&merged, bathy_, 0).ok());
  for (size_t n = 0; n < p.size(); ++n) {
    EXPECT_EQ(merged.land_mask()[n], etopo_land[n] || model_land[n]) << n;
  }
  FlowField deep = flow_;
  ASSERT_TRUE(AddBathymetryObstacles(&deep, bathy_, kDefaultMinDepthM).ok());
  const std::vector<uint8_t> etopo_shallow = ObstacleMask(*c, kDefaultMinDepthM);
  for (size_t n = 0; n < p.size(); ++n) {
    EXPECT_EQ(deep.land_mask()[n], etopo_shallow[n] || model_land[n]) << n;
    EXPECT_TRUE(!merged.land_mask()[n] || deep.land_mask()[n]) << n;
  }
  EXPECT_GT(deep.land_fraction(), merged.land_fraction());
  EXPECT_GT(merged.land_fraction(), flow_.land_fraction());
}

}  // namespace
}  // namespace hh
