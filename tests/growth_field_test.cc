// GrowthField: the precomputed NGR against the point model (ngr.h) with the same inputs, time
// interpolation of the slow factors, the light models, the climatology fallback, gaps and
// errors, memory.
#include "server/planning/growth/growth_field.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "server/planning/flow/scalar_field.h"
#include "server/planning/growth/climatology.h"
#include "server/planning/growth/ngr.h"
#include "server/planning/growth/solar.h"

namespace hh::growth {
namespace {

constexpr double kT0 = 1718841600;  // 2024-06-20T00:00Z
constexpr double kDay = 86400;

ScalarField Uniform(const LonLatGrid& g, std::vector<double> times, std::vector<float> per_time,
                    const char* name) {
  std::vector<float> v;
  for (float x : per_time) v.insert(v.end(), g.size(), x);
  absl::StatusOr<ScalarField> f =
      ScalarField::Create(g, std::move(times), std::move(v), name, "", std::string("test-") + name);
  EXPECT_TRUE(f.ok()) << f.status();
  return *f;
}

LonLatGrid Grid() { return *LonLatGrid::Create(-5, 10, 0.25, 0.25, 21, 17); }

SpeciesParams Tropical() { return *SpeciesPreset("tropical"); }

GrowthFieldOptions Options(double span_s = 5 * kDay) {
  GrowthFieldOptions o;
  o.species = Tropical();
  o.t_start_unix_s = kT0;
  o.t_end_unix_s = kT0 + span_s;
  return o;
}

TEST(GrowthField, ConstantInputsGiveTheHandValue) {
  const LonLatGrid g = Grid();
  const ScalarField t = Uniform(g, {kT0}, {22.5f}, "thetao");
  const ScalarField n = Uniform(g, {kT0}, {2.0f}, "no3");
  const ScalarField p = Uniform(g, {kT0}, {0.1f}, "po4");
  const ScalarField i = Uniform(g, {kT0}, {219.8525f}, "irradiance");  // f_I = 1
  auto f = GrowthField::Build(g, {&t, &n, &p, &i}, Options());
  ASSERT_TRUE(f.ok()) << f.status();
  std::vector<double> l(g.size());
  (*f)->FillPerSecond(kT0 + 3600, l.data());
  // NGR = 0.0394454 per day (growth_ngr_test): exactly this at every node.
  for (double x : l) EXPECT_NEAR(x * kSecondsPerDay, 0.0394454, 2e-6);
  EXPECT_EQ((*f)->provenance().slow_times, 1);
  EXPECT_FALSE((*f)->provenance().nutrients_from_climatology);
  EXPECT_NEAR((*f)->NgrPerDayAt(-3.1, 11.3, kT0 + 7200), 0.0394454, 2e-6);
}

TEST(GrowthField, ClearSkyMatchesThePointModel) {
  const LonLatGrid g = Grid();
  const ScalarField t = Uniform(g, {kT0}, {21.0f}, "thetao");
  const ScalarField n = Uniform(g, {kT0}, {3.0f}, "no3");
  const ScalarField p = Uniform(g, {kT0}, {0.3f}, "po4");
  auto f = GrowthField::Build(g, {&t, &n, &p, nullptr}, Options());
  ASSERT_TRUE(f.ok()) << f.status();
  std::vector<double> l(g.size());
  int day_nodes = 0;
  for (double h : {3.0, 7.5, 11.0, 12.25, 15.0, 21.0}) {
    const double time = kT0 + h * 3600;
    (*f)->FillPerSecond(time, l.data());
    for (int j = 0; j < g.nlat; j += 4) {
      for (int i = 0; i < g.nlon; i += 5) {
        const double is = ClearSkyIrradianceWpm2(g.lon_deg(i), g.lat_deg(j), time);
        day_nodes += is > 0;
        const double exact = Ngr(Tropical(), 21, 3, 0.3, is).ngr_per_day;
        EXPECT_NEAR(l[g.index(i, j)] * kSecondsPerDay, exact, 1e-7) << h << " " << i << " " << j;
      }
    }
  }
  EXPECT_GT(day_nodes, 10);  // the comparison saw daylight, not only nights
  // Threads give the same numbers.
  std::vector<double> l2(g.size());
  ThreadPool pool(2);
  (*f)->FillPerSecond(kT0 + 12 * 3600, l.data());
  (*f)->FillPerSecond(kT0 + 12 * 3600, l2.data(), &pool);
  EXPECT_EQ(l, l2);
  std::vector<double> l3(g.size());
  (*f)->RunningCost(2)(kT0 + 12 * 3600, l3.data());
  EXPECT_EQ(l, l3);
  // Copies of one callback called from two threads at once (two solves of a copied problem).
  const auto cost = (*f)->RunningCost(2);
  std::vector<double> a(g.size()), b(g.size());
  std::thread other([&] {
    for (int k = 0; k < 200; ++k) cost(kT0 + 12 * 3600, b.data());
  });
  const auto copy = cost;
  for (int k = 0; k < 200; ++k) copy(kT0 + 12 * 3600, a.data());
  other.join();
  EXPECT_EQ(a, l);
  EXPECT_EQ(b, l);
}

TEST(GrowthField, DailyMeanLightIsTheDayAverage) {
  const LonLatGrid g = Grid();
  const ScalarField t = Uniform(g, {kT0}, {20.0f}, "thetao");
  auto o = Options();
  o.light = LightModel::kClearSkyDailyMean;
  auto f = GrowthField::Build(g, {&t, nullptr, nullptr, nullptr}, o);
  ASSERT_TRUE(f.ok()) << f.status();
  // Average of the exact clear-sky f_I over the day, minute by minute, at one node.
  const double lon = 0, lat = 12;
  double mean = 0;
  for (int m = 0; m < 1440; ++m) {
    mean += LightFactor(Tropical(), ClearSkyIrradianceWpm2(lon, lat, kT0 + 60.0 * m + 30));
  }
  mean /= 1440;
  EXPECT_GT(mean, 0.2);
  EXPECT_NEAR((*f)->LightFactorAt(lon, lat, kT0 + 12 * 3600), mean, 3e-4);
  EXPECT_NEAR((*f)->LightFactorAt(lon, lat, kT0 + 3 * 3600), mean, 3e-4);  // no diurnal cycle
}

TEST(GrowthField, SlowFactorsAreLinearInTime) {
  const LonLatGrid g = Grid();
  // Temperature 20 -> 25 over two days; the slow factors at the ends, linear in between.
  const ScalarField t = Uniform(g, {kT0, kT0 + 2 * kDay}, {20.0f, 25.0f}, "thetao");
  const ScalarField n = Uniform(g, {kT0}, {2.0f}, "no3");
  const ScalarField p = Uniform(g, {kT0}, {0.1f}, "po4");
  const ScalarField i = Uniform(g, {kT0}, {219.8525f}, "irradiance");
  auto f = GrowthField::Build(g, {&t, &n, &p, &i}, Options(4 * kDay));
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ((*f)->provenance().slow_times, 3);  // start, the input's second time, end
  const SpeciesParams s = Tropical();
  auto ngr = [&](double temp) { return Ngr(s, temp, 2, 0.1, 219.8525).ngr_per_day; };
  EXPECT_NEAR((*f)->NgrPerDayAtNode(3, 3, kT0), ngr(20), 2e-6);
  EXPECT_NEAR((*f)->NgrPerDayAtNode(3, 3, kT0 + 2 * kDay), ngr(25), 2e-6);
  EXPECT_NEAR((*f)->NgrPerDayAtNode(3, 3, kT0 + kDay), 0.5 * (ngr(20) + ngr(25)), 2e-6);
  EXPECT_NEAR((*f)->NgrPerDayAtNode(3, 3, kT0 + 3 * kDay), ngr(25), 2e-6);  // held
}

TEST(GrowthField, ClimatologyFallbackIsUsedAndReported) {
  const LonLatGrid g = Grid();
  const ScalarField t = Uniform(g, {kT0}, {20.0f}, "thetao");
  const ScalarField i = Uniform(g, {kT0}, {219.8525f}, "irradiance");
  auto f = GrowthField::Build(g, {&t, nullptr, nullptr, &i}, Options());
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_TRUE((*f)->provenance().nutrients_from_climatology);
  EXPECT_NE((*f)->provenance().nitrate.find("climatology"), std::string::npos);
  const double lat = g.lat_deg(8);
  const double n3 = ClimatologyNitrateMmolPm3(lat), p4 = ClimatologyPhosphateMmolPm3(lat);
  EXPECT_NEAR((*f)->NgrPerDayAtNode(2, 8, kT0), Ngr(Tropical(), 20, n3, p4, 219.8525).ngr_per_day,
              2e-6);
  // Refused when not allowed.
  auto o = Options();
  o.allow_climatology = false;
  auto refused = GrowthField::Build(g, {&t, nullptr, nullptr, &i}, o);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("nitrate"), std::string::npos);
}

TEST(GrowthField, ClimatologyShape) {
  // Oligotrophic subtropics, rich Southern Ocean and subpolar North.
  EXPECT_LT(ClimatologyNitrateMmolPm3(25), 0.5);
  EXPECT_LT(ClimatologyPhosphateMmolPm3(-25), 0.2);
  EXPECT_GT(ClimatologyNitrateMmolPm3(-60), 18);
  EXPECT_GT(ClimatologyPhosphateMmolPm3(-60), 1.3);
  EXPECT_GT(ClimatologyNitrateMmolPm3(60), 7);
  EXPECT_GT(ClimatologyNitrateMmolPm3(0), ClimatologyNitrateMmolPm3(20));
}

TEST(GrowthField, GapsAreFilledNearCoastsAndRefusedFarFromData) {
  const LonLatGrid g = Grid();
  std::vector<float> v(g.size(), 20.0f);
  v[g.index(10, 8)] = NAN;  // one water node without data
  auto t = ScalarField::Create(g, {kT0}, v, "thetao", "degC", "gappy");
  ASSERT_TRUE(t.ok());
  auto f = GrowthField::Build(g, {&*t, nullptr, nullptr, nullptr}, Options());
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ((*f)->provenance().filled_nodes, 1u);
  EXPECT_NEAR((*f)->NgrPerDayAtNode(10, 8, kT0), (*f)->NgrPerDayAtNode(9, 8, kT0),  // night
              1e-9);
  // A temperature product that covers only the western half: an error naming a node.
  const LonLatGrid half = *LonLatGrid::Create(-5, 10, 0.25, 0.25, 8, 17);
  const ScalarField west = Uniform(half, {kT0}, {20.0f}, "thetao");
  auto bad = GrowthField::Build(g, {&west, nullptr, nullptr, nullptr}, Options());
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(bad.status().message().find("no temperature or nutrient data"), std::string::npos);
  // The same nodes as land need no data.
  auto o = Options();
  o.land.assign(g.size(), 0);
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 8; i < g.nlon; ++i) o.land[g.index(i, j)] = 1;
  }
  auto land = GrowthField::Build(g, {&west, nullptr, nullptr, nullptr}, o);
  ASSERT_TRUE(land.ok()) << land.status();
  EXPECT_EQ((*land)->NgrPerDayAtNode(15, 3, kT0), 0.0);
}

TEST(GrowthField, BadInput) {
  const LonLatGrid g = Grid();
  const ScalarField t = Uniform(g, {kT0}, {20.0f}, "thetao");
  EXPECT_EQ(GrowthField::Build(g, {nullptr, nullptr, nullptr, nullptr}, Options()).status().code(),
            absl::StatusCode::kInvalidArgument);
  auto o = Options();
  o.t_end_unix_s = o.t_start_unix_s;
  EXPECT_EQ(GrowthField::Build(g, {&t, nullptr, nullptr, nullptr}, o).status().code(),
            absl::StatusCode::kInvalidArgument);
  // An irradiance field that misses a water node.
  std::vector<float> light(g.size(), 200.0f);
  light[g.index(4, 4)] = NAN;
  auto holey = ScalarField::Create(g, {kT0}, light, "irradiance", "W m-2", "holey");
  ASSERT_TRUE(holey.ok());
  auto no_light = GrowthField::Build(g, {&t, nullptr, nullptr, &*holey}, Options());
  ASSERT_FALSE(no_light.ok());
  EXPECT_NE(no_light.status().message().find("irradiance 'holey' has no data"), std::string::npos);
  o = Options();
  o.species.t_opt_c = 30;  // above T_max
  EXPECT_EQ(GrowthField::Build(g, {&t, nullptr, nullptr, nullptr}, o).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(GrowthField, MemoryIsTwoFloatsPerNodeAndSlowTime) {
  const LonLatGrid g = Grid();
  std::vector<double> times;
  std::vector<float> temps;
  for (int d = 0; d < 6; ++d) {
    times.push_back(kT0 + d * kDay);
    temps.push_back(18.0f + d);
  }
  const ScalarField t = Uniform(g, times, temps, "thetao");
  auto f = GrowthField::Build(g, {&t, nullptr, nullptr, nullptr}, Options(5 * kDay));
  ASSERT_TRUE(f.ok());
  EXPECT_EQ((*f)->provenance().slow_times, 6);
  EXPECT_EQ((*f)->bytes(), 6 * g.size() * 2 * sizeof(float) + g.size());
}

}  // namespace
}  // namespace hh::growth
