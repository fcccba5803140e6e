// The CF currents reader and writer (netcdf_currents.h): round trips, land as NaN, CF variants
// written by hand through the NetCDF C API (missing values, variable names, longitudes, float
// coordinates), rejected units, variables, grids and files, and files concatenated along time.
#include "server/ingest/netcdf/netcdf_currents.h"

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
#include "server/ingest/errors.h"
#include "server/ingest/reader.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"
#include "tests/nc_test_util.h"
#include "tests/temp_dir.h"

namespace hh {
namespace {

using ::testing::HasSubstr;

constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z

#define NC_OK(expr)                                                      \
  do {                                                                   \
    const int nc_rc_ = (expr);                                           \
    ASSERT_EQ(nc_rc_, NC_NOERR) << #expr << ": " << nc_strerror(nc_rc_); \
  } while (0)

// A per-test file name under the test temp dir.
std::string TempPath(const std::string& suffix) { return test::TestTempDir() + "/" + suffix; }

// ---- Hand-made files through the NetCDF C API ----

struct RawVar {
  explicit RawVar(std::string n) : name(std::move(n)) {}
  std::string name;  // empty: not written
  nc_type type = NC_FLOAT;
  std::optional<std::string> units = "m s-1";
  std::string standard_name;
  std::optional<double> fill, missing, scale, offset;
  std::vector<double> data;  // raw values in (time, [depth,] lat, lon) file order; empty: 0.1
};

struct RawSpec {
  std::vector<double> lat = {40, 41, 42};
  std::vector<double> lon = {-10, -9, -8, -7};
  std::vector<double> time = {0, 3600};
  nc_type time_type = NC_DOUBLE;
  std::string time_units = "seconds since 2024-01-01 00:00:00";
  nc_type coord_type = NC_DOUBLE;  // of lat and lon
  std::string lat_name = "lat";
  std::string lon_name = "lon";
  int ndepth = 0;  // 0: no depth dimension
  RawVar u{"u"};
  RawVar v{"v"};
};

void PutVar(int ncid, const std::vector<int>& dims, const RawVar& rv, size_t size) {
  int varid = -1;
  NC_OK(nc_def_var(ncid, rv.name.c_str(), rv.type, static_cast<int>(dims.size()), dims.data(),
                   &varid));
  if (rv.units) {
    NC_OK(nc_put_att_text(ncid, varid, "units", rv.units->size(), rv.units->c_str()));
  }
  if (!rv.standard_name.empty()) {
    NC_OK(nc_put_att_text(ncid, varid, "standard_name", rv.standard_name.size(),
                          rv.standard_name.c_str()));
  }
  if (rv.fill) NC_OK(nc_put_att_double(ncid, varid, "_FillValue", rv.type, 1, &*rv.fill));
  if (rv.missing) NC_OK(nc_put_att_double(ncid, varid, "missing_value", rv.type, 1, &*rv.missing));
  if (rv.scale) NC_OK(nc_put_att_double(ncid, varid, "scale_factor", NC_DOUBLE, 1, &*rv.scale));
  if (rv.offset) NC_OK(nc_put_att_double(ncid, varid, "add_offset", NC_DOUBLE, 1, &*rv.offset));
  std::vector<double> data = rv.data;
  if (data.empty()) data.assign(size, 0.1);
  ASSERT_EQ(data.size(), size) << rv.name;
  NC_OK(nc_enddef(ncid));
  NC_OK(nc_put_var_double(ncid, varid, data.data()));
  NC_OK(nc_redef(ncid));
}

void WriteRaw(const std::string& path, const RawSpec& s) {
  int ncid = -1;
  NC_OK(nc_create(path.c_str(), NC_CLOBBER | NC_NETCDF4, &ncid));
  int tdim, ddim = -1, ydim, xdim, tvar, yvar, xvar;
  NC_OK(nc_def_dim(ncid, "time", s.time.size(), &tdim));
  if (s.ndepth > 0) NC_OK(nc_def_dim(ncid, "depth", s.ndepth, &ddim));
  NC_OK(nc_def_dim(ncid, s.lat_name.c_str(), s.lat.size(), &ydim));
  NC_OK(nc_def_dim(ncid, s.lon_name.c_str(), s.lon.size(), &xdim));
  NC_OK(nc_def_var(ncid, "time", s.time_type, 1, &tdim, &tvar));
  NC_OK(nc_put_att_text(ncid, tvar, "units", s.time_units.size(), s.time_units.c_str()));
  NC_OK(nc_def_var(ncid, s.lat_name.c_str(), s.coord_type, 1, &ydim, &yvar));
  NC_OK(nc_def_var(ncid, s.lon_name.c_str(), s.coord_type, 1, &xdim, &xvar));
  if (s.ndepth > 0) {
    int dvar;
    NC_OK(nc_def_var(ncid, "depth", NC_DOUBLE, 1, &ddim, &dvar));
    NC_OK(nc_put_att_text(ncid, dvar, "units", 1, "m"));
  }
  NC_OK(nc_enddef(ncid));
  NC_OK(nc_put_var_double(ncid, tvar, s.time.data()));
  NC_OK(nc_put_var_double(ncid, yvar, s.lat.data()));
  NC_OK(nc_put_var_double(ncid, xvar, s.lon.data()));
  NC_OK(nc_redef(ncid));
  std::vector<int> dims = {tdim, ydim, xdim};
  if (s.ndepth > 0) dims.insert(dims.begin() + 1, ddim);
  const size_t size = s.time.size() * std::max(s.ndepth, 1) * s.lat.size() * s.lon.size();
  for (const RawVar* rv : {&s.u, &s.v}) {
    if (!rv->name.empty()) PutVar(ncid, dims, *rv, size);
  }
  NC_OK(nc_close(ncid));
}

using test::GlobalText;

// ---- Synthetic flows ----

LonLatGrid TestGrid() {
  absl::StatusOr<LonLatGrid> g = LonLatGrid::FromBounds(-10, -7, 40, 42, 7, 5);
  EXPECT_TRUE(g.ok()) << g.status();
  return *g;
}

// A rotation flow with two land nodes, each NaN at a single time step (the second, if any, for
// node (0, 0); the first for node (3, 2)).
FlowField FlowWithLand(const std::vector<double>& times) {
  const LonLatGrid g = TestGrid();
  absl::StatusOr<FlowField> sampled = SampleFlow(RigidRotationFlow(-8.5, 41, 1e-5), g, times);
  EXPECT_TRUE(sampled.ok()) << sampled.status();
  const size_t n = g.size();
  std::vector<float> u, v;
  for (int k = 0; k < sampled->num_times(); ++k) {
    u.insert(u.end(), sampled->u_slice(k), sampled->u_slice(k) + n);
    v.insert(v.end(), sampled->v_slice(k), sampled->v_slice(k) + n);
  }
  const size_t last = times.size() - 1;
  u[std::min<size_t>(1, last) * n + g.index(0, 0)] = kNanF;
  v[0 * n + g.index(3, 2)] = kNanF;
  absl::StatusOr<FlowField> f = FlowField::Create(g, times, std::move(u), std::move(v), "synth");
  EXPECT_TRUE(f.ok()) << f.status();
  return *std::move(f);
}

void ExpectSameFlow(const FlowField& a, const FlowField& b) {
  EXPECT_TRUE(a.grid().SameNodes(b.grid()));
  EXPECT_EQ(a.grid().nlon, b.grid().nlon);
  EXPECT_EQ(a.grid().nlat, b.grid().nlat);
  EXPECT_EQ(a.times_unix_s(), b.times_unix_s());
  EXPECT_EQ(a.land_mask(), b.land_mask());
  ASSERT_EQ(a.num_times(), b.num_times());
  const size_t n = a.grid().size();
  for (int k = 0; k < a.num_times(); ++k) {
    for (size_t q = 0; q < n; ++q) {
      EXPECT_EQ(a.u_slice(k)[q], b.u_slice(k)[q]) << "k=" << k << " node=" << q;
      EXPECT_EQ(a.v_slice(k)[q], b.v_slice(k)[q]) << "k=" << k << " node=" << q;
    }
  }
}

// ---- Currents ----

TEST(CfCurrentsTest, WriteReadRoundTrip) {
  const FlowField flow = FlowWithLand(EvenTimes(kT0, 7200, 3600));
  ASSERT_EQ(flow.land_fraction() * flow.grid().size(), 2);
  const std::string path = TempPath("flow.nc");
  ASSERT_TRUE(
      WriteCfCurrents(flow, path, {{"title", "rotation test"}, {"source", "unit test"}}).ok());
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  absl::StatusOr<FlowField> back = ReadCurrents({path});
  ASSERT_TRUE(back.ok()) << back.status();
  ExpectSameFlow(flow, *back);
  EXPECT_TRUE(back->IsLandNode(0, 0));
  EXPECT_TRUE(back->IsLandNode(3, 2));
  EXPECT_EQ(back->source_id(), std::filesystem::path(path).filename().string());
  EXPECT_EQ(GlobalText(path, "Conventions"), "CF-1.8");
  EXPECT_EQ(GlobalText(path, "title"), "rotation test");
  EXPECT_EQ(GlobalText(path, "source"), "unit test");
}

TEST(CfCurrentsTest, WriterWritesNanOnLand) {
  const FlowField flow = FlowWithLand({kT0});
  const std::string path = TempPath("flow.nc");
  ASSERT_TRUE(WriteCfCurrents(flow, path).ok());
  int ncid = -1, uid = -1;
  NC_OK(nc_open(path.c_str(), NC_NOWRITE, &ncid));
  NC_OK(nc_inq_varid(ncid, "u", &uid));
  std::vector<float> u(flow.grid().size());
  NC_OK(nc_get_var_float(ncid, uid, u.data()));
  float fill = 0;
  NC_OK(nc_get_att_float(ncid, uid, "_FillValue", &fill));
  NC_OK(nc_close(ncid));
  EXPECT_TRUE(std::isnan(fill));
  for (size_t q = 0; q < u.size(); ++q) {
    EXPECT_EQ(std::isnan(u[q]), flow.land_mask()[q] != 0) << q;
  }
}

TEST(CfCurrentsTest, ReadsCfVariantFile) {
  // North-to-south rows, velocities found by standard_name, integer days, a 2-level depth axis,
  // a float32 variable with a huge _FillValue and a packed-short variable.
  RawSpec s;
  s.lat = {42, 41, 40};
  s.lon = {0, 1, 2, 3};
  s.time = {0, 1};
  s.time_type = NC_INT;
  s.time_units = "days since 2000-12-31";
  s.lat_name = "latitude";
  s.lon_name = "longitude";
  s.ndepth = 2;
  s.u.name = "uo";
  s.u.units = "m/s";
  s.u.standard_name = "eastward_sea_water_velocity";
  s.u.fill = 1.26765e30;
  s.v.name = "vo";
  s.v.type = NC_SHORT;
  s.v.units = "M S-1";
  s.v.standard_name = "northward_sea_water_velocity";
  s.v.fill = -32767;
  s.v.scale = 0.001;
  s.v.offset = 0.5;
  auto at = [](int t, int d, int j, int i) { return ((t * 2 + d) * 3 + j) * 4 + i; };
  s.u.data.assign(2 * 2 * 3 * 4, 99.0);
  s.v.data.assign(2 * 2 * 3 * 4, 0.0);
  for (int t = 0; t < 2; ++t) {
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i < 4; ++i) {
        s.u.data[at(t, 0, j, i)] = 0.01 * (100 * t + 10 * j + i);
        s.v.data[at(t, 0, j, i)] = t * 1000 + j * 100 + i * 10 - 500;
      }
    }
  }
  s.u.data[at(1, 0, 0, 3)] = 1.26765e30;  // lat 42, lon 3 at t=1
  s.v.data[at(0, 0, 2, 0)] = -32767;      // lat 40, lon 0 at t=0
  const std::string path = TempPath("variant.nc");
  ASSERT_NO_FATAL_FAILURE(WriteRaw(path, s));

  absl::StatusOr<FlowField> flow = ReadCurrents({path});
  ASSERT_TRUE(flow.ok()) << flow.status();
  const LonLatGrid& g = flow->grid();
  EXPECT_EQ(g.nlon, 4);
  EXPECT_EQ(g.nlat, 3);
  EXPECT_DOUBLE_EQ(g.lat0_deg, 40);
  EXPECT_DOUBLE_EQ(g.dlat_deg, 1);
  EXPECT_DOUBLE_EQ(g.lon0_deg, 0);
  EXPECT_DOUBLE_EQ(g.dlon_deg, 1);
  const double ref = 978220800.0;  // 2000-12-31T00:00:00Z
  EXPECT_THAT(flow->times_unix_s(), ::testing::ElementsAre(ref, ref + 86400));

  EXPECT_TRUE(flow->IsLandNode(3, 2));  // lat 42 = file row 0
  EXPECT_TRUE(flow->IsLandNode(0, 0));  // lat 40 = file row 2
  EXPECT_EQ(flow->land_fraction() * g.size(), 2);
  for (int t = 0; t < 2; ++t) {
    for (int jf = 0; jf < 3; ++jf) {  // grid row, south to north
      const int j = 2 - jf;           // file row
      for (int i = 0; i < 4; ++i) {
        const float u = flow->u_slice(t)[g.index(i, jf)];
        const float v = flow->v_slice(t)[g.index(i, jf)];
        if (flow->IsLandNode(i, jf)) {
          EXPECT_EQ(u, 0);
          EXPECT_EQ(v, 0);
          continue;
        }
        EXPECT_FLOAT_EQ(u, 0.01f * (100 * t + 10 * j + i)) << t << " " << jf << " " << i;
        EXPECT_NEAR(v, (t * 1000 + j * 100 + i * 10 - 500) * 0.001 + 0.5, 1e-6);
      }
    }
  }
  // Spot checks: north-west corner (file row 0) and the packed decoding.
  EXPECT_FLOAT_EQ(flow->u_slice(0)[g.index(0, 2)], 0.0f);
  EXPECT_FLOAT_EQ(flow->u_slice(1)[g.index(2, 0)], 1.22f);
  EXPECT_NEAR(flow->v_slice(1)[g.index(1, 1)], (1000 + 100 + 10 - 500) * 0.001 + 0.5, 1e-6);
}

TEST(CfCurrentsTest, MissingValueAndNanBecomeLandHugeIsRejected) {
  RawSpec s;
  s.time = {0, 1.5};
  s.time_type = NC_FLOAT;
  s.time_units = "hours since 2024-01-01";
  s.u.units.reset();  // missing units are taken as m/s
  s.u.missing = -999;
  s.u.data.assign(2 * 3 * 4, 0.25);
  s.u.data[0 * 12 + 0 * 4 + 1] = -999;                                      // (1, 0)
  s.u.data[1 * 12 + 1 * 4 + 2] = std::numeric_limits<double>::quiet_NaN();  // (2, 1)
  const std::string path = TempPath("missing.nc");
  ASSERT_NO_FATAL_FAILURE(WriteRaw(path, s));
  absl::StatusOr<FlowField> flow = ReadCurrents({path});
  ASSERT_TRUE(flow.ok()) << flow.status();
  EXPECT_THAT(flow->times_unix_s(), ::testing::ElementsAre(kT0, kT0 + 5400));
  EXPECT_TRUE(flow->IsLandNode(1, 0));
  EXPECT_TRUE(flow->IsLandNode(2, 1));
  EXPECT_EQ(flow->land_fraction() * flow->grid().size(), 2);
  // An undeclared fill value (1e20) is not silently land: it fails the 10 m/s check.
  s.u.data[1 * 12 + 2 * 4 + 3] = 1e20;
  const std::string huge = TempPath("huge.nc");
  ASSERT_NO_FATAL_FAILURE(WriteRaw(huge, s));
  EXPECT_EQ(IngestReasonName(ReadCurrents({huge}).status()), "SPEED_OUT_OF_RANGE");
  EXPECT_FLOAT_EQ(flow->u_slice(1)[flow->grid().index(0, 0)], 0.25f);
  EXPECT_FLOAT_EQ(flow->v_slice(1)[flow->grid().index(0, 0)], 0.1f);
}

TEST(CfCurrentsTest, ExplicitVariableNames) {
  RawSpec s;
  s.u.name = "east_vel";
  s.v.name = "north_vel";
  s.u.data.assign(24, 0.5);
  const std::string path = TempPath("named.nc");
  ASSERT_NO_FATAL_FAILURE(WriteRaw(path, s));
  absl::StatusOr<FlowField> plain = ReadCurrents({path});
  ASSERT_FALSE(plain.ok());
  EXPECT_THAT(plain.status().message(), HasSubstr("eastward"));
  absl::StatusOr<FlowField> named =
      ReadCurrents({path}, {.u_var = "east_vel", .v_var = "north_vel"});
  ASSERT_TRUE(named.ok()) << named.status();
  EXPECT_FLOAT_EQ(named->u_slice(0)[0], 0.5f);
  absl::StatusOr<FlowField> wrong = ReadCurrents({path}, {.u_var = "east_vel", .v_var = "nope"});
  ASSERT_FALSE(wrong.ok());
  EXPECT_THAT(wrong.status().message(), HasSubstr("'nope'"));
}

TEST(CfCurrentsTest, LongitudesKeptAsGiven) {
  RawSpec s;
  s.lon = {200, 210, 220, 230};
  const std::string path = TempPath("lon360.nc");
  ASSERT_NO_FATAL_FAILURE(WriteRaw(path, s));
  absl::StatusOr<FlowField> flow = ReadCurrents({path});
  ASSERT_TRUE(flow.ok()) << flow.status();
  EXPECT_DOUBLE_EQ(flow->grid().lon0_deg, 200);
  EXPECT_DOUBLE_EQ(flow->grid().dlon_deg, 10);

  // Crossing the antimeridian: 170, 175, 180, -175 is unwrapped to 170..185.
  s.lon = {170, 175, 180, -175};
  ASSERT_NO_FATAL_FAILURE(WriteRaw(path, s));
  flow = ReadCurrents({path});
  ASSERT_TRUE(flow.ok()) << flow.status();
  EXPECT_DOUBLE_EQ(flow->grid().lon0_deg, 170);
  EXPECT_DOUBLE_EQ(flow->grid().lon_max_deg(), 185);
  EXPECT_TRUE(flow->grid().Contains(-177, 41));
}

TEST(CfCurrentsTest, FloatCoordinatesAtTwelfthDegree) {
  // float32 longitudes near 360 carry rounding errors of ~1e-5 deg, more than 1e-4 of a 1/12
  // degree cell; they must still count as regular. Times are int64 here.
  RawSpec s;
  s.coord_type = NC_FLOAT;
  s.time_type = NC_INT64;
  s.time = {0, 3600};
  s.lon.clear();
  for (int k = 0; k < 720; ++k) s.lon.push_back(300 + k / 12.0);
  s.lat = {-10, -10 + 1 / 12.0, -10 + 2 / 12.0};
  const std::string path = TempPath("float.nc");
  ASSERT_NO_FATAL_FAILURE(WriteRaw(path, s));
  absl::StatusOr<FlowField> flow = ReadCurrents({path});
  ASSERT_TRUE(flow.ok()) << flow.status();
  EXPECT_EQ(flow->grid().nlon, 720);
  EXPECT_NEAR(flow->grid().lon0_deg, 300, 1e-9);
  EXPECT_NEAR(flow->grid().dlon_deg, 1 / 12.0, 1e-7);
  EXPECT_NEAR(flow->grid().lat0_deg, -10, 1e-6);
  EXPECT_THAT(flow->times_unix_s(), ::testing::ElementsAre(kT0, kT0 + 3600));
}

TEST(CfCurrentsTest, RejectsUnsupportedUnits) {
  RawSpec s;
  s.u.units = "knots per fortnight";
  const std::string path = TempPath("units.nc");
  ASSERT_NO_FATAL_FAILURE(WriteRaw(path, s));
  absl::StatusOr<FlowField> flow = ReadCurrents({path});
  ASSERT_FALSE(flow.ok());
  EXPECT_EQ(flow.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(IngestReasonName(flow.status()), "UNKNOWN_UNITS");
  EXPECT_THAT(flow.status().message(), HasSubstr(path));
}

TEST(CfCurrentsTest, RejectsMissingV) {
  RawSpec s;
  s.v.name.clear();
  const std::string path = TempPath("nov.nc");
  ASSERT_NO_FATAL_FAILURE(WriteRaw(path, s));
  absl::StatusOr<FlowField> flow = ReadCurrents({path});
  ASSERT_FALSE(flow.ok());
  EXPECT_EQ(flow.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(flow.status().message(), HasSubstr("no northward current variable"));
  EXPECT_THAT(flow.status().message(), HasSubstr("northward_sea_water_velocity"));
  EXPECT_THAT(flow.status().message(), HasSubstr(path));
}

TEST(CfCurrentsTest, RejectsIrregularLatitude) {
  RawSpec s;
  s.lat = {40, 41, 42.5};
  const std::string path = TempPath("irregular.nc");
  ASSERT_NO_FATAL_FAILURE(WriteRaw(path, s));
  absl::StatusOr<FlowField> flow = ReadCurrents({path});
  ASSERT_FALSE(flow.ok());
  EXPECT_THAT(flow.status().message(), HasSubstr("latitude is not regularly spaced"));
}

TEST(CfCurrentsTest, RejectsNonNetcdfFile) {
  const std::string path = TempPath("text.nc");
  std::ofstream(path) << "this is not a NetCDF file\n";
  absl::StatusOr<FlowField> flow = ReadCurrents({path});
  ASSERT_FALSE(flow.ok());
  EXPECT_EQ(flow.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(flow.status().message(), HasSubstr(path + " is not a NetCDF file"));
  EXPECT_EQ(IngestReasonName(flow.status()), "NOT_NETCDF");
}

TEST(CfCurrentsTest, MissingFileIsNotFound) {
  const std::string path = TempPath("does_not_exist.nc");
  absl::StatusOr<FlowField> flow = ReadCurrents({path});
  ASSERT_FALSE(flow.ok());
  EXPECT_EQ(flow.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(flow.status().message(), HasSubstr(path));
  EXPECT_FALSE(ReadCurrents({}).ok());
}

TEST(CfCurrentsTest, ConcatenatesFilesAlongTime) {
  const std::vector<double> all_times = EvenTimes(kT0, 3 * 3600, 3600);
  const LonLatGrid g = TestGrid();
  const AnalyticFlow af = UniformOscillatingFlow(0.3, -0.2, 0.1, 0.05, 7200, kT0);
  absl::StatusOr<FlowField> whole = SampleFlow(af, g, all_times);
  absl::StatusOr<FlowField> first = SampleFlow(af, g, {all_times[0], all_times[1]});
  absl::StatusOr<FlowField> second = SampleFlow(af, g, {all_times[2], all_times[3]});
  ASSERT_TRUE(whole.ok() && first.ok() && second.ok());
  const std::string a = TempPath("a.nc"), b = TempPath("b.nc");
  ASSERT_TRUE(WriteCfCurrents(*first, a).ok());
  ASSERT_TRUE(WriteCfCurrents(*second, b).ok());
  absl::StatusOr<FlowField> flow = ReadCurrents({a, b});
  ASSERT_TRUE(flow.ok()) << flow.status();
  ExpectSameFlow(*whole, *flow);
  EXPECT_EQ(flow->source_id(), std::filesystem::path(a).filename().string() + "," +
                                   std::filesystem::path(b).filename().string());

  // The files of a cycle may come in any order: they are sorted by time.
  absl::StatusOr<FlowField> reversed = ReadCurrents({b, a});
  ASSERT_TRUE(reversed.ok()) << reversed.status();
  ExpectSameFlow(*whole, *reversed);
}

TEST(CfCurrentsTest, RejectsMismatchedGrids) {
  RawSpec s;
  const std::string a = TempPath("a.nc"), b = TempPath("b.nc");
  ASSERT_NO_FATAL_FAILURE(WriteRaw(a, s));
  s.time = {7200, 10800};
  s.lat = {40, 41, 42, 43};
  s.u.data.clear();
  ASSERT_NO_FATAL_FAILURE(WriteRaw(b, s));
  absl::StatusOr<FlowField> flow = ReadCurrents({a, b});
  ASSERT_FALSE(flow.ok());
  EXPECT_EQ(flow.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(flow.status().message(), HasSubstr(b + ": grid"));
  EXPECT_THAT(flow.status().message(), HasSubstr("differs"));
}

TEST(CfCurrentsTest, RejectsNonIncreasingTimes) {
  RawSpec s;
  const std::string a = TempPath("a.nc"), b = TempPath("b.nc"), c = TempPath("c.nc");
  ASSERT_NO_FATAL_FAILURE(WriteRaw(a, s));  // 0, 3600
  s.time = {3600, 7200};                    // overlaps a's last time
  ASSERT_NO_FATAL_FAILURE(WriteRaw(b, s));
  absl::StatusOr<FlowField> flow = ReadCurrents({a, b});
  ASSERT_FALSE(flow.ok());
  EXPECT_EQ(IngestReasonName(flow.status()), "DUPLICATE_TIME");

  s.time = {7200, 7200};  // not increasing within one file
  ASSERT_NO_FATAL_FAILURE(WriteRaw(c, s));
  flow = ReadCurrents({c});
  ASSERT_FALSE(flow.ok());
  EXPECT_TRUE(IngestReasonName(flow.status()) == "DUPLICATE_TIME" ||
              IngestReasonName(flow.status()) == "NON_MONOTONIC_TIME")
      << flow.status();
}

TEST(CfCurrentsTest, WriteFailureIsAStatus) {
  const FlowField flow = FlowWithLand({kT0});
  const absl::Status s = WriteCfCurrents(flow, TempPath("no_such_dir/flow.nc"));
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("no_such_dir/flow.nc"));
}

}  // namespace
}  // namespace hh
