// The Net Growth Rate model (issue 15 §1) against values computed by hand at chosen points, for
// both species presets and a custom one.
#include <gtest/gtest.h>

#include <cmath>

#include "server/planning/growth/ngr.h"

namespace hh::growth {
namespace {

constexpr double kTol = 2e-6;
// exp(-2.3 * 0.5^2) = exp(-0.575), X = 1/2.
constexpr double kFtHalf = 0.562705;
// exp(-2.3), X = 1.
constexpr double kFtOne = 0.100259;

SpeciesParams Preset(const char* name) {
  absl::StatusOr<SpeciesParams> p = SpeciesPreset(name);
  EXPECT_TRUE(p.ok()) << p.status();
  return p.ok() ? *p : SpeciesParams{};
}

TEST(Ngr, TemperatureFactorTropical) {
  const SpeciesParams p = Preset("tropical");  // T_opt 20, T_max 25, T_min 0
  EXPECT_NEAR(TemperatureFactor(p, 20), 1.0, kTol);
  EXPECT_NEAR(TemperatureFactor(p, 22.5), kFtHalf, kTol);  // X = 2.5 / 5
  EXPECT_NEAR(TemperatureFactor(p, 10), kFtHalf, kTol);    // X = -10 / -20
  EXPECT_NEAR(TemperatureFactor(p, 25), kFtOne, kTol);
  EXPECT_NEAR(TemperatureFactor(p, 0), kFtOne, kTol);
}

TEST(Ngr, TemperatureFactorTemperate) {
  const SpeciesParams p = Preset("Temperate");  // T_opt 12, T_max 20, T_min 5
  EXPECT_NEAR(TemperatureFactor(p, 12), 1.0, kTol);
  EXPECT_NEAR(TemperatureFactor(p, 16), kFtHalf, kTol);   // X = 4 / 8
  EXPECT_NEAR(TemperatureFactor(p, 8.5), kFtHalf, kTol);  // X = -3.5 / -7
  EXPECT_NEAR(TemperatureFactor(p, 20), kFtOne, kTol);
  EXPECT_NEAR(TemperatureFactor(p, 5), kFtOne, kTol);
  // 22.5 deg C is far too warm for the temperate species and fine for the tropical one.
  EXPECT_LT(TemperatureFactor(p, 22.5), 0.02);
}

TEST(Ngr, NutrientFactor) {
  const SpeciesParams p = Preset("tropical");
  EXPECT_NEAR(NutrientFactor(p, 2, 0.1), 0.5, kTol);        // both half-saturated
  EXPECT_NEAR(NutrientFactor(p, 6, 0.1), 0.5, kTol);        // 0.75 vs 0.5: phosphate limits
  EXPECT_NEAR(NutrientFactor(p, 1, 0.4), 1.0 / 3.0, kTol);  // 1/3 vs 0.8: nitrate limits
  EXPECT_NEAR(NutrientFactor(p, 0, 1), 0.0, kTol);
  EXPECT_NEAR(NutrientFactor(p, -1, 1), 0.0, kTol);  // negatives count as none
}

TEST(Ngr, LightFactor) {
  const SpeciesParams p = Preset("temperate");
  // I_m = I_s exp(-0.04 * 5) = I_s * 0.818731; f_I = 1 at I_m = I_opt = 180, I_s = 219.8525.
  EXPECT_NEAR(LightFactor(p, 180 * std::exp(0.2)), 1.0, kTol);
  EXPECT_NEAR(LightFactor(p, 219.8525), 1.0, 1e-5);
  EXPECT_NEAR(LightFactor(p, 0), 0.0, kTol);
  // I_m = 2 I_opt: 2 e^-1 = 0.735759. I_m = I_opt / 2: 0.5 e^0.5 = 0.824361.
  EXPECT_NEAR(LightFactor(p, 2 * 219.8525), 0.735759, 1e-5);
  EXPECT_NEAR(LightFactor(p, 0.5 * 219.8525), 0.824361, 1e-5);
  // Overhead clear-sky sun, I_s = 465.12: I_m = 380.81, r = 2.115600, f_I = r e^(1-r) = 0.693321.
  EXPECT_NEAR(LightFactor(p, 465.12), 0.693321, 1e-5);
}

TEST(Ngr, Respiration) {
  const SpeciesParams p = Preset("tropical");
  EXPECT_NEAR(RespirationPerDay(p, 20), 0.015, kTol);
  EXPECT_NEAR(RespirationPerDay(p, 30), 0.015 * 1.582949, 1e-7);  // 1.047^10
  EXPECT_NEAR(RespirationPerDay(p, 10), 0.015 / 1.582949, 1e-7);
}

TEST(Ngr, NetGrowthRateBothSpecies) {
  const SpeciesParams tropical = Preset("tropical"), temperate = Preset("temperate");
  // Tropical at 22.5 C, NO3 2, PO4 0.1, f_I = 1: growth 0.2 * 0.562705 * 0.5 = 0.0562705,
  // respiration 0.015 * 1.047^2.5 = 0.0168251, NGR = 0.0394454 per day.
  NgrTerms a = Ngr(tropical, 22.5, 2, 0.1, 219.8525);
  EXPECT_NEAR(a.f_t, kFtHalf, kTol);
  EXPECT_NEAR(a.f_np, 0.5, kTol);
  EXPECT_NEAR(a.f_i, 1.0, 1e-5);
  EXPECT_NEAR(a.growth_per_day, 0.0562705, 1e-6);
  EXPECT_NEAR(a.respiration_per_day, 0.0168251, 1e-6);
  EXPECT_NEAR(a.ngr_per_day, 0.0394454, 2e-6);
  EXPECT_NEAR(a.ngr_per_s(), 0.0394454 / 86400, 2e-6 / 86400);
  // Temperate at 16 C, NO3 1, PO4 0.4, I_m = 2 I_opt: growth 0.2 * 0.562705 / 3 * 0.735759
  // = 0.0276010, respiration 0.015 * 1.047^-4 = 0.0124826, NGR = 0.0151184.
  NgrTerms b = Ngr(temperate, 16, 1, 0.4, 2 * 219.8525);
  EXPECT_NEAR(b.growth_per_day, 0.0276010, 1e-6);
  EXPECT_NEAR(b.respiration_per_day, 0.0124826, 1e-6);
  EXPECT_NEAR(b.ngr_per_day, 0.0151184, 2e-6);
  // At night only respiration remains.
  EXPECT_NEAR(Ngr(temperate, 20, 5, 1, 0).ngr_per_day, -0.015, kTol);
}

TEST(Ngr, UnknownSpeciesAndBadCustomValues) {
  absl::StatusOr<SpeciesParams> p = SpeciesPreset("kelp");
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(p.status().message().find("unknown species 'kelp'"), std::string::npos);
  EXPECT_NE(p.status().message().find("tropical or temperate"), std::string::npos);
  SpeciesParams c;
  c.t_min_c = 10;
  c.t_opt_c = 8;
  c.t_max_c = 25;
  EXPECT_EQ(ValidateSpecies(c).code(), absl::StatusCode::kInvalidArgument);
  c = SpeciesParams{};
  EXPECT_TRUE(ValidateSpecies(c).ok());
  c.mu_max_per_day = 0;
  EXPECT_NE(ValidateSpecies(c).message().find("mu_max"), std::string::npos);
  c = SpeciesParams{};
  c.i_opt_wpm2 = std::nan("");
  EXPECT_FALSE(ValidateSpecies(c).ok());
}

TEST(Ngr, CustomSpecies) {
  SpeciesParams c;
  c.name = "warm-water";
  c.t_opt_c = 28;
  c.t_min_c = 18;
  c.t_max_c = 32;
  ASSERT_TRUE(ValidateSpecies(c).ok());
  EXPECT_NEAR(TemperatureFactor(c, 30), kFtHalf, kTol);  // X = 2 / 4
  EXPECT_NEAR(TemperatureFactor(c, 23), kFtHalf, kTol);  // X = -5 / -10
}

}  // namespace
}  // namespace hh::growth
