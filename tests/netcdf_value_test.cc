// Value-function NetCDF files (netcdf_value.h): round trips (reach, maximize, planar), the
// time-to-reach variable, a CF header, and errors.
#include "server/ingest/netcdf/netcdf_value.h"

#include <netcdf.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/hj/value_function.h"
#include "tests/nc_test_util.h"
#include "tests/temp_dir.h"

namespace hh {
namespace {

using ::testing::HasSubstr;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z

// A per-test file name under the test temp dir.
std::string TempPath(const std::string& suffix) { return test::TestTempDir() + "/" + suffix; }

using test::GlobalText;

// ---- Value files ----

ValueFunction TestValueFunction(const std::string& kind = "reach") {
  absl::StatusOr<LonLatGrid> g = LonLatGrid::Create(-10, 40, 0.5, 0.25, 4, 3);
  EXPECT_TRUE(g.ok());
  const std::vector<double> times = {kT0, kT0 + 1800, kT0 + 3600};
  const size_t n = g->size();
  std::vector<uint8_t> obstacle(n, 0);
  obstacle[g->index(2, 1)] = 1;
  obstacle[g->index(3, 2)] = 1;
  std::vector<float> values(times.size() * n);
  for (size_t k = 0; k < times.size(); ++k) {
    for (size_t q = 0; q < n; ++q) {
      // Consistent with J >= t - t_end: time to reach is 450 s per node index (plus 1/8 s).
      values[k * n + q] =
          obstacle[q]
              ? static_cast<float>(kInf)
              : static_cast<float>(times[k] - times.back() + 450.0 * q + (q % 2 ? 0.125 : 0.0));
    }
  }
  ValueMeta meta;
  meta.kind = kind;
  meta.objective = kind == "reach" ? Objective::kMinimize : Objective::kMaximize;
  meta.target = {-9.0, 40.25, 5000.0};
  meta.u_max_mps = 1.5;
  meta.spatial_scheme = "eno2";
  meta.time_scheme = "tvd-rk2";
  meta.cfl = 0.8;
  meta.forecast_id = "synthetic-2024";
  meta.created_unix_s = kT0 - 86400;
  meta.discount_tau_s = kInf;
  return ValueFunction(*g, times, std::move(values), std::move(obstacle), meta);
}

TEST(ValueNetcdfTest, RoundTrip) {
  const ValueFunction vf = TestValueFunction();
  const std::string path = TempPath("value.nc");
  const absl::Status w = WriteValueNetcdf(vf, path);
  ASSERT_TRUE(w.ok()) << w;
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  absl::StatusOr<ValueFunction> back = ReadValueNetcdf(path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->grid().SameNodes(vf.grid()));
  EXPECT_EQ(back->grid().metric, vf.grid().metric);
  EXPECT_EQ(back->times_unix_s(), vf.times_unix_s());
  EXPECT_TRUE(std::ranges::equal(back->obstacle(), vf.obstacle()));
  ASSERT_EQ(back->values().size(), vf.values().size());
  for (size_t q = 0; q < vf.values().size(); ++q) {
    EXPECT_EQ(back->values()[q], vf.values()[q]) << q;  // +inf == +inf on obstacles
  }
  const ValueMeta& m = back->meta();
  EXPECT_EQ(m.kind, "reach");
  EXPECT_EQ(m.objective, Objective::kMinimize);
  EXPECT_EQ(m.target.lon_deg, -9.0);
  EXPECT_EQ(m.target.lat_deg, 40.25);
  EXPECT_EQ(m.target.radius_m, 5000.0);
  EXPECT_EQ(m.u_max_mps, 1.5);
  EXPECT_EQ(m.spatial_scheme, "eno2");
  EXPECT_EQ(m.time_scheme, "tvd-rk2");
  EXPECT_EQ(m.cfl, 0.8);
  EXPECT_EQ(m.forecast_id, "synthetic-2024");
  EXPECT_EQ(m.created_unix_s, kT0 - 86400);
  EXPECT_EQ(m.discount_tau_s, kInf);
  EXPECT_EQ(GlobalText(path, "start_time"), "2024-01-01T00:00:00Z");
  EXPECT_EQ(GlobalText(path, "end_time"), "2024-01-01T01:00:00Z");
  EXPECT_EQ(GlobalText(path, "objective"), "minimize");
  // Queries agree.
  EXPECT_DOUBLE_EQ(back->ValueAt(-9.7, 40.3, kT0 + 900), vf.ValueAt(-9.7, 40.3, kT0 + 900));
}

TEST(ValueNetcdfTest, RoundTripMaximizeAndPlanar) {
  ValueFunction base = TestValueFunction("running-cost");
  LonLatGrid planar = base.grid();
  planar.metric = Metric::kPlanar;
  ValueMeta meta = base.meta();
  meta.discount_tau_s = 6 * 3600.0;
  meta.forecast_id.clear();
  meta.steady_currents = true;
  const ValueFunction vf(
      planar, base.times_unix_s(), std::vector<float>(base.values().begin(), base.values().end()),
      std::vector<uint8_t>(base.obstacle().begin(), base.obstacle().end()), meta);
  const std::string path = TempPath("value.nc");
  ASSERT_TRUE(WriteValueNetcdf(vf, path).ok());
  absl::StatusOr<ValueFunction> back = ReadValueNetcdf(path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->grid().metric, Metric::kPlanar);
  EXPECT_EQ(back->meta().kind, "running-cost");
  EXPECT_EQ(back->meta().objective, Objective::kMaximize);
  EXPECT_EQ(back->meta().discount_tau_s, 6 * 3600.0);
  EXPECT_EQ(back->meta().forecast_id, "");
  EXPECT_TRUE(back->meta().steady_currents);
  EXPECT_EQ(GlobalText(path, "steady_currents"), "true");
  EXPECT_TRUE(std::ranges::equal(back->values(), vf.values()));
}

std::vector<float> ReadFloatVar(const std::string& path, const char* name, size_t size) {
  std::vector<float> out(size, -12345.0f);
  int ncid = -1, varid = -1;
  EXPECT_EQ(nc_open(path.c_str(), NC_NOWRITE, &ncid), NC_NOERR);
  EXPECT_EQ(nc_inq_varid(ncid, name, &varid), NC_NOERR);
  EXPECT_EQ(nc_get_var_float(ncid, varid, out.data()), NC_NOERR);
  nc_close(ncid);
  return out;
}

TEST(ValueNetcdfTest, TimeToReachVariable) {
  const ValueFunction vf = TestValueFunction();
  const std::string path = TempPath("value.nc");
  ASSERT_TRUE(WriteValueNetcdf(vf, path).ok());
  const size_t n = vf.grid().size();
  const std::vector<float> ttr = ReadFloatVar(path, "ttr_s", vf.values().size());
  const std::vector<float> value = ReadFloatVar(path, "value", vf.values().size());
  int reachable = 0, unreachable = 0;
  for (int k = 0; k < vf.num_slices(); ++k) {
    for (size_t q = 0; q < n; ++q) {
      const float j = vf.slice(k)[q];
      const float got = ttr[k * n + q];
      if (vf.obstacle()[q]) {
        EXPECT_TRUE(std::isnan(value[k * n + q])) << "obstacle value must be the fill (NaN)";
        EXPECT_TRUE(std::isnan(got));
      } else if (j > 0) {
        EXPECT_TRUE(std::isnan(got)) << k << " " << q;
        ++unreachable;
      } else {
        EXPECT_FLOAT_EQ(got, vf.t_end() + j - vf.times_unix_s()[k]) << k << " " << q;
        EXPECT_GE(got, 0);
        ++reachable;
      }
    }
  }
  EXPECT_GT(reachable, 0);
  EXPECT_GT(unreachable, 0);

  // Other kinds have no time-to-reach: all NaN.
  ASSERT_TRUE(WriteValueNetcdf(TestValueFunction("running-cost"), path).ok());
  for (float t : ReadFloatVar(path, "ttr_s", vf.values().size())) EXPECT_TRUE(std::isnan(t));
}

TEST(ValueNetcdfTest, HeaderIsCf) {
  if (std::system("command -v ncdump >/dev/null 2>&1") != 0) GTEST_SKIP() << "no ncdump";
  const std::string path = TempPath("value.nc");
  ASSERT_TRUE(WriteValueNetcdf(TestValueFunction(), path).ok());
  std::string header;
  FILE* p = popen(("ncdump -h '" + path + "'").c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[4096];
  size_t got;
  while ((got = fread(buf, 1, sizeof(buf), p)) > 0) header.append(buf, got);
  ASSERT_EQ(pclose(p), 0) << header;
  for (const char* want : {
           "time = UNLIMITED ; // (3 currently)",
           "lat = 3 ;",
           "lon = 4 ;",
           "double time(time) ;",
           "time:units = \"seconds since 1970-01-01 00:00:00\" ;",
           "time:calendar = \"standard\" ;",
           "time:axis = \"T\" ;",
           "lat:units = \"degrees_north\" ;",
           "lat:standard_name = \"latitude\" ;",
           "lon:units = \"degrees_east\" ;",
           "lon:standard_name = \"longitude\" ;",
           "float value(time, lat, lon) ;",
           "value:_FillValue = NaNf ;",
           "value:units = \"s\" ;",
           "float ttr_s(time, lat, lon) ;",
           "ttr_s:_FillValue = NaNf ;",
           "byte obstacle(lat, lon) ;",
           "obstacle:flag_values = 0b, 1b ;",
           "obstacle:flag_meanings = \"water obstacle\" ;",
           ":Conventions = \"CF-1.8\" ;",
           ":kind = \"reach\" ;",
           ":objective = \"minimize\" ;",
           ":start_time = \"2024-01-01T00:00:00Z\" ;",
           ":end_time = \"2024-01-01T01:00:00Z\" ;",
           ":horizon_s = 3600. ;",
           ":creation_time = \"2023-12-31T00:00:00Z\" ;",
       }) {
    EXPECT_THAT(header, HasSubstr(want));
  }
}

TEST(ValueNetcdfTest, Errors) {
  const std::string missing = TempPath("missing.nc");
  absl::StatusOr<ValueFunction> r = ReadValueNetcdf(missing);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kNotFound);

  const std::string text = TempPath("text.nc");
  std::ofstream(text) << "hello\n";
  r = ReadValueNetcdf(text);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), text + " is not a NetCDF file");

  // A currents file is NetCDF but not a value file.
  const std::string currents = TempPath("currents.nc");
  const LonLatGrid g = *LonLatGrid::FromBounds(-10, -7, 40, 42, 7, 5);
  ASSERT_TRUE(WriteCfCurrents(*SampleFlow(UniformFlow(0.1, 0), g, {kT0}), currents).ok());
  r = ReadValueNetcdf(currents);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(), HasSubstr("not a value file (no 'value' variable)"));

  EXPECT_FALSE(WriteValueNetcdf(ValueFunction(), TempPath("empty.nc")).ok());
  const absl::Status w = WriteValueNetcdf(TestValueFunction(), TempPath("no_such_dir/v.nc"));
  EXPECT_FALSE(w.ok());
  EXPECT_THAT(w.message(), HasSubstr("no_such_dir/v.nc"));
}

}  // namespace
}  // namespace hh
