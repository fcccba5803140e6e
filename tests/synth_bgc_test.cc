// The synthetic ocean's biogeochemistry (server/sim/synth/synth_bgc.h): determinism, land,
// upwelling zones (rich in nutrients in the Redfield ratio, cooler), the zonal temperature profile.
#include "server/sim/synth/synth_bgc.h"

#include <gtest/gtest.h>

#include <cmath>

#include "server/planning/geo/sphere.h"
#include "server/planning/growth/climatology.h"

namespace hh {
namespace {

TEST(SynthBgc, DeterministicWithLandAndZones) {
  SynthBgcOptions o;
  o.lon0_deg = 0;
  o.lon1_deg = 10;
  o.lat0_deg = -30;
  o.lat1_deg = -20;
  o.resolution_deg = 0.5;
  o.monthly = false;
  o.steps = 2;
  o.upwelling_zones = 3;
  o.land_mask.assign(21 * 21, 0);
  o.land_mask[21 * 10 + 5] = 1;
  auto a = SynthesizeBgc(o), b = SynthesizeBgc(o);
  ASSERT_TRUE(a.ok() && b.ok());
  const size_t n = a->temperature_c.grid().size();
  for (int k = 0; k < 2; ++k) {
    for (size_t c = 0; c < n; ++c) {
      const float x = a->nitrate_mmolpm3.slice(k)[c], y = b->nitrate_mmolpm3.slice(k)[c];
      if (c == 21 * 10 + 5) {
        EXPECT_TRUE(std::isnan(x) && std::isnan(a->temperature_c.slice(k)[c]));
        continue;
      }
      ASSERT_EQ(x, y);
      ASSERT_EQ(a->temperature_c.slice(k)[c], b->temperature_c.slice(k)[c]);
    }
  }
  ASSERT_EQ(a->zones.size(), 3u);
  for (const UpwellingZone& z : a->zones) {
    EXPECT_GE(z.lon_deg, 1.0);
    EXPECT_LE(z.lon_deg, 9.0);
    EXPECT_GE(z.radius_km, 60);
    EXPECT_LE(z.radius_km, 200);
    // Centre vs. 3 radii away (if inside the box): richer by most of the zone's nitrate, cooler.
    const double t = a->temperature_c.times_unix_s()[0];
    const double rich = a->nitrate_mmolpm3.Sample(z.lon_deg, z.lat_deg, t);
    EXPECT_GT(rich, growth::ClimatologyNitrateMmolPm3(z.lat_deg) + 0.35 * z.nitrate_mmolpm3);
    const double p = a->phosphate_mmolpm3.Sample(z.lon_deg, z.lat_deg, t);
    const double excess_n = rich - growth::ClimatologyNitrateMmolPm3(z.lat_deg);
    const double excess_p = p - growth::ClimatologyPhosphateMmolPm3(z.lat_deg);
    EXPECT_NEAR(excess_n / excess_p, 16, 6);  // Redfield, blurred by the noise on the background
  }
  o.seed = 2;
  auto c = SynthesizeBgc(o);
  ASSERT_TRUE(c.ok());
  EXPECT_NE(c->zones[0].lon_deg, a->zones[0].lon_deg);
}

TEST(SynthBgc, ZonalTemperatureAndBadOptions) {
  SynthBgcOptions o;
  o.lon0_deg = 0;
  o.lon1_deg = 2;
  o.lat0_deg = -60;
  o.lat1_deg = 60;
  o.resolution_deg = 1;
  o.upwelling_zones = 0;
  o.steps = 1;
  auto s = SynthesizeBgc(o);
  ASSERT_TRUE(s.ok()) << s.status();
  const double t = s->temperature_c.times_unix_s()[0];
  // 2 + 26 cos^2(1.1 lat), +-2.5 of season (January: southern summer), +-0.3 of noise.
  EXPECT_NEAR(s->temperature_c.Sample(1, 0, t), 28, 0.5);
  const double c60 = std::cos(66 * kDegToRad);
  EXPECT_NEAR(s->temperature_c.Sample(1, 60, t), 2 + 26 * c60 * c60, 3.0);
  EXPECT_GT(s->temperature_c.Sample(1, -45, t), s->temperature_c.Sample(1, 45, t));
  o.steps = 0;
  EXPECT_FALSE(SynthesizeBgc(o).ok());
  o.steps = 1;
  o.land_mask.assign(3, 0);
  EXPECT_FALSE(SynthesizeBgc(o).ok());
}

}  // namespace
}  // namespace hh
