// Tests for the synthetic ocean (server/sim/synth): determinism, realism of the truth, land and
// coast, the forecast-error calibration, and the provider-style files read back by the CF reader.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "gtest/gtest.h"
#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/ingest/reader.h"
#include "server/planning/flow/flow_field.h"
#include "server/sim/synth/forecast_error.h"
#include "server/sim/synth/synth_writer.h"
#include "server/sim/synth/synthetic_ocean.h"
#include "tests/temp_dir.h"

namespace hh {
namespace {

namespace fs = std::filesystem;

// The calibration region: 5 x 4 degrees of the Gulf of Mexico at 1/12 degree, 6 days.
SyntheticOceanOptions Region(uint64_t seed = 1) {
  SyntheticOceanOptions o;
  o.lon0_deg = -90;
  o.lat0_deg = 22;
  o.lon1_deg = -85;
  o.lat1_deg = 26;
  o.days = 6;
  o.seed = seed;
  return o;
}

// A small, fast variant for the file tests.
SyntheticOceanOptions Small(uint64_t seed = 1) {
  SyntheticOceanOptions o = Region(seed);
  o.lon1_deg = -88;
  o.lat1_deg = 24;
  o.resolution_deg = 0.25;
  o.days = 2;
  o.forecast_horizon_days = 2;
  return o;
}

// Not created: WriteSyntheticOcean creates it.
std::string TempDir(const std::string& name) {
  const fs::path p = fs::path(test::TestTempDir()) / name;
  fs::remove_all(p);
  return p.string();
}

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

double MaxSpeed(const FlowField& f) {
  double m = 0;
  const size_t n = f.grid().size();
  for (int k = 0; k < f.num_times(); ++k) {
    for (size_t q = 0; q < n; ++q)
      m = std::max<double>(m, std::hypot(f.u_slice(k)[q], f.v_slice(k)[q]));
  }
  return m;
}

// RMSE averaged over all leads and rho^2 at 71 h (interpolated between 69 and 72 h), over all
// forecasts of the period.
struct Calibration {
  double mean_rmse_mps = 0, rmse_12h = 0, rmse_120h = 0, rho2_71h = 0, rho2_0h = 0;
};

Calibration Calibrate(const SyntheticOceanOptions& o) {
  const FlowField truth = *SynthesizeTruth(o);
  double sq = 0;
  const size_t n = truth.grid().size() * truth.num_times();
  for (size_t q = 0; q < n; ++q) {
    sq += truth.u_slice(0)[q] * truth.u_slice(0)[q] + truth.v_slice(0)[q] * truth.v_slice(0)[q];
  }
  std::printf("truth rms speed %.3f m/s\n", std::sqrt(sq / n));
  std::vector<std::vector<LeadStats>> all;
  for (int d = 0; d < o.days; ++d) {
    const absl::StatusOr<FlowField> fc = SynthesizeForecast(o, d);
    EXPECT_TRUE(fc.ok()) << fc.status();
    const absl::StatusOr<std::vector<LeadStats>> s = ForecastErrorByLead(truth, *fc);
    EXPECT_TRUE(s.ok()) << s.status();
    all.push_back(*s);
  }
  const std::vector<LeadStats> avg = AverageByLead(all);
  Calibration c;
  double sum = 0;
  int count = 0;
  for (size_t k = 0; k < avg.size(); ++k) {
    const LeadStats& s = avg[k];
    sum += s.rmse_mps;
    ++count;
    if (s.lead_h == 0) c.rho2_0h = s.vector_correlation;
    if (s.lead_h == 12) c.rmse_12h = s.rmse_mps;
    if (s.lead_h == 120) c.rmse_120h = s.rmse_mps;
    if (s.lead_h == 72 && k > 0 && avg[k - 1].lead_h == 69) {
      c.rho2_71h = (2 * s.vector_correlation + avg[k - 1].vector_correlation) / 3;
    }
  }
  c.mean_rmse_mps = sum / count;
  return c;
}

TEST(SynthOceanTest, GridAndOptionsAreValidated) {
  const LonLatGrid g = *SyntheticOceanGrid(Region());
  EXPECT_EQ(g.nlon, 61);
  EXPECT_EQ(g.nlat, 49);
  SyntheticOceanOptions bad = Region();
  bad.land_mask.assign(7, 0);
  EXPECT_FALSE(SynthesizeTruth(bad).ok());
  bad = Region();
  bad.output_step_hours = 5;
  EXPECT_FALSE(SynthesizeTruth(bad).ok());
  EXPECT_FALSE(SynthesizeForecast(Region(), 6).ok());
  EXPECT_FALSE(ParseSynthFormat("grib").ok());
  EXPECT_EQ(*ParseSynthFormat("HYCOM"), SynthFormat::kHycom);
}

TEST(SynthOceanTest, TruthTimesAndForecastTimes) {
  const SyntheticOceanOptions o = Region();
  const FlowField truth = *SynthesizeTruth(o);
  ASSERT_EQ(truth.num_times(), 48);
  EXPECT_EQ(truth.times_unix_s()[1] - truth.times_unix_s()[0], 3 * 3600.0);
  const FlowField fc = *SynthesizeForecast(o, 2);
  ASSERT_EQ(fc.num_times(), 41);
  EXPECT_EQ(fc.times_unix_s().front(), o.start_unix_s + 2 * 86400.0);
  EXPECT_EQ(fc.times_unix_s().back(), o.start_unix_s + 7 * 86400.0);
}

TEST(SynthOceanTest, JetAndEddySpeedsAreRealistic) {
  for (uint64_t seed : {1, 2, 3}) {
    SyntheticOceanOptions o = Region(seed);
    o.days = 2;
    o.components = {.jet = true, .eddies = false, .oscillations = false, .noise = false};
    const double jet = MaxSpeed(*SynthesizeTruth(o));
    EXPECT_GE(jet, 1.3) << "seed " << seed;
    EXPECT_LE(jet, 2.2) << "seed " << seed;
    o.components = {.jet = false, .eddies = true, .oscillations = false, .noise = false};
    const double eddies = MaxSpeed(*SynthesizeTruth(o));
    EXPECT_GE(eddies, 0.2) << "seed " << seed;
    EXPECT_LE(eddies, 1.6) << "seed " << seed;
    o.components = {.jet = false, .eddies = false, .oscillations = true, .noise = true};
    const double small = MaxSpeed(*SynthesizeTruth(o));
    EXPECT_GT(small, 0.02) << "seed " << seed;
    EXPECT_LT(small, 0.6) << "seed " << seed;
    o.components = {};
    EXPECT_LT(MaxSpeed(*SynthesizeTruth(o)), 3.0) << "seed " << seed;
  }
}

TEST(SynthOceanTest, SameSeedSameFieldDifferentSeedDifferent) {
  SyntheticOceanOptions o = Small(7);
  const FlowField a = *SynthesizeTruth(o), b = *SynthesizeTruth(o);
  o.seed = 8;
  const FlowField c = *SynthesizeTruth(o);
  const size_t n = a.grid().size() * a.num_times();
  EXPECT_TRUE(std::equal(a.u_slice(0), a.u_slice(0) + n, b.u_slice(0)));
  double diff = 0;
  for (size_t q = 0; q < n; ++q)
    diff = std::max<double>(diff, std::abs(a.u_slice(0)[q] - c.u_slice(0)[q]));
  EXPECT_GT(diff, 0.1);
}

TEST(SynthOceanTest, LandIsLandAndCurrentsFadeAtTheCoast) {
  SyntheticOceanOptions o = Region();
  o.days = 1;
  const LonLatGrid g = *SyntheticOceanGrid(o);
  // Land: the western 15 columns plus a square island.
  o.land_mask.assign(g.size(), 0);
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      if (i < 15 || (i >= 40 && i < 45 && j >= 20 && j < 25)) o.land_mask[g.index(i, j)] = 1;
    }
  }
  const FlowField f = *SynthesizeTruth(o);
  SyntheticOceanOptions open = o;
  open.land_mask.clear();
  const FlowField w = *SynthesizeTruth(open);
  EXPECT_EQ(f.land_mask(), o.land_mask);
  double coast_ratio = 0, far_ratio_min = 1e9, far_ratio_max = 0;
  for (int k = 0; k < f.num_times(); ++k) {
    for (int j = 0; j < g.nlat; ++j) {
      for (int i = 0; i < g.nlon; ++i) {
        const size_t q = g.index(i, j);
        const double s = std::hypot(f.u_slice(k)[q], f.v_slice(k)[q]);
        const double s_open = std::hypot(w.u_slice(k)[q], w.v_slice(k)[q]);
        if (o.land_mask[q]) {
          EXPECT_EQ(f.u_slice(k)[q], 0.0f);  // stored as 0, flagged land
          EXPECT_EQ(f.v_slice(k)[q], 0.0f);
        } else if (i == 15 && s_open > 0.05) {
          coast_ratio = std::max(coast_ratio, s / s_open);  // first water column: ~9 km
        } else if (i >= 20 && i < 35 && s_open > 0.05) {    // >= 40 km from any land
          far_ratio_min = std::min(far_ratio_min, s / s_open);
          far_ratio_max = std::max(far_ratio_max, s / s_open);
        }
      }
    }
  }
  EXPECT_GT(coast_ratio, 0.05);
  EXPECT_LT(coast_ratio, 0.5);
  EXPECT_NEAR(far_ratio_min, 1.0, 1e-5);
  EXPECT_NEAR(far_ratio_max, 1.0, 1e-5);
}

TEST(SynthOceanTest, ForecastErrorCalibration) {
  // 10 x 6 degrees, so that the jet's core is one feature among many (as in a real basin).
  SyntheticOceanOptions o = Region(1);
  o.lon0_deg = -95;
  o.lat0_deg = 20;
  const Calibration c = Calibrate(o);
  std::printf("calibration: mean RMSE %.3f m/s (12 h %.3f, 120 h %.3f), rho2 0 h %.3f, 71 h %.3f\n",
              c.mean_rmse_mps, c.rmse_12h, c.rmse_120h, c.rho2_0h, c.rho2_71h);
  EXPECT_GE(c.mean_rmse_mps, 0.18);
  EXPECT_LE(c.mean_rmse_mps, 0.22);
  // The RMSE is normalised (below); the correlation then depends on how energetic the ocean is
  // (0.59-1.38 at 71 h over the cases below; published HYCOM figures are about 0.6), but the
  // forecast keeps skill at 71 h and loses some of it with lead.
  EXPECT_GE(c.rho2_71h, 0.45);
  EXPECT_LE(c.rho2_71h, 1.5);
  EXPECT_GT(c.rmse_120h, c.rmse_12h);
  EXPECT_GT(c.rho2_0h, c.rho2_71h);
}

// Issue 10 §5: the error scale is normalised per seed and region, so every synthetic ocean's
// forecasts have a mean RMSE near 0.2 m/s. Measured here on every node and every 3 h lead of
// every forecast (ForecastErrorByLead), not on the normaliser's own sub-sample. Seed 7 on the
// whole Gulf of Mexico read 0.40 m/s before.
TEST(SynthOceanTest, ErrorNormalisationHoldsPerSeedAndRegion) {
  struct Case {
    uint64_t seed;
    double lon0, lat0, lon1, lat1, res;
  };
  for (const Case& k : {Case{7, -98, 18, -80, 31, 0.25}, Case{1, -95, 20, -85, 26, 0.125},
                        Case{3, -75, 33, -60, 42, 0.2}, Case{12, -98, 18, -80, 31, 0.25}}) {
    SyntheticOceanOptions o = Region(k.seed);
    o.lon0_deg = k.lon0;
    o.lat0_deg = k.lat0;
    o.lon1_deg = k.lon1;
    o.lat1_deg = k.lat1;
    o.resolution_deg = k.res;
    const double f = *ForecastErrorNormalisation(o);
    const Calibration c = Calibrate(o);
    SyntheticOceanOptions raw = o;
    raw.normalise_errors = false;
    const Calibration r = Calibrate(raw);
    std::printf(
        "seed %d [%g %g %g %g]: factor %.3f, mean RMSE %.3f m/s (raw %.3f), rho2 71 h %.3f\n",
        static_cast<int>(k.seed), k.lon0, k.lat0, k.lon1, k.lat1, f, c.mean_rmse_mps,
        r.mean_rmse_mps, c.rho2_71h);
    EXPECT_NEAR(c.mean_rmse_mps, 0.2, 0.015) << "seed " << k.seed;
    EXPECT_GT(c.rmse_120h, c.rmse_12h) << "seed " << k.seed;
    EXPECT_EQ(*ForecastErrorNormalisation(raw), 1.0);
  }
}

// The normalisation's cache is looked up before the ocean (model and coast factor) is built:
// a cached answer costs a lookup, not a model draw.
TEST(SynthOceanTest, ACachedNormalisationBuildsNoOcean) {
  SyntheticOceanOptions o = Region(23);
  const int64_t before = SyntheticOceanBuilds();
  const double f = *ForecastErrorNormalisation(o);
  EXPECT_EQ(SyntheticOceanBuilds(), before + 1);  // a miss builds the ocean once
  EXPECT_EQ(*ForecastErrorNormalisation(o), f);
  EXPECT_EQ(SyntheticOceanBuilds(), before + 1);  // a hit builds nothing
  // A forecast of the same ocean builds its own fields' ocean, and takes the cached factor.
  ASSERT_TRUE(SynthesizeForecast(o, 0).ok());
  EXPECT_EQ(SyntheticOceanBuilds(), before + 2);
  // Without normalisation there is nothing to build.
  SyntheticOceanOptions raw = o;
  raw.normalise_errors = false;
  EXPECT_EQ(*ForecastErrorNormalisation(raw), 1.0);
  EXPECT_EQ(SyntheticOceanBuilds(), before + 2);
  // Another seed is another ocean: a miss.
  o.seed = 24;
  ASSERT_TRUE(ForecastErrorNormalisation(o).ok());
  EXPECT_EQ(SyntheticOceanBuilds(), before + 3);
}

// Issue 5 §4 "low-error" setting: the forecast is the truth for the first day, then perturbed.
TEST(SynthOceanTest, ErrorFreeHoursGiveTheTruthThenErrors) {
  SyntheticOceanOptions o = Region(1);
  o.days = 4;
  o.forecast_horizon_days = 3;
  o.error_free_hours = 24;
  const FlowField truth = *SynthesizeTruth(o);
  const FlowField fc = *SynthesizeForecast(o, 1);
  const std::vector<LeadStats> stats = *ForecastErrorByLead(truth, fc);
  const size_t n = truth.grid().size();
  bool saw_48h = false;
  for (const LeadStats& s : stats) {
    if (s.lead_h < 24) {
      // ForecastErrorByLead samples the truth bilinearly at the forecast's nodes, which leaves
      // ~1e-15 of rounding; the slices themselves are bit-identical (below).
      EXPECT_LT(s.rmse_mps, 1e-12) << s.lead_h << " h";
      const int kf = static_cast<int>(std::lround(s.lead_h / 3));
      const int kt = 8 + kf;  // the truth slice at the same time (issue day 1, 3 h steps)
      ASSERT_EQ(fc.times_unix_s()[kf], truth.times_unix_s()[kt]);
      EXPECT_TRUE(std::equal(fc.u_slice(kf), fc.u_slice(kf) + n, truth.u_slice(kt)));
      EXPECT_TRUE(std::equal(fc.v_slice(kf), fc.v_slice(kf) + n, truth.v_slice(kt)));
    } else {
      EXPECT_GT(s.rmse_mps, 0.0) << s.lead_h << " h";
    }
    if (s.lead_h == 48) {
      saw_48h = true;
      EXPECT_GT(s.rmse_mps, 0.05);
    }
  }
  EXPECT_TRUE(saw_48h);
}

TEST(SynthOceanTest, ErrorFreeWindowErrorsGrowFromTheWindowsEnd) {
  SyntheticOceanOptions o = Region(1);
  o.days = 4;
  o.forecast_horizon_days = 3;
  const FlowField truth = *SynthesizeTruth(o);
  const std::vector<LeadStats> plain = *ForecastErrorByLead(truth, *SynthesizeForecast(o, 0));
  o.error_free_hours = 24;
  const std::vector<LeadStats> late = *ForecastErrorByLead(truth, *SynthesizeForecast(o, 0));
  ASSERT_EQ(plain.size(), late.size());
  double rmse_plain_48 = -1, rmse_late_48 = -1;
  for (size_t k = 0; k < plain.size(); ++k) {
    if (plain[k].lead_h == 48) rmse_plain_48 = plain[k].rmse_mps;
    if (late[k].lead_h == 48) rmse_late_48 = late[k].rmse_mps;
  }
  ASSERT_GT(rmse_plain_48, 0);
  ASSERT_GT(rmse_late_48, 0.05);
  EXPECT_LT(rmse_late_48, rmse_plain_48);  // 24 h of error growth instead of 48 h
}

TEST(SynthOceanTest, ErrorScaleZeroGivesTheTruthAtEveryLead) {
  SyntheticOceanOptions o = Region(2);
  o.days = 3;
  o.forecast_horizon_days = 2;
  o.error_scale = 0;
  const FlowField truth = *SynthesizeTruth(o);
  for (int d = 0; d < o.days; ++d) {
    const FlowField fc = *SynthesizeForecast(o, d);
    const std::vector<LeadStats> stats = *ForecastErrorByLead(truth, fc);
    ASSERT_FALSE(stats.empty());
    for (const LeadStats& s : stats) EXPECT_LT(s.rmse_mps, 1e-12) << "day " << d << " " << s.lead_h;
    // Bit-identical where both exist.
    const size_t n = truth.grid().size();
    for (int kf = 0; kf < fc.num_times(); ++kf) {
      const int kt = d * 8 + kf;
      if (kt >= truth.num_times()) break;
      ASSERT_TRUE(std::equal(fc.u_slice(kf), fc.u_slice(kf) + n, truth.u_slice(kt))) << kf;
      ASSERT_TRUE(std::equal(fc.v_slice(kf), fc.v_slice(kf) + n, truth.v_slice(kt))) << kf;
    }
  }
  // A half scale gives smaller errors than the calibrated one, and both are > 0.
  o.error_scale = 0.5;
  const std::vector<LeadStats> half = *ForecastErrorByLead(truth, *SynthesizeForecast(o, 0));
  o.error_scale = 1;
  const std::vector<LeadStats> full = *ForecastErrorByLead(truth, *SynthesizeForecast(o, 0));
  ASSERT_EQ(half.size(), full.size());
  EXPECT_GT(half.back().rmse_mps, 0.0);
  EXPECT_LT(half.back().rmse_mps, full.back().rmse_mps);
  o.error_scale = -1;
  EXPECT_FALSE(SynthesizeForecast(o, 0).ok());
  o.error_scale = 1;
  o.error_free_hours = -1;
  EXPECT_FALSE(SynthesizeTruth(o).ok());
}

// Small with a land strip in the south-west corner.
SyntheticOceanOptions SmallWithLand(uint64_t seed) {
  SyntheticOceanOptions o = Small(seed);
  const LonLatGrid g = *SyntheticOceanGrid(o);
  o.land_mask.assign(g.size(), 0);
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 4; ++i) o.land_mask[g.index(i, j)] = 1;
  }
  return o;
}

std::vector<std::string> AllFiles(const SynthManifest& m) {
  std::vector<std::string> files = m.truth_files;
  for (const SynthForecastFiles& f : m.forecasts) {
    files.insert(files.end(), f.files.begin(), f.files.end());
  }
  files.push_back("manifest.json");
  return files;
}

class SynthFilesTest : public ::testing::TestWithParam<SynthFormat> {};

TEST_P(SynthFilesTest, SameSeedByteIdenticalDifferentSeedDiffers) {
  const std::string a = TempDir("a"), b = TempDir("b"), c = TempDir("c");
  const SynthManifest ma = *WriteSyntheticOcean(SmallWithLand(3), GetParam(), a);
  const SynthManifest mb = *WriteSyntheticOcean(SmallWithLand(3), GetParam(), b);
  const SynthManifest mc = *WriteSyntheticOcean(SmallWithLand(4), GetParam(), c);
  ASSERT_EQ(ma.truth_files.size(), 2u);
  ASSERT_EQ(ma.forecasts.size(), 2u);
  const std::vector<std::string> files = AllFiles(ma);
  ASSERT_EQ(files, AllFiles(mb));
  ASSERT_EQ(files, AllFiles(mc));
  for (const std::string& f : files) {
    const std::string bytes = Bytes(a + "/" + f);
    ASSERT_GT(bytes.size(), 100u) << f;
    EXPECT_EQ(bytes, Bytes(b + "/" + f)) << f;
    if (f.ends_with(".nc")) {
      EXPECT_NE(bytes, Bytes(c + "/" + f)) << f;
    }
  }
  for (const std::string& d : {a, b, c}) fs::remove_all(d);
}

TEST_P(SynthFilesTest, FilesReadBackThroughTheCfReader) {
  const SyntheticOceanOptions o = SmallWithLand(5);
  const std::string dir = TempDir("read");
  const SynthManifest m = *WriteSyntheticOcean(o, GetParam(), dir);
  EXPECT_EQ(m.truth_files[0], GetParam() == SynthFormat::kHycom
                                  ? "truth/rtofs_synth_truth_20240101.nc"
                                  : "truth/cmems_synth_truth_20240101.nc");
  EXPECT_EQ(m.forecasts[1].files[0],
            GetParam() == SynthFormat::kHycom
                ? "forecasts/20240102/rtofs_synth_fc_20240102_000-048h.nc"
                : "forecasts/20240102/cmems_synth_fc_20240102_000-048h.nc");
  std::vector<std::string> paths;
  for (const std::string& f : m.truth_files) paths.push_back(dir + "/" + f);
  const absl::StatusOr<FlowField> read = ReadCurrents(paths);
  ASSERT_TRUE(read.ok()) << read.status();
  const FlowField truth = *SynthesizeTruth(o);
  ASSERT_EQ(read->num_times(), truth.num_times());
  ASSERT_TRUE(read->grid().SameNodes(truth.grid(), 1e-5));
  EXPECT_EQ(read->times_unix_s(), truth.times_unix_s());
  EXPECT_EQ(read->land_mask(), o.land_mask);
  const size_t n = truth.grid().size() * truth.num_times();
  for (size_t q = 0; q < n; ++q) {
    ASSERT_EQ(read->u_slice(0)[q], truth.u_slice(0)[q]) << q;
    ASSERT_EQ(read->v_slice(0)[q], truth.v_slice(0)[q]) << q;
  }
  const absl::StatusOr<FlowField> fc = ReadCurrents({dir + "/" + m.forecasts[1].files[0]});
  ASSERT_TRUE(fc.ok()) << fc.status();
  EXPECT_EQ(fc->num_times(), 17);
  EXPECT_EQ(fc->times_unix_s().front(), m.forecasts[1].issue_unix_s);
  const std::string manifest = Bytes(m.manifest_path);
  EXPECT_NE(manifest.find(m.forecasts[1].files[0]), std::string::npos);
  EXPECT_NE(manifest.find("\"start\": \"2024-01-01T00:00:00Z\""), std::string::npos);
  EXPECT_NE(manifest.find("\"error_scale\": 1,"), std::string::npos);
  EXPECT_NE(manifest.find("\"error_free_hours\": 0,"), std::string::npos);
  EXPECT_NE(manifest.find(
                absl::StrFormat("\"error_normalisation\": %.6g,", *ForecastErrorNormalisation(o))),
            std::string::npos)
      << manifest;
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Formats, SynthFilesTest,
                         ::testing::Values(SynthFormat::kHycom, SynthFormat::kCmems),
                         [](const auto& info) {
                           return info.param == SynthFormat::kHycom ? "Hycom" : "Cmems";
                         });

}  // namespace
}  // namespace hh
