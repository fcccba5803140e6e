// Bad and edge-case inputs for ReadForecast: damaged real files and small synthetic NetCDF
// files (written here with the NetCDF C API), each checked for its stable reason code.
#include <netcdf.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "server/ingest/errors.h"
#include "server/ingest/reader.h"
#include "server/planning/common/time_util.h"
#include "tests/sample_files.h"
#include "tests/temp_dir.h"

namespace hh {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

std::string Temp(const std::string& name) { return test::TestTempDir() + "/" + name; }

std::string Reason(const std::vector<std::string>& paths, const ReadOptions& o = {}) {
  absl::StatusOr<Forecast> f = ReadForecast(paths, o);
  EXPECT_FALSE(f.ok());
  if (!f.ok()) {
    EXPECT_FALSE(f.status().message().empty());
  }
  return f.ok() ? "OK" : IngestReasonName(f.status());
}

// A small synthetic currents file. Values are f(k, j, i) in the file's own order.
struct Spec {
  std::vector<double> lon = {10, 11, 12};
  std::vector<double> lat = {40, 41};
  std::vector<double> time = {0, 3600};
  std::string time_units = "seconds since 2024-01-01 00:00:00";
  std::string u_name = "u", v_name = "v";
  std::string u_std, v_std;  // standard_name (empty: none)
  std::string units_att = "units", units = "m s-1";
  std::function<double(int, int, int)> u = [](int k, int j, int i) {
    return 0.1 * k + j + 0.01 * i;
  };
  std::function<double(int, int, int)> v = [](int, int, int) { return -0.2; };
  bool omit_v = false;
  bool staggered = false;    // v on (time, lat, lon_v) with one node less
  bool curvilinear = false;  // dims (time, y, x) with 2-D lat/lon
  // Curvilinear node (lon, lat) of row j, column i (default: lon[i] - 0.1 j, lat[j] + 0.1 i).
  std::function<std::pair<double, double>(int, int)> node;
  std::map<std::string, std::string> global_attrs;
};

#define NC_OK(x) ASSERT_EQ((x), NC_NOERR) << nc_strerror(x)

void PutText(int ncid, int varid, const std::string& name, const std::string& value) {
  ASSERT_EQ(nc_put_att_text(ncid, varid, name.c_str(), value.size(), value.data()), NC_NOERR);
}

void WriteSpec(const std::string& path, const Spec& s) {
  int ncid = -1, td = -1, yd = -1, xd = -1, xvd = -1;
  NC_OK(nc_create(path.c_str(), NC_CLOBBER, &ncid));
  const int nt = s.time.size(), ny = s.lat.size(), nx = s.lon.size();
  NC_OK(nc_def_dim(ncid, "time", NC_UNLIMITED, &td));
  NC_OK(nc_def_dim(ncid, s.curvilinear ? "y" : "lat", ny, &yd));
  NC_OK(nc_def_dim(ncid, s.curvilinear ? "x" : "lon", nx, &xd));
  if (s.staggered) {
    NC_OK(nc_def_dim(ncid, "lon_v", nx - 1, &xvd));
  }
  int tv = -1, yv = -1, xv = -1, uv = -1, vv = -1;
  NC_OK(nc_def_var(ncid, "time", NC_DOUBLE, 1, &td, &tv));
  PutText(ncid, tv, "units", s.time_units);
  if (s.curvilinear) {
    const int d2[2] = {yd, xd};
    NC_OK(nc_def_var(ncid, "lat", NC_DOUBLE, 2, d2, &yv));
    NC_OK(nc_def_var(ncid, "lon", NC_DOUBLE, 2, d2, &xv));
  } else {
    NC_OK(nc_def_var(ncid, "lat", NC_DOUBLE, 1, &yd, &yv));
    NC_OK(nc_def_var(ncid, "lon", NC_DOUBLE, 1, &xd, &xv));
  }
  const int d3[3] = {td, yd, xd};
  const int d3v[3] = {td, yd, s.staggered ? xvd : xd};
  NC_OK(nc_def_var(ncid, s.u_name.c_str(), NC_FLOAT, 3, d3, &uv));
  if (!s.omit_v) {
    NC_OK(nc_def_var(ncid, s.v_name.c_str(), NC_FLOAT, 3, d3v, &vv));
  }
  for (int varid : {uv, vv}) {
    if (varid < 0) continue;
    const float fill = std::numeric_limits<float>::quiet_NaN();
    NC_OK(nc_put_att_float(ncid, varid, "_FillValue", NC_FLOAT, 1, &fill));
    if (!s.units.empty()) PutText(ncid, varid, s.units_att, s.units);
    const std::string& sn = varid == uv ? s.u_std : s.v_std;
    if (!sn.empty()) PutText(ncid, varid, "standard_name", sn);
    if (s.curvilinear) PutText(ncid, varid, "coordinates", "lon lat");
  }
  for (const auto& [k, v] : s.global_attrs) PutText(ncid, NC_GLOBAL, k, v);
  NC_OK(nc_enddef(ncid));
  const size_t t0[1] = {0}, tn[1] = {s.time.size()};
  NC_OK(nc_put_vara_double(ncid, tv, t0, tn, s.time.data()));
  if (s.curvilinear) {
    std::vector<double> la, lo;
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const std::pair<double, double> p =
            s.node ? s.node(j, i) : std::make_pair(s.lon[i] - 0.1 * j, s.lat[j] + 0.1 * i);
        lo.push_back(p.first);
        la.push_back(p.second);
      }
    }
    NC_OK(nc_put_var_double(ncid, yv, la.data()));
    NC_OK(nc_put_var_double(ncid, xv, lo.data()));
  } else {
    NC_OK(nc_put_var_double(ncid, yv, s.lat.data()));
    NC_OK(nc_put_var_double(ncid, xv, s.lon.data()));
  }
  for (int c = 0; c < 2; ++c) {
    const int varid = c == 0 ? uv : vv;
    if (varid < 0) continue;
    const int nxc = c == 1 && s.staggered ? nx - 1 : nx;
    std::vector<float> buf;
    for (int k = 0; k < nt; ++k) {
      for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nxc; ++i)
          buf.push_back(static_cast<float>((c == 0 ? s.u : s.v)(k, j, i)));
      }
    }
    const size_t st[3] = {0, 0, 0}, ct[3] = {s.time.size(), s.lat.size(), size_t(nxc)};
    NC_OK(nc_put_vara_float(ncid, varid, st, ct, buf.data()));
  }
  NC_OK(nc_close(ncid));
}

std::string Write(const std::string& name, const Spec& s) {
  const std::string path = Temp(name + ".nc");
  WriteSpec(path, s);
  return path;
}

float U(const Forecast& f, int k, int j, int i) {
  return f.flow.u_slice(k)[f.flow.grid().index(i, j)];
}

// ---- Damaged and non-NetCDF files ----

TEST(IngestErrorsTest, TruncatedRealSamples) {
  for (const std::string& src : test::IngestSamplePaths()) {
    std::ifstream in(src, std::ios::binary);
    ASSERT_TRUE(in) << src;
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string dst = Temp("trunc_" + std::filesystem::path(src).filename().string());
    std::ofstream(dst, std::ios::binary).write(bytes.data(), bytes.size() / 2);
    EXPECT_EQ(Reason({dst}), "TRUNCATED") << src;
    // The intact file reads (so the failure above is the truncation).
    EXPECT_TRUE(ReadForecast({src}, {}).ok()) << src;
  }
}

TEST(IngestErrorsTest, NotNetcdfEmptyMissing) {
  const std::string text = Temp("text.nc");
  std::ofstream(text) << "time,u,v\n0,0.1,0.2\n";
  EXPECT_EQ(Reason({text}), "NOT_NETCDF");
  const std::string empty = Temp("empty.nc");
  std::ofstream(empty).close();
  EXPECT_EQ(Reason({empty}), "EMPTY_FILE");
  EXPECT_EQ(Reason({Temp("does_not_exist.nc")}), "NOT_FOUND");
  EXPECT_EQ(ReadForecast({Temp("does_not_exist.nc")}, {}).status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(Reason({}), "NOT_FOUND");
  EXPECT_EQ(Reason({test::TestTempDir()}), "NOT_NETCDF");
}

// No h5py/h5import on the build machine: an HDF5 signature and a version-2 superblock whose
// end-of-file address equals the file size, followed by bytes that are no HDF5 object header.
TEST(IngestErrorsTest, Hdf5ButNotNetcdf) {
  std::string bytes = "\x89HDF\r\n\x1a\n";
  bytes += std::string("\x02\x08\x08\x00", 4);
  const uint64_t size = 512;
  auto put64 = [&bytes](uint64_t v) {
    for (int k = 0; k < 8; ++k) bytes.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  };
  put64(0);             // base address
  put64(~uint64_t{0});  // no superblock extension
  put64(size);          // end of file
  put64(48);            // root object header (garbage below)
  while (bytes.size() < size) bytes.push_back('\x5a');
  const std::string path = Temp("fake_hdf5.nc");
  std::ofstream(path, std::ios::binary).write(bytes.data(), bytes.size());
  EXPECT_EQ(Reason({path}), "NOT_NETCDF");
}

// ---- Synthetic content errors ----

TEST(IngestErrorsTest, MissingVariable) {
  Spec s;
  s.omit_v = true;
  EXPECT_EQ(Reason({Write("no_v", s)}), "MISSING_VARIABLE");
  Spec t;
  ReadOptions o;
  o.u_var = "nope";
  EXPECT_EQ(Reason({Write("explicit", t)}, o), "MISSING_VARIABLE");
  // --source cmems on a file with uo but no vo names vo, not the other pair (utotal).
  Spec c;
  c.u_name = "uo";
  c.omit_v = true;
  ReadOptions cmems;
  cmems.source = "cmems";
  absl::StatusOr<Forecast> r = ReadForecast({Write("uo_only", c)}, cmems);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(IngestReasonName(r.status()), "MISSING_VARIABLE");
  EXPECT_NE(r.status().message().find("looked for vo"), std::string::npos) << r.status();
  EXPECT_EQ(r.status().message().find("utotal"), std::string::npos) << r.status();
}

TEST(IngestErrorsTest, TimeOrder) {
  Spec s;
  s.time = {0, 7200, 3600};
  EXPECT_EQ(Reason({Write("nonmono", s)}), "NON_MONOTONIC_TIME");
  s.time = {0, 3600, 3600};
  EXPECT_EQ(Reason({Write("dup", s)}), "DUPLICATE_TIME");
  s.time = {0, 3600};
  s.time_units = "fortnights since 2024-01-01";
  EXPECT_EQ(Reason({Write("badunits_t", s)}), "BAD_TIME");
  s.time_units = "hours since yesterday";
  EXPECT_EQ(Reason({Write("badref_t", s)}), "BAD_TIME");
}

TEST(IngestErrorsTest, AllLandAndSpeed) {
  Spec s;
  s.u = [](int, int, int) { return kNan; };
  EXPECT_EQ(Reason({Write("allnan", s)}), "ALL_LAND");
  Spec t;
  t.u = [](int k, int j, int i) { return k == 1 && j == 1 && i == 2 ? 1e3 : 0.5; };
  EXPECT_EQ(Reason({Write("fast", t)}), "SPEED_OUT_OF_RANGE");
  t.u = [](int, int, int) { return 10.0; };  // exactly at the limit is accepted
  EXPECT_TRUE(ReadForecast({Write("limit", t)}, {}).ok());
}

TEST(IngestErrorsTest, Units) {
  Spec s;
  s.units = "knots";
  EXPECT_EQ(Reason({Write("knots", s)}), "UNKNOWN_UNITS");
  s.units = "cm s-1";
  s.u = [](int, int, int) { return 50.0; };
  absl::StatusOr<Forecast> f = ReadForecast({Write("cms", s)}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_FLOAT_EQ(U(*f, 0, 0, 0), 0.5f);
  EXPECT_FLOAT_EQ(f->flow.v_slice(0)[0], -0.002f);
  s.units = "cm/s";
  s.units_att = "Unit";  // some providers use `Unit`
  f = ReadForecast({Write("cms_unit", s)}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_FLOAT_EQ(U(*f, 1, 1, 1), 0.5f);
  s.units = "furlongs";
  EXPECT_EQ(Reason({Write("furlong_unit", s)}), "UNKNOWN_UNITS");
}

TEST(IngestErrorsTest, Staggered) {
  Spec s;
  s.staggered = true;
  absl::StatusOr<Forecast> f = ReadForecast({Write("stag", s)}, {});
  EXPECT_EQ(IngestReasonName(f.status()), "STAGGERED_GRID");
  EXPECT_NE(f.status().message().find("unsupported: staggered grid"), std::string::npos);
}

// A regular 0.1 deg grid rotated by 30 deg, carrying linear fields: bilinear regridding onto a
// regular grid must reproduce the fields exactly (to float32) wherever it has data.
TEST(IngestErrorsTest, CurvilinearRegridIsExactForLinearFields) {
  const double th = 30 * kPi / 180, d = 0.1;
  auto node = [th, d](int j, int i) {
    return std::make_pair(-20 + d * (i * std::cos(th) - j * std::sin(th)),
                          30 + d * (i * std::sin(th) + j * std::cos(th)));
  };
  auto fu = [](double lon, double lat) { return 0.3 + 0.2 * (lon + 20) - 0.1 * (lat - 30); };
  auto fv = [](double lon, double lat) { return -0.4 + 0.05 * (lon + 20) + 0.3 * (lat - 30); };
  Spec s;
  s.curvilinear = true;
  s.u_std = "eastward_sea_water_velocity";  // east/north components (the frame must be known)
  s.v_std = "northward_sea_water_velocity";
  s.lon.assign(20, 0);
  s.lat.assign(16, 0);
  s.node = node;
  s.u = [&](int k, int j, int i) { return fu(node(j, i).first, node(j, i).second) + 0.1 * k; };
  s.v = [&](int, int j, int i) { return fv(node(j, i).first, node(j, i).second); };
  const std::string path = Write("curvi", s);
  ReadOptions o;
  o.regrid_deg = 0.05;
  absl::StatusOr<Forecast> f = ReadForecast({path}, o);
  ASSERT_TRUE(f.ok()) << f.status();
  const LonLatGrid& g = f->flow.grid();
  EXPECT_DOUBLE_EQ(g.dlon_deg, 0.05);
  EXPECT_NEAR(g.lon0_deg, node(15, 0).first, 1e-12);  // west-most node
  EXPECT_NEAR(g.lat0_deg, 30, 1e-12);
  int ocean = 0;
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      if (f->flow.IsLandNode(i, j)) continue;
      ++ocean;
      const double lon = g.lon_deg(i), lat = g.lat_deg(j);
      ASSERT_NEAR(f->flow.u_slice(1)[g.index(i, j)], fu(lon, lat) + 0.1, 2e-6) << i << "," << j;
      ASSERT_NEAR(f->flow.v_slice(0)[g.index(i, j)], fv(lon, lat), 2e-6) << i << "," << j;
    }
  }
  // The rotated rectangle fills about half of its bounding box.
  EXPECT_GT(ocean, 0.4 * g.size());
  EXPECT_LT(ocean, 0.7 * g.size());
  // The centre of the source grid is water; a bounding-box corner outside it is not.
  EXPECT_FALSE(f->flow.IsLandAt(node(8, 10).first, node(8, 10).second));
  EXPECT_TRUE(f->flow.IsLandNode(0, 0));
  // Default spacing: the mean native spacing (0.1 deg).
  f = ReadForecast({path}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_NEAR(f->flow.grid().dlon_deg, 0.1, 1e-9);
  // Land in the source grows by at most one cell.
  s.u = [&](int, int j, int i) { return j == 8 && i == 10 ? kNan : 0.1; };
  f = ReadForecast({Write("curvi_land", s)}, o);
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_TRUE(f->flow.IsLandAt(node(8, 10).first, node(8, 10).second));
  EXPECT_FALSE(f->flow.IsLandAt(node(8, 13).first, node(8, 13).second));
}

TEST(IngestErrorsTest, ReasonHelpers) {
  EXPECT_EQ(IngestReasonName(absl::OkStatus()), "");
  EXPECT_EQ(IngestReasonName(absl::InvalidArgumentError("x")), "");
  const absl::Status s = IngestError(IngestReason::kGridMismatch, "grids differ");
  EXPECT_EQ(s.message(), "grids differ");  // nothing prefixed
  EXPECT_EQ(IngestReasonName(s), "GRID_MISMATCH");
  EXPECT_EQ(std::string(*s.GetPayload(kIngestReasonTypeUrl)), "GRID_MISMATCH");
  EXPECT_EQ(IngestError(IngestReason::kNotFound, "x").code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(IngestReasonName(IngestError(IngestReason::kStaggeredGrid, "")), "STAGGERED_GRID");
}

// ---- Multi-file cycles ----

TEST(IngestErrorsTest, MergeFilesOfOneCycle) {
  Spec a, b;
  a.time = {0};
  b.time = {3600};
  b.u = [](int, int, int j) { return 0.7 + 0 * j; };
  const std::string pa = Write("cycle_a", a), pb = Write("cycle_b", b);
  absl::StatusOr<Forecast> f = ReadForecast({pb, pa}, {});  // out of order on purpose
  ASSERT_TRUE(f.ok()) << f.status();
  ASSERT_EQ(f->flow.num_times(), 2);
  EXPECT_EQ(FormatRfc3339(f->valid_start_unix_s()), "2024-01-01T00:00:00Z");
  EXPECT_EQ(FormatRfc3339(f->valid_end_unix_s()), "2024-01-01T01:00:00Z");
  EXPECT_EQ(f->files, (std::vector<std::string>{pa, pb}));
  EXPECT_FLOAT_EQ(U(*f, 0, 1, 2), 1.02f);
  EXPECT_FLOAT_EQ(U(*f, 1, 1, 2), 0.7f);
  EXPECT_EQ(FormatRfc3339(f->issue_unix_s), "2024-01-01T00:00:00Z");
  // Land at one step of one file is land for the whole forecast.
  b.u = [](int, int j, int i) { return j == 0 && i == 0 ? kNan : 0.3; };
  absl::StatusOr<Forecast> g = ReadForecast({pa, Write("cycle_b_land", b)}, {});
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_TRUE(g->flow.IsLandNode(0, 0));
  EXPECT_FALSE(g->flow.IsLandNode(1, 0));
  EXPECT_EQ(U(*g, 0, 0, 0), 0.0f);

  EXPECT_EQ(Reason({pa, pa}), "DUPLICATE_TIME");
  Spec c = b;
  c.lon = {10, 11, 12.5};
  EXPECT_EQ(Reason({pa, Write("cycle_c_irregular", c)}), "UNSUPPORTED");  // not regular
  c.lon = {10.5, 11.5, 12.5};
  EXPECT_EQ(Reason({pa, Write("cycle_c", c)}), "GRID_MISMATCH");
}

// ---- Generic CF details ----

TEST(IngestErrorsTest, CfLookupWrapFlipAndIssueTime) {
  Spec s;
  s.u_name = "eastward";
  s.v_name = "northward";
  s.u_std = "surface_eastward_sea_water_velocity";
  s.v_std = "surface_northward_sea_water_velocity";
  s.lon = {358, 359, 0, 1};  // crosses 0/360: unwrapped to 358..361
  s.lat = {41, 40};          // north to south: flipped
  s.global_attrs = {{"forecast_reference_time", "2023-12-31T12:00:00Z"}, {"title", "Test"}};
  absl::StatusOr<Forecast> f = ReadForecast({Write("cf", s)}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->source, "cf");
  EXPECT_EQ(f->product, "Test");
  EXPECT_EQ(FormatRfc3339(f->issue_unix_s), "2023-12-31T12:00:00Z");
  const LonLatGrid& g = f->flow.grid();
  EXPECT_DOUBLE_EQ(g.lon0_deg, 358);
  EXPECT_DOUBLE_EQ(g.lon_max_deg(), 361);
  EXPECT_DOUBLE_EQ(g.lat0_deg, 40);
  // File row j=1 is lat 40, now row 0; file column i=2 is lon 0, now lon 360.
  EXPECT_FLOAT_EQ(U(*f, 1, 0, 2), 0.1f + 1 + 0.02f);
  EXPECT_FLOAT_EQ(U(*f, 0, 1, 3), 0.03f);
  ReadOptions o;
  o.issued_unix_s = 0;
  f = ReadForecast({Write("cf", s)}, o);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->issue_unix_s, 0);

  Spec w;  // words "eastward ... current" in a standard_name, odd variable names
  w.u_name = "ue";
  w.v_name = "vn";
  w.u_std = "eastward_tidal_current";
  w.v_std = "northward_tidal_current";
  f = ReadForecast({Write("words", w)}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_FLOAT_EQ(U(*f, 1, 1, 1), 1.11f);
  w.u_std = w.v_std = "";
  EXPECT_EQ(Reason({Write("nostd", w)}), "MISSING_VARIABLE");
  ReadOptions ex;
  ex.u_var = "ue";
  ex.v_var = "vn";
  EXPECT_TRUE(ReadForecast({Write("nostd", w)}, ex).ok());
}

TEST(IngestErrorsTest, FamilyDetectionAndTimeOrigin) {
  Spec s;
  s.u_name = "utotal";
  s.v_name = "vtotal";
  s.global_attrs = {
      {"time_origin", "2023-12-31 06:00:00"}, {"product_id", "P-ID"}, {"title", "ignored"}};
  absl::StatusOr<Forecast> f = ReadForecast({Write("utotal", s)}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->source, "cmems");
  EXPECT_EQ(f->product, "P-ID");
  EXPECT_EQ(FormatRfc3339(f->issue_unix_s), "2023-12-31T06:00:00Z");
  s.u_name = "water_u";
  s.v_name = "water_v";
  s.global_attrs = {};
  f = ReadForecast({Write("water_u", s)}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->source, "hycom");
  EXPECT_EQ(f->product, "hycom");
  EXPECT_EQ(FormatRfc3339(f->issue_unix_s), "2024-01-01T00:00:00Z");  // first valid time
}

}  // namespace
}  // namespace hh
