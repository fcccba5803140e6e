// Model-output layouts through ReadForecast (issue 12): small synthetic files written here with
// the NetCDF C API, each with a KNOWN flow (direction, speed, land) whose read-back is asserted.
#include <netcdf.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "server/ingest/errors.h"
#include "server/ingest/reader.h"
#include "storage/blob.h"
#include "storage/forecast_blob.h"
#include "tests/cli_util.h"
#include "tests/temp_dir.h"

namespace hh {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// A variable: its dimensions (names), text attributes and values in file order.
struct Var {
  std::string name;
  std::vector<std::string> dims;
  std::map<std::string, std::string> text;
  std::vector<double> values;
  nc_type type = NC_DOUBLE;
  bool nan_fill = false;  // _FillValue NaN
};

Var MakeVar(std::string name, std::vector<std::string> dims,
            std::map<std::string, std::string> text = {}) {
  Var v;
  v.name = std::move(name);
  v.dims = std::move(dims);
  v.text = std::move(text);
  return v;
}

struct File {
  std::vector<std::pair<std::string, size_t>> dims;
  std::vector<Var> vars;
  std::map<std::string, std::string> global;
};

#define NC_OK(x) ASSERT_EQ((x), NC_NOERR) << nc_strerror(x)

void WriteFile(const std::string& path, const File& f) {
  int ncid = -1;
  NC_OK(nc_create(path.c_str(), NC_CLOBBER | NC_NETCDF4, &ncid));
  std::map<std::string, int> dimid;
  for (const auto& [name, len] : f.dims) {
    int d = -1;
    NC_OK(nc_def_dim(ncid, name.c_str(), len, &d));
    dimid[name] = d;
  }
  std::vector<int> ids;
  for (const Var& v : f.vars) {
    std::vector<int> d;
    for (const std::string& n : v.dims) d.push_back(dimid.at(n));
    int id = -1;
    NC_OK(nc_def_var(ncid, v.name.c_str(), v.type, static_cast<int>(d.size()), d.data(), &id));
    for (const auto& [k, t] : v.text) {
      NC_OK(nc_put_att_text(ncid, id, k.c_str(), t.size(), t.data()));
    }
    if (v.nan_fill) {
      const double fill = kNan;
      NC_OK(nc_put_att_double(ncid, id, "_FillValue", v.type, 1, &fill));
    }
    ids.push_back(id);
  }
  for (const auto& [k, t] : f.global) {
    NC_OK(nc_put_att_text(ncid, NC_GLOBAL, k.c_str(), t.size(), t.data()));
  }
  NC_OK(nc_enddef(ncid));
  for (size_t q = 0; q < f.vars.size(); ++q) {
    if (!f.vars[q].values.empty()) {
      NC_OK(nc_put_var_double(ncid, ids[q], f.vars[q].values.data()));
    }
  }
  NC_OK(nc_close(ncid));
}

std::string Write(const std::string& name, const File& f) {
  const std::string path = test::TestTempDir() + "/" + name + ".nc";
  WriteFile(path, f);
  return path;
}

Var TimeVar(int nt, const std::string& units_att = "units") {
  Var t = MakeVar("time", {"time"}, {{units_att, "hours since 2024-01-01"}});
  for (int k = 0; k < nt; ++k) t.values.push_back(3.0 * k);
  return t;
}

// A regular lon/lat file: lon 10 + 0.1 i (nx), lat 40 + 0.1 j (ny), nt steps every 3 h, u and v
// from functions of (k, j, i).
File RegularFile(int nt, int ny, int nx, const std::function<double(int, int, int)>& u,
                 const std::function<double(int, int, int)>& v) {
  File f;
  f.dims = {{"time", nt}, {"lat", ny}, {"lon", nx}};
  f.vars.push_back(TimeVar(nt));
  Var lat = MakeVar("lat", {"lat"}, {{"units", "degrees_north"}});
  Var lon = MakeVar("lon", {"lon"}, {{"units", "degrees_east"}});
  for (int j = 0; j < ny; ++j) lat.values.push_back(40 + 0.1 * j);
  for (int i = 0; i < nx; ++i) lon.values.push_back(10 + 0.1 * i);
  f.vars.push_back(lat);
  f.vars.push_back(lon);
  Var uv[2] = {MakeVar("uos", {"time", "lat", "lon"}, {{"units", "m/s"}}),
               MakeVar("vos", {"time", "lat", "lon"}, {{"units", "m/s"}})};
  uv[0].text["standard_name"] = "eastward_sea_water_velocity";
  uv[1].text["standard_name"] = "northward_sea_water_velocity";
  for (int k = 0; k < nt; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        uv[0].values.push_back(u(k, j, i));
        uv[1].values.push_back(v(k, j, i));
      }
    }
  }
  f.vars.push_back(uv[0]);
  f.vars.push_back(uv[1]);
  return f;
}

float U(const Forecast& f, int k, int i, int j) {
  return f.flow.u_slice(k)[f.flow.grid().index(i, j)];
}
float V(const Forecast& f, int k, int i, int j) {
  return f.flow.v_slice(k)[f.flow.grid().index(i, j)];
}

std::string Meta(const Forecast& f, const std::string& key) {
  for (const auto& [k, v] : f.ingest_meta) {
    if (k == key) return v;
  }
  return "";
}

// ---- 1. Land stored as exact zeros (NEMO) ----

// 0.5 m/s east, 0.2 m/s north everywhere but a 2 x 3 block (i 1..2, j 2..4) that is exactly 0 at
// every step (NEMO land), and one calm node (i 4, j 0) that is 0 at step 1 only.
bool InZeroBlock(int j, int i) { return i >= 1 && i <= 2 && j >= 2 && j <= 4; }
File ZeroLandFile() {
  auto calm = [](int k, int j, int i) { return InZeroBlock(j, i) || (k == 1 && j == 0 && i == 4); };
  return RegularFile(
      3, 6, 5, [&](int k, int j, int i) { return calm(k, j, i) ? 0.0 : 0.5; },
      [&](int k, int j, int i) { return calm(k, j, i) ? 0.0 : 0.2; });
}

TEST(IngestLayoutsTest, ExactZerosAtEveryStepAreLand) {
  const std::string path = Write("zero_land", ZeroLandFile());
  absl::StatusOr<Forecast> f = ReadForecast({path}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  ASSERT_EQ(f->flow.grid().nlon, 5);
  ASSERT_EQ(f->flow.grid().nlat, 6);
  int land = 0;
  for (int j = 0; j < 6; ++j) {
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(f->flow.IsLandNode(i, j), InZeroBlock(j, i)) << i << "," << j;
      land += f->flow.IsLandNode(i, j);
    }
  }
  EXPECT_EQ(land, 6);
  // The calm node stays water, with its own values.
  EXPECT_FLOAT_EQ(U(*f, 1, 4, 0), 0.0f);
  EXPECT_FLOAT_EQ(U(*f, 0, 4, 0), 0.5f);
  EXPECT_FLOAT_EQ(V(*f, 2, 4, 0), 0.2f);
  EXPECT_EQ(Meta(*f, "ingest.zero_land_nodes"), "6");
  EXPECT_NE(Meta(*f, "ingest.zero_land_rule").find("--zero-is-water"), std::string::npos);

  ReadOptions water;
  water.zero_is_water = true;
  absl::StatusOr<Forecast> w = ReadForecast({path}, water);
  ASSERT_TRUE(w.ok()) << w.status();
  EXPECT_EQ(w->flow.land_fraction(), 0.0);
  EXPECT_TRUE(w->ingest_meta.empty());
}

TEST(IngestLayoutsTest, ZeroLandTestSpansEveryFileOfACycle) {
  // One step per file: the calm node is 0 in the second file only, the block in all three.
  std::vector<std::string> paths;
  for (int k = 0; k < 3; ++k) {
    auto calm = [k](int j, int i) { return InZeroBlock(j, i) || (k == 1 && j == 0 && i == 4); };
    File f = RegularFile(
        1, 6, 5, [&](int, int j, int i) { return calm(j, i) ? 0.0 : 0.5; },
        [&](int, int j, int i) { return calm(j, i) ? 0.0 : 0.2; });
    f.vars[0].values = {3.0 * k};
    paths.push_back(Write("zero_part" + std::to_string(k), f));
  }
  absl::StatusOr<Forecast> f = ReadForecast(paths, {});
  ASSERT_TRUE(f.ok()) << f.status();
  ASSERT_EQ(f->flow.num_times(), 3);
  EXPECT_FALSE(f->flow.IsLandNode(4, 0));
  EXPECT_TRUE(f->flow.IsLandNode(1, 2));
  EXPECT_EQ(Meta(*f, "ingest.zero_land_nodes"), "6");
}

TEST(IngestLayoutsTest, AllZeroFileNamesTheOverride) {
  const std::string path = Write("all_zero", RegularFile(
                                                 2, 3, 3, [](int, int, int) { return 0.0; },
                                                 [](int, int, int) { return 0.0; }));
  absl::StatusOr<Forecast> f = ReadForecast({path}, {});
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(IngestReasonName(f.status()), "ALL_LAND");
  EXPECT_NE(f.status().message().find("--zero-is-water"), std::string::npos) << f.status();
  // A file that declares fill-only land (our own writer's files) keeps still water as water.
  File declared = RegularFile(
      2, 3, 3, [](int, int, int) { return 0.0; }, [](int, int, int) { return 0.0; });
  declared.global["land_encoding"] = "fill";
  absl::StatusOr<Forecast> d = ReadForecast({Write("declared", declared)}, {});
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->flow.land_fraction(), 0.0);
}

// ---- 2. Invalid coordinates (NEMO's eliminated land processors) ----

// A curvilinear file (dims y, x; 2-D nav_lon/nav_lat) whose node (j, i) is at node(j, i), with
// eastward/northward components u(k, j, i), v(k, j, i).
File CurvilinearFile(int nt, int ny, int nx,
                     const std::function<std::pair<double, double>(int, int)>& node,
                     const std::function<double(int, int, int)>& u,
                     const std::function<double(int, int, int)>& v, const std::string& u_std,
                     const std::string& v_std) {
  File f;
  f.dims = {{"time", nt}, {"y", ny}, {"x", nx}};
  f.vars.push_back(TimeVar(nt));
  Var lat = MakeVar("nav_lat", {"y", "x"}, {{"units", "degrees_north"}});
  Var lon = MakeVar("nav_lon", {"y", "x"}, {{"units", "degrees_east"}});
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      lon.values.push_back(node(j, i).first);
      lat.values.push_back(node(j, i).second);
    }
  }
  f.vars.push_back(lat);
  f.vars.push_back(lon);
  Var uv[2] = {MakeVar("uo", {"time", "y", "x"}, {{"units", "m s-1"}}),
               MakeVar("vo", {"time", "y", "x"}, {{"units", "m s-1"}})};
  for (int c = 0; c < 2; ++c) {
    uv[c].text["coordinates"] = "nav_lon nav_lat";
    uv[c].nan_fill = true;
    const std::string& sn = c == 0 ? u_std : v_std;
    if (!sn.empty()) uv[c].text["standard_name"] = sn;
    for (int k = 0; k < nt; ++k) {
      for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) uv[c].values.push_back((c == 0 ? u : v)(k, j, i));
      }
    }
  }
  f.vars.push_back(uv[0]);
  f.vars.push_back(uv[1]);
  return f;
}

TEST(IngestLayoutsTest, OriginCoordinatesDoNotStretchTheGrid) {
  // A 0.1 deg grid over 20..21.9 E, 50..51.4 N stored with 2-D coordinates; a 4 x 5 block in one
  // corner (an eliminated land processor) has lon = lat = 0 and zero velocities (or garbage,
  // which is not range-checked there).
  for (const double junk : {0.0, 1e20}) {
    SCOPED_TRACE(junk);
    const int ny = 15, nx = 20;
    auto block = [](int j, int i) { return j >= 11 && i >= 15; };
    auto node = [&](int j, int i) {
      return block(j, i) ? std::make_pair(0.0, 0.0) : std::make_pair(20 + 0.1 * i, 50 + 0.1 * j);
    };
    const std::string path =
        Write("origin_block",
              CurvilinearFile(
                  2, ny, nx, node, [&](int, int j, int i) { return block(j, i) ? junk : 0.4; },
                  [&](int, int j, int i) { return block(j, i) ? 0.0 : -0.1; },
                  "eastward_sea_water_velocity", "northward_sea_water_velocity"));
    absl::StatusOr<Forecast> f = ReadForecast({path}, {});
    ASSERT_TRUE(f.ok()) << f.status();
    const LonLatGrid& g = f->flow.grid();
    // The hull and spacing of the valid points only (without the fix: lon0 = lat0 = 0, and a
    // spacing stretched by the 50-degree jumps).
    EXPECT_NEAR(g.lon0_deg, 20.0, 1e-9);
    EXPECT_NEAR(g.lat0_deg, 50.0, 1e-9);
    EXPECT_NEAR(g.dlon_deg, 0.1, 1e-9);
    EXPECT_NEAR(g.dlat_deg, 0.1, 1e-9);
    EXPECT_EQ(g.nlon, nx);
    EXPECT_EQ(g.nlat, ny);
    EXPECT_EQ(Meta(*f, "ingest.invalid_coordinate_nodes"), "20");
    // Water keeps its flow; the block's place (21.5.. E, 51.1.. N) is land, not water.
    EXPECT_FALSE(f->flow.IsLandNode(3, 3));
    EXPECT_NEAR(U(*f, 1, 3, 3), 0.4, 1e-6);
    EXPECT_NEAR(V(*f, 1, 3, 3), -0.1, 1e-6);
    EXPECT_TRUE(f->flow.IsLandNode(17, 13));
    EXPECT_TRUE(f->flow.IsLandNode(15, 11));  // corner of a cell touching the block
    EXPECT_FALSE(f->flow.IsLandNode(14, 10));
  }
}

TEST(IngestLayoutsTest, MergedCurvilinearFilesKeepTheirIngestMetadata) {
  // Two one-step files of one cycle, each with the (0, 0) block and a grid-relative frame.
  std::vector<std::string> paths;
  for (int k = 0; k < 2; ++k) {
    auto block = [](int j, int i) { return j >= 11 && i >= 15; };
    File f = CurvilinearFile(
        1, 15, 20,
        [&](int j, int i) {
          return block(j, i) ? std::make_pair(0.0, 0.0)
                             : std::make_pair(20 + 0.1 * i, 50 + 0.1 * j);
        },
        [&](int, int j, int i) { return block(j, i) ? 0.0 : 0.4; },
        [&](int, int j, int i) { return block(j, i) ? 0.0 : -0.1; }, "sea_water_x_velocity",
        "sea_water_y_velocity");
    f.vars[0].values = {3.0 * k};
    paths.push_back(Write("merge_part" + std::to_string(k), f));
  }
  absl::StatusOr<Forecast> f = ReadForecast(paths, {});
  ASSERT_TRUE(f.ok()) << f.status();
  ASSERT_EQ(f->flow.num_times(), 2);
  EXPECT_EQ(Meta(*f, "ingest.invalid_coordinate_nodes"), "20");
  EXPECT_EQ(Meta(*f, "ingest.vector_rotation"), "grid-relative, rotated by the grid direction");
  EXPECT_EQ(Meta(*f, "ingest.zero_land_nodes"), "");  // the block is invalid, not zero land
  EXPECT_NEAR(U(*f, 1, 3, 3), 0.4, 1e-6);  // a 0.1 deg lon/lat grid: its axes are east/north
  EXPECT_NEAR(V(*f, 1, 3, 3), -0.1, 1e-6);
}

TEST(IngestLayoutsTest, FillCoordinatesAreDroppedAndARealOriginNodeIsKept) {
  // A grid around (0, 0) (Gulf of Guinea): its node at exactly (0, 0) is real. Row 0 has fill
  // coordinates (-999) instead.
  const int ny = 6, nx = 6;
  auto node = [](int j, int i) {
    return j == 0 ? std::make_pair(-999.0, -999.0)
                  : std::make_pair(0.1 * (i - 2), 0.1 * (j - 3));  // exactly (0, 0) at j 3, i 2
  };
  File file = CurvilinearFile(
      1, ny, nx, node, [](int, int, int) { return 0.3; }, [](int, int, int) { return 0.0; },
      "eastward_sea_water_velocity", "northward_sea_water_velocity");
  const std::string path = Write("fill_coords", file);
  {
    int ncid = -1;
    NC_OK(nc_open(path.c_str(), NC_WRITE, &ncid));
    NC_OK(nc_redef(ncid));
    const double fill = -999;
    for (const char* name : {"nav_lat", "nav_lon"}) {
      int id = -1;
      NC_OK(nc_inq_varid(ncid, name, &id));
      NC_OK(nc_put_att_double(ncid, id, "missing_value", NC_DOUBLE, 1, &fill));
    }
    NC_OK(nc_close(ncid));
  }
  absl::StatusOr<Forecast> f = ReadForecast({path}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  const LonLatGrid& g = f->flow.grid();
  EXPECT_NEAR(g.lat0_deg, -0.2, 1e-9);
  EXPECT_NEAR(g.lon0_deg, -0.2, 1e-9);
  EXPECT_NEAR(g.dlon_deg, 0.1, 1e-9);
  EXPECT_EQ(Meta(*f, "ingest.invalid_coordinate_nodes"), "6");
  // The node at the origin is water.
  EXPECT_FALSE(f->flow.IsLandNode(2, 2));
  EXPECT_NEAR(U(*f, 0, 2, 2), 0.3, 1e-6);
}

// ---- 3. Vectors in east/north always ----

struct P3 {
  double x, y, z;
};
P3 Unit3(double lon_deg, double lat_deg) {
  const double lo = lon_deg * kDeg, la = lat_deg * kDeg;
  return {std::cos(la) * std::cos(lo), std::cos(la) * std::sin(lo), std::sin(la)};
}

// The true angle (radians from east, counter-clockwise) of the i axis of a grid given by a smooth
// map (j, i) -> (lon, lat): a derivative by a tiny step, projected on the local east/north plane.
double TrueAxisAngle(const std::function<std::pair<double, double>(double, double)>& map, double j,
                     double i) {
  const double h = 1e-5;
  const auto [lo1, la1] = map(j, i + h);
  const auto [lo0, la0] = map(j, i - h);
  const P3 a = Unit3(lo1, la1), b = Unit3(lo0, la0);
  const P3 d{a.x - b.x, a.y - b.y, a.z - b.z};
  const auto [lo, la] = map(j, i);
  const double l = lo * kDeg, p = la * kDeg;
  const double de = -std::sin(l) * d.x + std::cos(l) * d.y;
  const double dn =
      -std::sin(p) * std::cos(l) * d.x - std::sin(p) * std::sin(l) * d.y + std::cos(p) * d.z;
  return std::atan2(dn, de);
}

// Every water node of `f` carries 1 m/s towards the east within 0.5 deg and 1 %; returns how
// many water nodes there are.
int ExpectEastward(const Forecast& f) {
  const LonLatGrid& g = f.flow.grid();
  int water = 0;
  double worst = 0;
  for (int k = 0; k < f.flow.num_times(); ++k) {
    for (int j = 0; j < g.nlat; ++j) {
      for (int i = 0; i < g.nlon; ++i) {
        if (f.flow.IsLandNode(i, j)) continue;
        water += k == 0;
        const double u = U(f, k, i, j), v = V(f, k, i, j);
        const double dir = std::atan2(v, u) / kDeg;
        worst = std::max(worst, std::abs(dir));
        EXPECT_LT(std::abs(dir), 0.5)
            << "node " << i << "," << j << " at " << g.lon_deg(i) << "," << g.lat_deg(j);
        EXPECT_NEAR(std::hypot(u, v), 1.0, 0.01) << i << "," << j;
      }
    }
  }
  std::printf("%d water nodes, worst direction error %.3g deg\n", water, worst);
  return water;
}

// A grid rotated by 30 deg near the equator (locally conformal): node (j, i) at
// d * (i cos t - j sin t, i sin t + j cos t) from (5 E, 0 N).
std::pair<double, double> Rotated30(double j, double i) {
  const double t = 30 * kDeg, d = 0.1;
  const double x = d * (i * std::cos(t) - j * std::sin(t));
  const double y = d * (i * std::sin(t) + j * std::cos(t));
  return {5 + x / std::cos(y * kDeg), y};
}

// 1 m/s east as components along the grid's axes: cos(a), -sin(a) for an i axis a from east.
File EastwardOnGrid(const std::function<std::pair<double, double>(double, double)>& map, int ny,
                    int nx, const std::string& u_std, const std::string& v_std) {
  auto angle = [&](int j, int i) { return TrueAxisAngle(map, j, i); };
  return CurvilinearFile(
      2, ny, nx, [&](int j, int i) { return map(j, i); },
      [&](int, int j, int i) { return std::cos(angle(j, i)); },
      [&](int, int j, int i) { return -std::sin(angle(j, i)); }, u_std, v_std);
}

TEST(IngestLayoutsTest, GridRelativeOnARotatedGridReadsEastward) {
  const File f = EastwardOnGrid(Rotated30, 16, 20, "sea_water_x_velocity", "sea_water_y_velocity");
  absl::StatusOr<Forecast> r = ReadForecast({Write("rot30", f)}, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(ExpectEastward(*r), 100);
  EXPECT_EQ(Meta(*r, "ingest.vector_rotation"), "grid-relative, rotated by the grid direction");
  // Without the rotation the field would point 30 deg south of east.
  ReadOptions as_is;
  as_is.vector_frame = "east-north";
  absl::StatusOr<Forecast> wrong = ReadForecast({Write("rot30b", f)}, as_is);
  ASSERT_TRUE(wrong.ok()) << wrong.status();
  const LonLatGrid& g = wrong->flow.grid();
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      if (wrong->flow.IsLandNode(i, j)) continue;
      ASSERT_NEAR(std::atan2(V(*wrong, 0, i, j), U(*wrong, 0, i, j)) / kDeg, -30, 0.5);
    }
  }
}

TEST(IngestLayoutsTest, RomsAngleRotatesComponentsWithoutStandardNames) {
  // ROMS/CROCO: u, v along xi/eta, no standard_name, `angle` (radians) from east to xi. The
  // angle says 40 deg although the coordinates are those of the 30 deg grid: the variable wins.
  const int ny = 16, nx = 20;
  const double a = 40 * kDeg;
  File f = CurvilinearFile(
      1, ny, nx, [](int j, int i) { return Rotated30(j, i); },
      [a](int, int, int) { return std::cos(a); }, [a](int, int, int) { return -std::sin(a); }, "",
      "");
  Var angle = MakeVar("angle", {"y", "x"}, {{"units", "radians"}});
  angle.values.assign(ny * nx, a);
  f.vars.push_back(angle);
  absl::StatusOr<Forecast> r = ReadForecast({Write("roms_angle", f)}, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(ExpectEastward(*r), 100);
  EXPECT_EQ(Meta(*r, "ingest.vector_rotation"), "grid-relative, rotated by 'angle'");
}

// A polar grid (azimuthal equidistant about the North Pole), 50 km cells, 80.4 .. 88.2 N: node
// (j, i) at x = -400 + 50 i km, y = -1000 + 50 j km from the pole.
std::pair<double, double> Polar(double j, double i) {
  const double r_km = 6371.0088, x = -400 + 50 * i, y = -1000 + 50 * j;
  return {std::atan2(y, x) / kDeg, 90 - std::hypot(x, y) / r_km / kDeg};
}

TEST(IngestLayoutsTest, GridRelativeNearThePoleReadsEastward) {
  const File f = EastwardOnGrid(Polar, 17, 17, "x_sea_water_velocity", "y_sea_water_velocity");
  // The grid's i axis turns through more than 100 deg from east along its northern row.
  EXPECT_GT(std::abs(TrueAxisAngle(Polar, 16, 0) - TrueAxisAngle(Polar, 16, 16)) / kDeg, 100);
  absl::StatusOr<Forecast> r = ReadForecast({Write("polar", f)}, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(ExpectEastward(*r), 50);
  int north = 0;  // water nodes above 86 N, where the grid turns fastest
  const LonLatGrid& g = r->flow.grid();
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) north += g.lat_deg(j) > 86 && !r->flow.IsLandNode(i, j);
  }
  EXPECT_GT(north, 0);
}

TEST(IngestLayoutsTest, ProjectedXYInKmBesideLonLatReadsEastward) {
  // Polar stereographic style (OpenDrift): 1-D x/y in km with axis X/Y (once taken for lon/lat
  // degrees), 2-D lon/lat, x_/y_ components.
  File f = EastwardOnGrid(Polar, 17, 17, "x_sea_water_velocity", "y_sea_water_velocity");
  Var x = MakeVar("x", {"x"}, {{"units", "km"}, {"axis", "X"}});
  Var y = MakeVar("y", {"y"}, {{"units", "km"}, {"axis", "Y"}});
  for (int i = 0; i < 17; ++i) x.values.push_back(-400 + 50 * i);
  for (int j = 0; j < 17; ++j) y.values.push_back(-1000 + 50 * j);
  x.text["standard_name"] = "projection_x_coordinate";
  f.vars.push_back(x);
  f.vars.push_back(y);
  absl::StatusOr<Forecast> r = ReadForecast({Write("polar_xy", f)}, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(r->flow.grid().lat0_deg, 80.0);  // real latitudes, not kilometres
  EXPECT_GT(ExpectEastward(*r), 50);
}

TEST(IngestLayoutsTest, GridRelativeOnALonLatGridIsEastNorthInAnyStorageOrder) {
  // x_/y_ components on a 1-D lon/lat grid stored north to south: CF's y component is positive
  // towards increasing latitude, so 0.2 north stays 0.2 north (no mirroring).
  File f = RegularFile(
      2, 4, 3, [](int, int, int) { return 0.3; }, [](int, int j, int) { return 0.2 + 0.01 * j; });
  std::reverse(f.vars[1].values.begin(), f.vars[1].values.end());  // lat 40.3 .. 40.0
  f.vars[3].text["standard_name"] = "x_sea_water_velocity";
  f.vars[4].text["standard_name"] = "y_sea_water_velocity";
  absl::StatusOr<Forecast> r = ReadForecast({Write("ns_grid", f)}, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_NEAR(U(*r, 1, 0, 0), 0.3, 1e-6);
  EXPECT_NEAR(V(*r, 1, 0, 0), 0.23, 1e-6);  // southern row = file row 3
  EXPECT_NEAR(V(*r, 1, 0, 3), 0.20, 1e-6);
}

TEST(IngestLayoutsTest, CurvilinearWithoutAFrameIsRefusedNamingTheFix) {
  const File f = CurvilinearFile(
      1, 16, 20, [](int j, int i) { return Rotated30(j, i); }, [](int, int, int) { return 0.5; },
      [](int, int, int) { return 0.1; }, "", "");
  const std::string path = Write("no_frame", f);
  absl::StatusOr<Forecast> r = ReadForecast({path}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(IngestReasonName(r.status()), "UNSUPPORTED");
  EXPECT_NE(r.status().message().find("--vector-frame"), std::string::npos) << r.status();
  EXPECT_NE(r.status().message().find("standard_name"), std::string::npos) << r.status();
  ReadOptions grid;
  grid.vector_frame = "grid";
  EXPECT_TRUE(ReadForecast({path}, grid).ok());
}

// ---- 4. Staggering detected from the coordinates ----

// NEMO-style U and V on the same dimensions (y, x) but on their own coordinates: nav_lon_u/
// nav_lat_u and nav_lon_v/nav_lat_v, `offset` cells apart.
File TwoPointFile(double offset) {
  const int ny = 6, nx = 8;
  File f = CurvilinearFile(
      1, ny, nx, [](int j, int i) { return std::make_pair(10 + 0.25 * i, 50 + 0.25 * j); },
      [](int, int, int) { return 0.5; }, [](int, int, int) { return 0.0; },
      "eastward_sea_water_velocity", "northward_sea_water_velocity");
  f.vars[1].name = "nav_lat_u";
  f.vars[2].name = "nav_lon_u";
  Var lat_v = f.vars[1], lon_v = f.vars[2];
  lat_v.name = "nav_lat_v";
  lon_v.name = "nav_lon_v";
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      f.vars[2].values[j * nx + i] += 0.25 * offset;  // U points: half a cell east
      lat_v.values[j * nx + i] += 0.25 * offset;      // V points: half a cell north
    }
  }
  f.vars.push_back(lat_v);
  f.vars.push_back(lon_v);
  f.vars[3].text["coordinates"] = "nav_lon_u nav_lat_u";
  f.vars[4].text["coordinates"] = "nav_lon_v nav_lat_v";
  return f;
}

TEST(IngestLayoutsTest, RomsStaggeredDimensionsNameTheWayOut) {
  // ROMS: u(time, eta_u, xi_u), v(time, eta_v, xi_v).
  File f;
  f.dims = {{"time", 1}, {"eta_u", 3}, {"xi_u", 3}, {"eta_v", 2}, {"xi_v", 4}};
  f.vars = {TimeVar(1), MakeVar("u", {"time", "eta_u", "xi_u"}),
            MakeVar("v", {"time", "eta_v", "xi_v"})};
  f.vars[1].values.assign(9, 0.1);
  f.vars[2].values.assign(8, 0.1);
  absl::StatusOr<Forecast> r = ReadForecast({Write("roms_cgrid", f)}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(IngestReasonName(r.status()), "STAGGERED_GRID");
  EXPECT_NE(r.status().message().find("--u-var/--v-var"), std::string::npos) << r.status();
  EXPECT_NE(r.status().message().find("interpolate u and v onto one set of points"),
            std::string::npos)
      << r.status();
}

TEST(IngestLayoutsTest, HalfCellOffsetCoordinatesAreAStaggeredGrid) {
  absl::StatusOr<Forecast> r = ReadForecast({Write("cgrid", TwoPointFile(0.5))}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(IngestReasonName(r.status()), "STAGGERED_GRID");
  const std::string m(r.status().message());
  EXPECT_NE(m.find("unsupported: staggered C-grid"), std::string::npos) << m;
  EXPECT_NE(m.find("nav_lon_u/nav_lat_u"), std::string::npos) << m;
  EXPECT_NE(m.find("nav_lon_v/nav_lat_v"), std::string::npos) << m;
  EXPECT_NE(m.find("0.125 deg"), std::string::npos) << m;
  // Two copies of the same coordinates are collocated: accepted, flow as written.
  absl::StatusOr<Forecast> same = ReadForecast({Write("cgrid0", TwoPointFile(0.0))}, {});
  ASSERT_TRUE(same.ok()) << same.status();
  EXPECT_NEAR(U(*same, 0, 2, 2), 0.5, 1e-6);
}

// NEMO-style C-grid in one file: T points nav_lon/nav_lat (0.25 deg), U points half a cell east,
// V points half a cell north; u = 0.2 + 0.1 (lon - 10), v = -0.1 + 0.05 (lat - 50) on their own
// points, and land T cells (j 3..4, i 5..6) whose faces are 0 (umask = tmask(i) tmask(i+1)).
TEST(IngestLayoutsTest, NemoCGridWithTPointsIsAveragedOntoTheTPoints) {
  // sd = +1: NEMO (U east of T, V north of T); sd = -1: faces on the west/south sides.
  for (const int sd : {1, -1}) {
    SCOPED_TRACE(sd);
    const int ny = 8, nx = 10;
    auto land = [](int j, int i) { return j >= 3 && j <= 4 && i >= 5 && i <= 6; };
    auto t = [](double j, double i) { return std::make_pair(10 + 0.25 * i, 50 + 0.25 * j); };
    auto fu = [](double lon) { return 0.2 + 0.1 * (lon - 10); };
    auto fv = [](double lat) { return -0.1 + 0.05 * (lat - 50); };
    File f = CurvilinearFile(
        1, ny, nx, [&](int j, int i) { return t(j, i); },
        [&](int, int j, int i) {
          return land(j, i) || land(j, i + sd) ? 0.0 : fu(t(j, i + 0.5 * sd).first);
        },
        [&](int, int j, int i) {
          return land(j, i) || land(j + sd, i) ? 0.0 : fv(t(j + 0.5 * sd, i).second);
        },
        "eastward_sea_water_velocity", "northward_sea_water_velocity");
    Var pts[4] = {MakeVar("nav_lon_u", {"y", "x"}, {{"units", "degrees_east"}}),
                  MakeVar("nav_lat_u", {"y", "x"}, {{"units", "degrees_north"}}),
                  MakeVar("nav_lon_v", {"y", "x"}, {{"units", "degrees_east"}}),
                  MakeVar("nav_lat_v", {"y", "x"}, {{"units", "degrees_north"}})};
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        pts[0].values.push_back(t(j, i + 0.5 * sd).first);
        pts[1].values.push_back(t(j, i + 0.5 * sd).second);
        pts[2].values.push_back(t(j + 0.5 * sd, i).first);
        pts[3].values.push_back(t(j + 0.5 * sd, i).second);
      }
    }
    for (const Var& p : pts) f.vars.push_back(p);
    f.vars[3].text["coordinates"] = "nav_lon_u nav_lat_u";
    f.vars[4].text["coordinates"] = "nav_lon_v nav_lat_v";
    absl::StatusOr<Forecast> r = ReadForecast({Write("cgrid" + std::to_string(sd + 1), f)}, {});
    ASSERT_TRUE(r.ok()) << r.status();
    const LonLatGrid& g = r->flow.grid();
    EXPECT_NEAR(g.lon0_deg, 10, 1e-9);  // the T points' grid
    EXPECT_NEAR(g.lat0_deg, 50, 1e-9);
    EXPECT_NEAR(g.dlon_deg, 0.25, 1e-9);
    EXPECT_NE(Meta(*r, "ingest.destaggered").find("nav_lon/nav_lat"), std::string::npos);
    // Ocean T points carry the field at the T point (not at a face, 0.0125 m/s off).
    for (const auto& [i, j] : {std::pair{2, 6}, std::pair{7, 2}, std::pair{3, 2}}) {
      SCOPED_TRACE(testing::Message() << i << "," << j);
      ASSERT_FALSE(r->flow.IsLandNode(i, j));
      EXPECT_NEAR(U(*r, 0, i, j), fu(t(j, i).first), 1e-6);
      EXPECT_NEAR(V(*r, 0, i, j), fv(t(j, i).second), 1e-6);
    }
    // Land T cells (all faces 0) are land; so is the edge column without its second face.
    EXPECT_TRUE(r->flow.IsLandNode(5, 3));
    EXPECT_TRUE(r->flow.IsLandNode(6, 4));
    EXPECT_TRUE(r->flow.IsLandNode(sd > 0 ? 0 : nx - 1, 5));
  }
}

// ---- 5. Readable CF ----

TEST(IngestLayoutsTest, NamesAndUnitAttributesInAnyCase) {
  for (const auto& [u_name, v_name] : {std::pair<std::string, std::string>{"U", "V"},
                                       std::pair<std::string, std::string>{"UVEL", "VVEL"}}) {
    SCOPED_TRACE(u_name);
    File f = RegularFile(
        2, 3, 4, [](int, int, int) { return 50.0; }, [](int, int, int) { return -20.0; });
    f.vars[0].text = {{"Unit", "hours since 2024-01-01"}};  // time
    f.vars[3].name = u_name;
    f.vars[4].name = v_name;
    for (int c : {3, 4}) f.vars[c].text = {{"UNITS", "cm/s"}};  // no standard_name
    absl::StatusOr<Forecast> r = ReadForecast({Write("case_" + u_name, f)}, {});
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_NEAR(U(*r, 1, 2, 1), 0.5, 1e-6);  // cm/s understood from UNITS
    EXPECT_NEAR(V(*r, 1, 2, 1), -0.2, 1e-6);
    EXPECT_DOUBLE_EQ(r->flow.times_unix_s()[1] - r->flow.times_unix_s()[0], 3 * 3600.0);
    EXPECT_DOUBLE_EQ(r->flow.times_unix_s()[0], 1704067200);  // 2024-01-01T00:00:00Z from "Unit"
  }
}

TEST(IngestLayoutsTest, RegularSpacingToleranceIsRelativeToTheSpacing) {
  // 1/12 deg latitudes from float32 arithmetic, stored as float64: node 5 is 1.1e-5 deg off (the
  // issue's 48.083344 for 48.083333); accepted. 1 % of a cell off is not a regular grid.
  for (const double err : {1.1e-5, 0.01 / 12}) {
    SCOPED_TRACE(err);
    File f = RegularFile(
        1, 9, 4, [](int, int, int) { return 0.3; }, [](int, int, int) { return 0.0; });
    for (int j = 0; j < 9; ++j) f.vars[1].values[j] = 48 + j / 12.0 + (j == 5 ? err : 0.0);
    absl::StatusOr<Forecast> r = ReadForecast({Write("spacing", f)}, {});
    if (err < 1e-4) {
      ASSERT_TRUE(r.ok()) << r.status();
      EXPECT_NEAR(r->flow.grid().dlat_deg, 1 / 12.0, 1e-12);
      EXPECT_NEAR(r->flow.grid().lat0_deg, 48, 1e-12);
    } else {
      ASSERT_FALSE(r.ok());
      EXPECT_NE(r.status().message().find("not regularly spaced"), std::string::npos);
    }
  }
}

TEST(IngestLayoutsTest, UnstructuredMeshIsRefusedAsSuch) {
  // FESOM-style: u(time, nod2), lon(nod2), lat(nod2).
  File f;
  const int n = 12;
  f.dims = {{"time", 1}, {"nod2", n}};
  f.vars.push_back(TimeVar(1));
  Var lon = MakeVar("lon", {"nod2"}, {{"units", "degrees_east"}});
  Var lat = MakeVar("lat", {"nod2"}, {{"units", "degrees_north"}});
  Var u = MakeVar("u", {"time", "nod2"}, {{"units", "m/s"}});
  Var v = MakeVar("v", {"time", "nod2"}, {{"units", "m/s"}});
  for (int q = 0; q < n; ++q) {
    lon.values.push_back(q * 0.37);
    lat.values.push_back(50 + q * 0.21);
    u.values.push_back(0.1);
    v.values.push_back(0.0);
  }
  f.vars = {f.vars[0], lon, lat, u, v};
  absl::StatusOr<Forecast> r = ReadForecast({Write("fesom", f)}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(IngestReasonName(r.status()), "UNSUPPORTED");
  EXPECT_NE(r.status().message().find("unsupported: unstructured mesh (FESOM, ADCIRC"),
            std::string::npos)
      << r.status();
}

// ---- The CLI: the note, the stored metadata and the override ----

class IngestLayoutsCliTest : public test::CliFixture {};

TEST_F(IngestLayoutsCliTest, IngestRecordsZeroLandAndTakesZeroIsWater) {
  const std::string file = Path("zero_land.nc");
  WriteFile(file, ZeroLandFile());
  test::RunResult r = RunOk({"ingest", file, "--data-dir", Path("d1")});
  EXPECT_NE(r.err.find("note: ingest.zero_land_nodes = 6"), std::string::npos) << r.err;
  // Stored with the forecast.
  int blobs = 0;
  for (const auto& e : std::filesystem::directory_iterator(Path("d1") + "/blobs")) {
    absl::StatusOr<std::shared_ptr<const storage::MappedBlob>> b =
        storage::MappedBlob::Open(e.path().string());
    ASSERT_TRUE(b.ok()) << b.status();
    absl::StatusOr<Forecast> fc = storage::ForecastFromBlob(**b);
    ASSERT_TRUE(fc.ok()) << fc.status();
    EXPECT_EQ(Meta(*fc, "ingest.zero_land_nodes"), "6");
    EXPECT_TRUE(fc->flow.IsLandNode(1, 2));
    EXPECT_FALSE(fc->flow.IsLandNode(4, 0));
    ++blobs;
  }
  EXPECT_EQ(blobs, 1);
  test::RunResult w = RunOk({"ingest", file, "--data-dir", Path("d2"), "--zero-is-water"});
  EXPECT_EQ(w.err.find("zero_land"), std::string::npos) << w.err;

  const std::string still = Path("all_zero.nc");
  WriteFile(still,
            RegularFile(
                2, 3, 3, [](int, int, int) { return 0.0; }, [](int, int, int) { return 0.0; }));
  test::RunResult bad = Run({"ingest", still, "--data-dir", Path("d3")});
  EXPECT_TRUE(bad.exited && bad.exit_code != 0) << bad.err;
  EXPECT_NE(bad.err.find("ALL_LAND"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("--zero-is-water"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace hh
