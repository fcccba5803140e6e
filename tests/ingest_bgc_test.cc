// ReadBgcFields (server/ingest/bgc_reader.h): a small CMEMS-style file written here with the C
// API (packed thetao with _FillValue, nutrients in mol m-3 with missing_value, north-to-south
// rows, three depth levels), units and errors, the climatology note when nutrients are absent,
// the real packed monthly file when ../shared is present, and the synthetic ocean's BGC files
// read back.
#include <gtest/gtest.h>
#include <netcdf.h>

#include <cmath>
#include <filesystem>

#include "server/ingest/bgc_reader.h"
#include "server/ingest/errors.h"
#include "server/planning/growth/climatology.h"
#include "server/planning/growth/growth_field.h"
#include "server/sim/synth/synth_bgc.h"
#include "tests/temp_dir.h"

namespace hh::ingest {
namespace {

constexpr double kScale = 0.001, kOffset = 20.0;
constexpr short kFill = -32767;
// 2024-03-16T12:00Z as hours since 1950-01-01.
constexpr double kHours = 648636.0;
constexpr double kUnix = kHours * 3600.0 - 631152000.0;

#define NC_OK(x) ASSERT_EQ((x), NC_NOERR) << #x

struct SmallFile {
  std::string temp_units = "degrees_C";
  std::string nutrient_units = "mol m-3";
  bool nutrients = true;
};

// 4 lon (10, 10.5, 11, 11.5) x 3 lat stored north to south (41, 40.5, 40), 3 depths (surface
// first), 2 times a day apart. thetao raw = 1000 * (k + 1) + 100 * j_file + 10 * i + depth (so
// decoded 20 + raw/1000), with the fill at (i=3, j_file=0); no3 = 1e-3 * (2 + i) mol m-3,
// missing_value -1 at (i=0, j_file=2); po4 = 1e-4 * (1 + j_file).
void WriteSmall(const std::string& path, const SmallFile& spec) {
  int nc;
  NC_OK(nc_create(path.c_str(), NC_CLOBBER | NC_NETCDF4, &nc));
  int dt, dd, dy, dx, vt, vd, vy, vx, vth, vn, vp;
  NC_OK(nc_def_dim(nc, "time", 2, &dt));
  NC_OK(nc_def_dim(nc, "depth", 3, &dd));
  NC_OK(nc_def_dim(nc, "latitude", 3, &dy));
  NC_OK(nc_def_dim(nc, "longitude", 4, &dx));
  NC_OK(nc_def_var(nc, "time", NC_DOUBLE, 1, &dt, &vt));
  NC_OK(nc_put_att_text(nc, vt, "units", 22, "hours since 1950-01-01"));
  NC_OK(nc_def_var(nc, "depth", NC_FLOAT, 1, &dd, &vd));
  NC_OK(nc_put_att_text(nc, vd, "units", 1, "m"));
  NC_OK(nc_def_var(nc, "latitude", NC_FLOAT, 1, &dy, &vy));
  NC_OK(nc_put_att_text(nc, vy, "units", 13, "degrees_north"));
  NC_OK(nc_def_var(nc, "longitude", NC_FLOAT, 1, &dx, &vx));
  NC_OK(nc_put_att_text(nc, vx, "units", 12, "degrees_east"));
  const int dims[4] = {dt, dd, dy, dx};
  NC_OK(nc_def_var(nc, "thetao", NC_SHORT, 4, dims, &vth));
  NC_OK(nc_def_var_fill(nc, vth, 0, &kFill));
  NC_OK(nc_put_att_double(nc, vth, "scale_factor", NC_DOUBLE, 1, &kScale));
  NC_OK(nc_put_att_double(nc, vth, "add_offset", NC_DOUBLE, 1, &kOffset));
  NC_OK(nc_put_att_text(nc, vth, "units", spec.temp_units.size(), spec.temp_units.c_str()));
  if (spec.nutrients) {
    NC_OK(nc_def_var(nc, "no3", NC_DOUBLE, 4, dims, &vn));
    const double missing = -1;
    NC_OK(nc_put_att_double(nc, vn, "missing_value", NC_DOUBLE, 1, &missing));
    NC_OK(
        nc_put_att_text(nc, vn, "units", spec.nutrient_units.size(), spec.nutrient_units.c_str()));
    NC_OK(nc_def_var(nc, "po4", NC_DOUBLE, 4, dims, &vp));
    NC_OK(
        nc_put_att_text(nc, vp, "units", spec.nutrient_units.size(), spec.nutrient_units.c_str()));
  }
  NC_OK(nc_enddef(nc));
  const double times[2] = {kHours, kHours + 24};
  NC_OK(nc_put_var_double(nc, vt, times));
  const float depth[3] = {0.494f, 1.54f, 2.65f}, lat[3] = {41, 40.5, 40},
              lon[4] = {10, 10.5, 11, 11.5};
  NC_OK(nc_put_var_float(nc, vd, depth));
  NC_OK(nc_put_var_float(nc, vy, lat));
  NC_OK(nc_put_var_float(nc, vx, lon));
  std::vector<short> th(2 * 3 * 3 * 4);
  std::vector<double> n3(th.size()), p4(th.size());
  for (int k = 0; k < 2; ++k) {
    for (int d = 0; d < 3; ++d) {
      for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 4; ++i) {
          const size_t q = ((k * 3 + d) * 3 + j) * 4 + i;
          th[q] = (i == 3 && j == 0) ? kFill
                                     : static_cast<short>(1000 * (k + 1) + 100 * j + 10 * i + d);
          n3[q] = (i == 0 && j == 2) ? -1.0 : 1e-3 * (2 + i) * (d + 1);
          p4[q] = 1e-4 * (1 + j) * (d + 1);
        }
      }
    }
  }
  NC_OK(nc_put_var_short(nc, vth, th.data()));
  if (spec.nutrients) {
    NC_OK(nc_put_var_double(nc, vn, n3.data()));
    NC_OK(nc_put_var_double(nc, vp, p4.data()));
  }
  NC_OK(nc_close(nc));
}

TEST(BgcReader, SmallPackedFile) {
  const std::string path = test::TestTempDir() + "/small.nc";
  WriteSmall(path, {});
  absl::StatusOr<BgcFields> f = ReadBgcFields({path});
  ASSERT_TRUE(f.ok()) << f.status();
  ASSERT_TRUE(f->temperature_c && f->nitrate_mmolpm3 && f->phosphate_mmolpm3);
  const ScalarField& t = *f->temperature_c;
  // Rows flipped to south-to-north: row 0 is lat 40 (file row 2).
  EXPECT_EQ(t.grid().nlon, 4);
  EXPECT_EQ(t.grid().nlat, 3);
  EXPECT_DOUBLE_EQ(t.grid().lat0_deg, 40);
  EXPECT_DOUBLE_EQ(t.grid().lon0_deg, 10);
  ASSERT_EQ(t.num_times(), 2);
  EXPECT_DOUBLE_EQ(t.times_unix_s()[0], kUnix);
  EXPECT_DOUBLE_EQ(t.times_unix_s()[1], kUnix + 86400);
  // Surface level (d = 0): 20 + (1000 (k+1) + 100 j_file + 10 i) / 1000.
  EXPECT_NEAR(t.slice(0)[t.grid().index(1, 0)], 20 + (1000 + 200 + 10) * 1e-3, 1e-5);
  EXPECT_NEAR(t.slice(1)[t.grid().index(2, 2)], 20 + (2000 + 0 + 20) * 1e-3, 1e-5);
  EXPECT_TRUE(std::isnan(t.slice(0)[t.grid().index(3, 2)]));  // the fill, file row 0 = lat 41
  EXPECT_EQ(t.units(), "degC");
  // Nitrate: mol m-3 -> mmol m-3, missing_value at (i=0, lat 40).
  const ScalarField& n = *f->nitrate_mmolpm3;
  EXPECT_NEAR(n.slice(0)[n.grid().index(2, 1)], 4.0, 1e-9);
  EXPECT_TRUE(std::isnan(n.slice(0)[n.grid().index(0, 0)]));
  const ScalarField& p = *f->phosphate_mmolpm3;
  EXPECT_NEAR(p.slice(0)[p.grid().index(0, 0)], 0.3, 1e-7);  // j_file = 2
  EXPECT_NEAR(p.slice(0)[p.grid().index(0, 2)], 0.1, 1e-7);  // j_file = 0
  EXPECT_TRUE(f->notes.empty());
}

TEST(BgcReader, KelvinAndMillimoles) {
  const std::string path = test::TestTempDir() + "/kelvin.nc";
  SmallFile s;
  s.temp_units = "K";
  s.nutrient_units = "mmol m-3";
  WriteSmall(path, s);
  // 20 + 1.21 K is far below freezing: refused as out of range in deg C.
  absl::StatusOr<BgcFields> f = ReadBgcFields({path});
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(IngestReasonName(f.status()), "UNKNOWN_UNITS");
  EXPECT_NE(f.status().message().find("outside"), std::string::npos);
}

TEST(BgcReader, UnknownUnitsAndMissingVariables) {
  const std::string dir = test::TestTempDir();
  SmallFile s;
  s.nutrient_units = "furlongs";
  WriteSmall(dir + "/u.nc", s);
  absl::StatusOr<BgcFields> f = ReadBgcFields({dir + "/u.nc"});
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(IngestReasonName(f.status()), "UNKNOWN_UNITS");
  EXPECT_NE(f.status().message().find("furlongs"), std::string::npos);
  BgcReadOptions o;
  o.nitrate_var = "nitrate_surface";
  f = ReadBgcFields({dir + "/u.nc"}, o);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(IngestReasonName(f.status()), "MISSING_VARIABLE");
  // A currents file has none of the three.
  const std::string cur = std::string(HH_SHARED_DATA_DIR) +
                          "/cmems/cmems_mod_glo_phy-cur_anfc_1deg_5day-means_202401_global.nc";
  if (std::filesystem::exists(cur)) {
    f = ReadBgcFields({cur});
    ASSERT_FALSE(f.ok());
    EXPECT_EQ(IngestReasonName(f.status()), "MISSING_VARIABLE");
  }
  EXPECT_EQ(IngestReasonName(ReadBgcFields({dir + "/nope.nc"}).status()), "NOT_FOUND");
}

TEST(BgcReader, MissingNutrientsAreNotedAndTheGrowthFieldFallsBack) {
  const std::string path = test::TestTempDir() + "/phy_only.nc";
  SmallFile s;
  s.nutrients = false;
  WriteSmall(path, s);
  absl::StatusOr<BgcFields> f = ReadBgcFields({path});
  ASSERT_TRUE(f.ok()) << f.status();
  ASSERT_TRUE(f->temperature_c.has_value());
  EXPECT_FALSE(f->nitrate_mmolpm3.has_value());
  ASSERT_EQ(f->notes.size(), 2u);
  EXPECT_NE(f->notes[0].find("no nitrate (no3)"), std::string::npos);
  EXPECT_NE(f->notes[0].find("climatology"), std::string::npos);
  growth::GrowthFieldOptions o;
  o.species = *growth::SpeciesPreset("temperate");
  o.t_start_unix_s = kUnix;
  o.t_end_unix_s = kUnix + 86400;
  auto gf = growth::GrowthField::Build(f->temperature_c->grid(),
                                       {&*f->temperature_c, nullptr, nullptr, nullptr}, o);
  ASSERT_TRUE(gf.ok()) << gf.status();
  EXPECT_TRUE((*gf)->provenance().nutrients_from_climatology);
}

TEST(BgcReader, RealPackedMonthlyFile) {
  const std::string path = std::string(HH_SHARED_DATA_DIR) +
                           "/cmems/cmems_glo_phy_001_024_monthly_202001_south-sandwich_packed.nc";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  absl::StatusOr<BgcFields> f = ReadBgcFields({path});
  ASSERT_TRUE(f.ok()) << f.status();
  ASSERT_TRUE(f->temperature_c.has_value());
  const ScalarField& t = *f->temperature_c;
  EXPECT_EQ(t.grid().nlon, 61);
  EXPECT_EQ(t.grid().nlat, 61);
  ASSERT_EQ(t.num_times(), 1);
  EXPECT_DOUBLE_EQ(t.times_unix_s()[0], 613980.0 * 3600 - 631152000.0);  // 2020-01-16T12:00Z
  // Independent decode of the raw short at the surface, lat index 30, lon index 20.
  int nc, v;
  ASSERT_EQ(nc_open(path.c_str(), NC_NOWRITE, &nc), NC_NOERR);
  ASSERT_EQ(nc_inq_varid(nc, "thetao", &v), NC_NOERR);
  double scale = 0, offset = 0;
  nc_get_att_double(nc, v, "scale_factor", &scale);
  nc_get_att_double(nc, v, "add_offset", &offset);
  float lat0 = 0, lat_last = 0;
  int vy;
  nc_inq_varid(nc, "latitude", &vy);
  size_t first = 0, last = 60;
  nc_get_var1_float(nc, vy, &first, &lat0);
  nc_get_var1_float(nc, vy, &last, &lat_last);
  const size_t idx[4] = {0, 0, 30, 20};
  short raw = 0;
  ASSERT_EQ(nc_get_var1_short(nc, v, idx, &raw), NC_NOERR);
  nc_close(nc);
  const int j = lat0 < lat_last ? 30 : 60 - 30;
  ASSERT_NE(raw, -32767);
  EXPECT_NEAR(t.slice(0)[t.grid().index(20, j)], raw * scale + offset, 1e-5);
  // South Sandwich in January: about -1.5 .. 4 deg C everywhere with data; the islands are fill.
  int valid = 0, fill = 0;
  for (size_t c = 0; c < t.grid().size(); ++c) {
    const float x = t.slice(0)[c];
    if (std::isnan(x)) {
      ++fill;
      continue;
    }
    ++valid;
    EXPECT_GT(x, -2.5);
    EXPECT_LT(x, 6.0);
  }
  EXPECT_GT(valid, 3500);
  std::printf("real monthly thetao: %d nodes with data, %d fill\n", valid, fill);
  EXPECT_FALSE(f->nitrate_mmolpm3.has_value());
  EXPECT_NE(f->notes.back().find("phosphate"), std::string::npos);
}

TEST(BgcReader, ReadsTheSyntheticOceansFilesBack) {
  const std::string dir = test::TestTempDir();
  SynthBgcOptions o;
  o.lon0_deg = -20;
  o.lon1_deg = -10;
  o.lat0_deg = 15;
  o.lat1_deg = 25;
  o.steps = 3;
  o.upwelling_zones = 2;
  o.land_mask.assign(41 * 41, 0);
  o.land_mask[0] = 1;
  absl::StatusOr<SynthBgc> s = SynthesizeBgc(o);
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_TRUE(WriteCmemsBgcFiles(*s, dir + "/phy.nc", dir + "/bgc.nc", "test").ok());
  absl::StatusOr<BgcFields> f = ReadBgcFields({dir + "/phy.nc", dir + "/bgc.nc"});
  ASSERT_TRUE(f.ok()) << f.status();
  ASSERT_TRUE(f->temperature_c && f->nitrate_mmolpm3 && f->phosphate_mmolpm3);
  EXPECT_TRUE(f->notes.empty());
  const ScalarField& t = *f->temperature_c;
  ASSERT_TRUE(t.grid().SameNodes(s->temperature_c.grid(), 1e-5));
  ASSERT_EQ(t.times_unix_s(), s->temperature_c.times_unix_s());
  // Mid-month times: 2024-01-16T12Z, 2024-02-15T12Z, 2024-03-16T12Z.
  EXPECT_DOUBLE_EQ(t.times_unix_s()[0], 1705406400);
  EXPECT_DOUBLE_EQ(t.times_unix_s()[1], 1707998400);
  for (int k = 0; k < 3; ++k) {
    for (size_t c = 0; c < t.grid().size(); ++c) {
      const float a = t.slice(k)[c], b = s->temperature_c.slice(k)[c];
      if (c == 0) {
        EXPECT_TRUE(std::isnan(a));
        EXPECT_TRUE(std::isnan(f->nitrate_mmolpm3->slice(k)[c]));
        continue;
      }
      ASSERT_NEAR(a, b, 0.5 * 0.000732444226741791 + 1e-5) << k << " " << c;  // packing
      ASSERT_EQ(f->nitrate_mmolpm3->slice(k)[c], s->nitrate_mmolpm3.slice(k)[c]);
      ASSERT_EQ(f->phosphate_mmolpm3->slice(k)[c], s->phosphate_mmolpm3.slice(k)[c]);
    }
  }
  // Plausible: an upwelling centre is rich (January: half its peak season strength, less 10 %
  // noise), the subtropical background poor.
  const UpwellingZone& z = s->zones[0];
  const double centre = f->nitrate_mmolpm3->Sample(z.lon_deg, z.lat_deg, t.times_unix_s()[0]);
  EXPECT_GT(centre, growth::ClimatologyNitrateMmolPm3(z.lat_deg) + 0.35 * z.nitrate_mmolpm3);
  double min_no3 = 1e9;
  for (size_t c = 1; c < t.grid().size(); ++c) {
    min_no3 = std::min<double>(min_no3, f->nitrate_mmolpm3->slice(0)[c]);
  }
  EXPECT_LT(min_no3, 1.0);
  EXPECT_GT(t.Sample(-15, 20, t.times_unix_s()[0]), 18);
  EXPECT_LT(t.Sample(-15, 20, t.times_unix_s()[0]), 28);
}

TEST(BgcReader, ReadsWriteSyntheticBgcsDirectory) {
  const std::string dir = test::TestTempDir();
  SynthBgcOptions o;
  o.steps = 3;
  auto rel = WriteSyntheticBgc(o, dir);
  ASSERT_TRUE(rel.ok()) << rel.status();
  ASSERT_EQ(rel->size(), 6u);
  EXPECT_EQ((*rel)[0], "bgc/cmems_synth_phy_202401.nc");
  EXPECT_EQ((*rel)[5], "bgc/cmems_synth_bgc_202403.nc");
  std::vector<std::string> paths;
  for (const std::string& r : *rel) paths.push_back(dir + "/" + r);
  auto f = ReadBgcFields(paths);
  ASSERT_TRUE(f.ok()) << f.status();
  const SynthBgc s = *SynthesizeBgc(o);
  ASSERT_EQ(f->nitrate_mmolpm3->times_unix_s(), s.nitrate_mmolpm3.times_unix_s());
  ASSERT_EQ(f->temperature_c->num_times(), 3);
  for (int k = 0; k < 3; ++k) {
    for (size_t c = 0; c < s.nitrate_mmolpm3.grid().size(); ++c) {
      ASSERT_EQ(f->nitrate_mmolpm3->slice(k)[c], s.nitrate_mmolpm3.slice(k)[c]);
      ASSERT_NEAR(f->temperature_c->slice(k)[c], s.temperature_c.slice(k)[c], 4e-4);
    }
  }
}

TEST(BgcReader, DailyFilesConcatenateAndDuplicatesAreRefused) {
  const std::string dir = test::TestTempDir();
  SynthBgcOptions o;
  o.monthly = false;
  o.steps = 2;
  auto a = SynthesizeBgc(o);
  o.start_unix_s += 2 * 86400;
  auto b = SynthesizeBgc(o);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE(WriteCmemsBgcFiles(*a, dir + "/phy1.nc", dir + "/bgc1.nc", "a").ok());
  ASSERT_TRUE(WriteCmemsBgcFiles(*b, dir + "/phy2.nc", dir + "/bgc2.nc", "b").ok());
  auto f = ReadBgcFields({dir + "/bgc2.nc", dir + "/phy2.nc", dir + "/bgc1.nc", dir + "/phy1.nc"});
  ASSERT_TRUE(f.ok()) << f.status();
  ASSERT_EQ(f->nitrate_mmolpm3->num_times(), 4);
  EXPECT_DOUBLE_EQ(f->nitrate_mmolpm3->times_unix_s()[0], 1704067200 + 43200);
  EXPECT_DOUBLE_EQ(f->nitrate_mmolpm3->times_unix_s()[3], 1704067200 + 3 * 86400 + 43200);
  auto dup = ReadBgcFields({dir + "/bgc1.nc", dir + "/bgc1.nc"});
  ASSERT_FALSE(dup.ok());
  EXPECT_EQ(IngestReasonName(dup.status()), "DUPLICATE_TIME");
}

}  // namespace
}  // namespace hh::ingest
