// The coarse growth solve on real inputs as they are (issue 15 §2 "Real coarse inputs"): the
// Copernicus 1 deg 5-day mean currents of January 2024 (../shared/data/cmems), read by the
// production reader and regridded to the 1/6 deg coarse grid; temperature from the real packed
// monthly file (South Sandwich) or, for a 60 x 40 deg Atlantic region the file does not cover,
// from the synthetic BGC. The value must lie between the smallest and largest NGR times the
// horizon (a vessel cannot grow faster than the best water, nor slower than the worst).
// Skipped without ../shared.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "server/ingest/bgc_reader.h"
#include "server/ingest/reader.h"
#include "server/planning/growth/growth_field.h"
#include "server/planning/hj/growth_solve.h"
#include "server/sim/synth/synth_bgc.h"
#include "tests/test_util.h"

namespace hh {
namespace {

const std::string kCurrents = std::string(HH_SHARED_DATA_DIR) +
                              "/cmems/cmems_mod_glo_phy-cur_anfc_1deg_5day-means_202401_global.nc";
const std::string kThetao = std::string(HH_SHARED_DATA_DIR) +
                            "/cmems/cmems_glo_phy_001_024_monthly_202001_south-sandwich_packed.nc";

// Smallest and largest NGR (s^-1) over water nodes at daily times in [t0, t1].
std::pair<double, double> NgrRange(const growth::GrowthField& f, const FlowField& flow, double t0,
                                   double t1) {
  std::vector<double> l(f.grid().size());
  double lo = INFINITY, hi = -INFINITY;
  for (double t = t0; t <= t1; t += 6 * 3600.0) {
    f.FillPerSecond(t, l.data());
    for (size_t c = 0; c < l.size(); ++c) {
      if (flow.land_mask()[c]) continue;
      lo = std::min(lo, l[c]);
      hi = std::max(hi, l[c]);
    }
  }
  return {lo, hi};
}

void CheckBounds(const ValueFunction& vf, const FlowField& flow, double lo, double hi,
                 double span) {
  const float* s0 = vf.slice(0);
  size_t water = 0;
  for (size_t c = 0; c < vf.grid().size(); ++c) {
    if (flow.land_mask()[c]) continue;
    ++water;
    ASSERT_TRUE(std::isfinite(s0[c]));
    ASSERT_GE(s0[c], lo * span - 1e-3 * std::abs(lo * span)) << c;
    ASSERT_LE(s0[c], hi * span + 1e-3 * std::abs(hi * span)) << c;
  }
  EXPECT_GT(water, vf.grid().size() / 2);
}

TEST(GrowthRealData, CoarseSolveOnTheOneDegreeFiveDayMeans) {
  if (!std::filesystem::exists(kCurrents)) GTEST_SKIP() << "no " << kCurrents;
  absl::StatusOr<FlowField> global = ReadCurrents({kCurrents});
  ASSERT_TRUE(global.ok()) << global.status();
  ASSERT_EQ(global->num_times(), 6);
  // The tropical and subtropical Atlantic, 60 x 40 deg, between the 1 deg nodes (x.4583).
  const LonLatBox region{-60, 0, -10, 30};
  // 1/6 deg (1/3 deg in the sanitizer builds, 8x cheaper: the path is the same).
  const LonLatGrid g = *GrowthGrid(region, test::kSanitized ? 1.0 / 3 : 1.0 / 6);
  absl::StatusOr<FlowField> flow = RegridFlow(*global, g);
  ASSERT_TRUE(flow.ok()) << flow.status();
  EXPECT_GT(flow->land_fraction(), 0.02);  // Africa and South America
  SynthBgcOptions bo;
  bo.lon0_deg = region.lon_min_deg;
  bo.lon1_deg = region.lon_max_deg;
  bo.lat0_deg = region.lat_min_deg;
  bo.lat1_deg = region.lat_max_deg;
  bo.start_unix_s = 1704067200;
  bo.steps = 2;
  bo.upwelling_zones = 8;
  const SynthBgc bgc = *SynthesizeBgc(bo);
  TwoLevelGrowthSpec spec;
  spec.u_max_mps = 0.1;
  spec.t_forecast_end_unix_s = flow->times_unix_s().front();  // 2024-01-03
  spec.t_now_unix_s = spec.t_forecast_end_unix_s - 5 * 86400.0;
  spec.t_harvest_unix_s = flow->times_unix_s().back();  // 2024-01-28
  growth::GrowthFieldOptions go;
  go.species = *growth::SpeciesPreset("tropical");
  go.light = growth::LightModel::kClearSkyDailyMean;
  go.t_start_unix_s = spec.t_forecast_end_unix_s;
  go.t_end_unix_s = spec.t_harvest_unix_s;
  go.land = flow->land_mask();
  auto field = growth::GrowthField::Build(
      g, {&bgc.temperature_c, &bgc.nitrate_mmolpm3, &bgc.phosphate_mmolpm3, nullptr}, go);
  ASSERT_TRUE(field.ok()) << field.status();
  SolverOptions o;
  o.threads = 2;
  o.output_interval_s = 86400;
  SolveStats st;
  auto vf = SolveCoarseGrowth(*flow, **field, spec, o, &st);
  ASSERT_TRUE(vf.ok()) << vf.status();
  std::printf("coarse on 1 deg 5-day means: %d x %d nodes, %d steps, %.2f s\n", g.nlon, g.nlat,
              st.steps, st.wall_s);
  const auto [lo, hi] = NgrRange(**field, *flow, go.t_start_unix_s, go.t_end_unix_s);
  EXPECT_LT(lo, hi);
  CheckBounds(*vf, *flow, lo, hi, spec.t_harvest_unix_s - spec.t_forecast_end_unix_s);
}

TEST(GrowthRealData, RealTemperatureWithTheNutrientClimatology) {
  if (!std::filesystem::exists(kCurrents) || !std::filesystem::exists(kThetao)) {
    GTEST_SKIP() << "no shared data";
  }
  absl::StatusOr<ingest::BgcFields> bgc = ingest::ReadBgcFields({kThetao});
  ASSERT_TRUE(bgc.ok()) << bgc.status();
  ASSERT_TRUE(bgc->temperature_c.has_value());
  absl::StatusOr<FlowField> global = ReadCurrents({kCurrents});
  ASSERT_TRUE(global.ok());
  // South Sandwich, inside both the 1 deg nodes (x.4583) and the thetao box (29-24 W, 60-55 S).
  const LonLatGrid g = *GrowthGrid({-28.5, -24.6, -59.5, -55.6}, 1.0 / 6);
  absl::StatusOr<FlowField> flow = RegridFlow(*global, g);
  ASSERT_TRUE(flow.ok()) << flow.status();
  TwoLevelGrowthSpec spec;
  spec.u_max_mps = 0.2;
  spec.t_forecast_end_unix_s = flow->times_unix_s().front();
  spec.t_now_unix_s = spec.t_forecast_end_unix_s - 86400.0;
  spec.t_harvest_unix_s = flow->times_unix_s().back();
  growth::GrowthFieldOptions go;
  go.species = *growth::SpeciesPreset("temperate");
  go.light = growth::LightModel::kClearSkyDailyMean;
  go.t_start_unix_s = spec.t_forecast_end_unix_s;
  go.t_end_unix_s = spec.t_harvest_unix_s;
  go.land = flow->land_mask();
  auto field = growth::GrowthField::Build(g, {&*bgc->temperature_c, nullptr, nullptr, nullptr}, go);
  ASSERT_TRUE(field.ok()) << field.status();
  EXPECT_TRUE((*field)->provenance().nutrients_from_climatology);
  auto vf = SolveCoarseGrowth(*flow, **field, spec, SolverOptions{}, nullptr);
  ASSERT_TRUE(vf.ok()) << vf.status();
  const auto [lo, hi] = NgrRange(**field, *flow, go.t_start_unix_s, go.t_end_unix_s);
  // -1.5 .. 4 deg C is below the temperate species' T_min (5 C): respiration wins everywhere.
  EXPECT_LT(hi, 0);
  CheckBounds(*vf, *flow, lo, hi, spec.t_harvest_unix_s - spec.t_forecast_end_unix_s);
}

}  // namespace
}  // namespace hh
