// ReadBathymetry on small hand-made NetCDF files (C API): sign conventions, GEBCO-like and
// generic CF layouts, axis order/direction, longitude handling, fill values and error cases.
#include <netcdf.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/ingest/bathy/bathymetry.h"
#include "tests/temp_dir.h"

namespace hh {
namespace {

using ::testing::HasSubstr;

#define NC_OK(expr)                                                      \
  do {                                                                   \
    const int nc_rc_ = (expr);                                           \
    ASSERT_EQ(nc_rc_, NC_NOERR) << #expr << ": " << nc_strerror(nc_rc_); \
  } while (0)

struct Spec {
  std::string var = "elevation";
  nc_type type = NC_FLOAT;
  std::string lat_name = "lat";
  std::string lon_name = "lon";
  nc_type coord_type = NC_DOUBLE;
  bool lat_first = true;
  std::vector<double> lat = {10, 11, 12};
  std::vector<double> lon = {-20, -19, -18, -17};
  std::optional<std::string> standard_name, positive, units = "m";
  std::optional<std::string> lat_units, lon_units;
  std::optional<double> fill, scale, offset;
  std::vector<double> data;  // file order
};

std::string TempPath(const std::string& suffix) { return test::TestTempDir() + "/" + suffix; }

void PutText(int ncid, int varid, const char* name, const std::string& value) {
  NC_OK(nc_put_att_text(ncid, varid, name, value.size(), value.c_str()));
}

void Write(const Spec& s, const std::string& path) {
  int ncid = -1;
  NC_OK(nc_create(path.c_str(), NC_CLOBBER, &ncid));
  int ydim = -1, xdim = -1, yv = -1, xv = -1, v = -1;
  NC_OK(nc_def_dim(ncid, s.lat_name.c_str(), s.lat.size(), &ydim));
  NC_OK(nc_def_dim(ncid, s.lon_name.c_str(), s.lon.size(), &xdim));
  NC_OK(nc_def_var(ncid, s.lat_name.c_str(), s.coord_type, 1, &ydim, &yv));
  NC_OK(nc_def_var(ncid, s.lon_name.c_str(), s.coord_type, 1, &xdim, &xv));
  if (s.lat_units) PutText(ncid, yv, "units", *s.lat_units);
  if (s.lon_units) PutText(ncid, xv, "units", *s.lon_units);
  const int dims[2] = {s.lat_first ? ydim : xdim, s.lat_first ? xdim : ydim};
  NC_OK(nc_def_var(ncid, s.var.c_str(), s.type, 2, dims, &v));
  if (s.standard_name) PutText(ncid, v, "standard_name", *s.standard_name);
  if (s.positive) PutText(ncid, v, "positive", *s.positive);
  if (s.units) PutText(ncid, v, "units", *s.units);
  if (s.fill) {
    if (s.type == NC_SHORT) {
      const short f = static_cast<short>(*s.fill);
      NC_OK(nc_put_att_short(ncid, v, "_FillValue", NC_SHORT, 1, &f));
    } else {
      const float f = static_cast<float>(*s.fill);
      NC_OK(nc_put_att_float(ncid, v, "_FillValue", NC_FLOAT, 1, &f));
    }
  }
  if (s.scale) NC_OK(nc_put_att_double(ncid, v, "scale_factor", NC_DOUBLE, 1, &*s.scale));
  if (s.offset) NC_OK(nc_put_att_double(ncid, v, "add_offset", NC_DOUBLE, 1, &*s.offset));
  NC_OK(nc_enddef(ncid));
  NC_OK(nc_put_var_double(ncid, yv, s.lat.data()));
  NC_OK(nc_put_var_double(ncid, xv, s.lon.data()));
  std::vector<double> data = s.data;
  if (data.empty()) data.assign(s.lat.size() * s.lon.size(), -1000.0);
  ASSERT_EQ(data.size(), s.lat.size() * s.lon.size());
  NC_OK(nc_put_var_double(ncid, v, data.data()));
  NC_OK(nc_close(ncid));
}

absl::StatusOr<Bathymetry> WriteAndRead(const Spec& s) {
  const std::string path = TempPath("b.nc");
  Write(s, path);
  return ReadBathymetry(path);
}

// 3 x 4 file data: value = 100*j + i + 1 (j = file row, i = file column).
std::vector<double> Ramp(double sign = 1) {
  std::vector<double> d;
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 4; ++i) d.push_back(sign * (100 * j + i + 1));
  }
  return d;
}

TEST(BathyReaderTest, DepthWithPositiveDownIsNegated) {
  Spec s;
  s.var = "depth";
  s.positive = "down";
  s.data = Ramp();
  s.data[5] = -12;  // a land node in a depth file
  absl::StatusOr<Bathymetry> b = WriteAndRead(s);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_FLOAT_EQ(b->elevation_m[b->grid.index(0, 0)], -1);
  EXPECT_FLOAT_EQ(b->elevation_m[b->grid.index(3, 2)], -204);
  EXPECT_FLOAT_EQ(b->elevation_m[b->grid.index(1, 1)], 12);
  EXPECT_THAT(b->sign_convention_note, HasSubstr("positive down"));
  EXPECT_THAT(b->sign_convention_note, HasSubstr("positive=\"down\""));
  EXPECT_THAT(b->source, HasSubstr(":depth"));
}

TEST(BathyReaderTest, PositiveAttributeUpWinsOverDepthName) {
  Spec s;
  s.var = "depth";
  s.positive = "up";
  s.data = Ramp();  // all positive: the data rule alone would say "down"
  absl::StatusOr<Bathymetry> b = WriteAndRead(s);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_FLOAT_EQ(b->elevation_m[b->grid.index(2, 1)], 103);
  EXPECT_THAT(b->sign_convention_note, HasSubstr("positive up"));
}

TEST(BathyReaderTest, SeaFloorDepthStandardNameIsPositiveDown) {
  Spec s;
  s.var = "bottom";  // not a known name: found through its standard_name
  s.standard_name = "sea_floor_depth_below_sea_level";
  s.data = Ramp();
  absl::StatusOr<Bathymetry> b = WriteAndRead(s);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_FLOAT_EQ(b->elevation_m[b->grid.index(1, 0)], -2);
  EXPECT_THAT(b->sign_convention_note, HasSubstr("standard_name sea_floor_depth_below_sea_level"));
  EXPECT_THAT(b->source, HasSubstr(":bottom"));
}

TEST(BathyReaderTest, HeightStandardNameIsPositiveUp) {
  Spec s;
  s.var = "h";
  s.standard_name = "height_above_reference_ellipsoid";
  s.data = Ramp(-1);
  absl::StatusOr<Bathymetry> b = WriteAndRead(s);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_FLOAT_EQ(b->elevation_m[b->grid.index(1, 0)], -2);
  EXPECT_THAT(b->sign_convention_note, HasSubstr("positive up"));
}

TEST(BathyReaderTest, GebcoLikeShortElevationNorthToSouth) {
  Spec s;  // GEBCO: int16 `elevation(lat, lon)`, here with latitudes stored north to south
  s.type = NC_SHORT;
  s.lat = {12, 11, 10};
  s.data = Ramp(-1);
  s.data[0] = 35;  // file row 0 is the northernmost
  absl::StatusOr<Bathymetry> b = WriteAndRead(s);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_DOUBLE_EQ(b->grid.lat0_deg, 10);
  EXPECT_DOUBLE_EQ(b->grid.dlat_deg, 1);
  EXPECT_FLOAT_EQ(b->elevation_m[b->grid.index(0, 2)], 35);
  EXPECT_FLOAT_EQ(b->elevation_m[b->grid.index(3, 0)], -204);  // file row 2 is now south
  EXPECT_THAT(b->sign_convention_note, HasSubstr("variable name 'elevation'"));
}

TEST(BathyReaderTest, DepthNameWithoutAttributesUsesTheDataRule) {
  Spec s;
  s.var = "depth";
  s.units.reset();
  s.data = Ramp();
  s.data[0] = -30;  // 11 of 12 positive: depths
  absl::StatusOr<Bathymetry> b = WriteAndRead(s);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_FLOAT_EQ(b->elevation_m[0], 30);
  EXPECT_FLOAT_EQ(b->elevation_m[1], -2);
  EXPECT_THAT(b->sign_convention_note, HasSubstr("positive down"));
  EXPECT_THAT(b->sign_convention_note, HasSubstr("11 of 12"));

  s.var = "bathymetry";
  s.data = Ramp(-1);  // mostly negative: already elevation
  b = WriteAndRead(s);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_FLOAT_EQ(b->elevation_m[1], -2);
  EXPECT_THAT(b->sign_convention_note, HasSubstr("positive up"));
  EXPECT_THAT(b->sign_convention_note, HasSubstr("0 of 12"));
}

TEST(BathyReaderTest, LonLatDimensionOrderIsTransposed) {
  Spec s;
  s.var = "z";
  s.lat_first = false;
  s.lon_name = "x";  // GMT style: found through the degree units
  s.lat_name = "y";
  s.lon_units = "degrees_east";
  s.lat_units = "degrees_north";
  // File order (lon, lat): value = 10*i + j.
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 3; ++j) s.data.push_back(-(10 * i + j));
  }
  absl::StatusOr<Bathymetry> b = WriteAndRead(s);
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(b->grid.nlon, 4);
  ASSERT_EQ(b->grid.nlat, 3);
  EXPECT_FLOAT_EQ(b->elevation_m[b->grid.index(3, 1)], -31);
  EXPECT_FLOAT_EQ(b->elevation_m[b->grid.index(1, 2)], -12);
}

TEST(BathyReaderTest, LongitudesEastOf180AreShiftedAndDatelineUnwrapped) {
  Spec s;
  s.lon = {231, 232, 233, 234};
  absl::StatusOr<Bathymetry> b = WriteAndRead(s);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_DOUBLE_EQ(b->grid.lon0_deg, -129);
  EXPECT_DOUBLE_EQ(b->grid.dlon_deg, 1);

  s.lon = {178, 179, -180, -179};
  b = WriteAndRead(s);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_DOUBLE_EQ(b->grid.lon0_deg, 178);
  EXPECT_DOUBLE_EQ(b->grid.lon_max_deg(), 181);

  s.lon = {-179, -180, 179, 178};  // east to west across the dateline: reversed
  s.data = Ramp(-1);
  b = WriteAndRead(s);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_DOUBLE_EQ(b->grid.lon0_deg, 178);
  EXPECT_FLOAT_EQ(b->elevation_m[b->grid.index(0, 0)], -4);
}

TEST(BathyReaderTest, FillScaleAndOffset) {
  Spec s;
  s.type = NC_SHORT;
  s.fill = -32767;
  s.scale = 0.5;
  s.offset = -100;
  s.data = Ramp();
  s.data[2] = -32767;
  absl::StatusOr<Bathymetry> b = WriteAndRead(s);
  ASSERT_TRUE(b.ok()) << b.status();
  // The writer stores raw shorts: value = raw*0.5 - 100.
  EXPECT_FLOAT_EQ(b->elevation_m[0], 1 * 0.5 - 100);
  EXPECT_FLOAT_EQ(b->elevation_m[11], 204 * 0.5 - 100);
  EXPECT_TRUE(std::isnan(b->elevation_m[2]));
}

TEST(BathyReaderTest, FloatCoordinatesWithRoundingAreRegular) {
  Spec s;
  s.coord_type = NC_FLOAT;
  s.lon = {-126.763, -126.6797, -126.5964, -126.513};  // RTOFS-style float32 values
  absl::StatusOr<Bathymetry> b = WriteAndRead(s);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_NEAR(b->grid.dlon_deg, 0.08333, 1e-5);
}

TEST(BathyReaderTest, NonRegularCoordinatesFail) {
  Spec s;
  s.lon = {-20, -19, -17.9, -17};
  absl::StatusOr<Bathymetry> b = WriteAndRead(s);
  EXPECT_EQ(b.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(b.status().message(), HasSubstr("not regularly spaced"));
  EXPECT_THAT(b.status().message(), HasSubstr("'lon'"));

  s.lon = {-20, -19, -18, -17};
  s.lat = {10, 11, 11.5};
  b = WriteAndRead(s);
  EXPECT_THAT(b.status().message(), HasSubstr("'lat'"));
}

TEST(BathyReaderTest, MissingVariableFails) {
  Spec s;
  s.var = "temperature";
  absl::StatusOr<Bathymetry> b = WriteAndRead(s);
  EXPECT_EQ(b.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(b.status().message(), HasSubstr("no 2-D elevation or depth variable"));
}

TEST(BathyReaderTest, DimensionsThatAreNotLatLonFail) {
  Spec s;
  s.lat_name = "row";
  s.lon_name = "col";
  absl::StatusOr<Bathymetry> b = WriteAndRead(s);
  EXPECT_EQ(b.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(b.status().message(), HasSubstr("not one latitude and one longitude"));
}

TEST(BathyReaderTest, ProjectedXYInMetresFail) {
  Spec s;
  // Move-assigned strings: GCC 12 reports a false -Wrestrict for short literal assignments here.
  s.lon_name = std::string("x");
  s.lat_name = std::string("y");
  s.lon_units = std::string("m");
  s.lat_units = std::string("m");
  absl::StatusOr<Bathymetry> b = WriteAndRead(s);
  EXPECT_EQ(b.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(b.status().message(), HasSubstr("not one latitude and one longitude"));
}

TEST(BathyReaderTest, SpacingToleranceIsOneThousandthOfACell) {
  Spec s;
  s.lon = {0, 1, 2.0005, 3};  // one node off by 5e-4 of a cell: accepted
  absl::StatusOr<Bathymetry> b = WriteAndRead(s);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_DOUBLE_EQ(b->grid.dlon_deg, 1);
  s.lon = {0, 1, 2.002, 3};  // off by 2e-3 of a cell: rejected
  b = WriteAndRead(s);
  EXPECT_THAT(b.status().message(), HasSubstr("not regularly spaced"));
}

TEST(BathyReaderTest, MissingFileFails) {
  absl::StatusOr<Bathymetry> b = ReadBathymetry(TempPath("does_not_exist.nc"));
  EXPECT_EQ(b.status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace hh
