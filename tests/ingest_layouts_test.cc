// Model-output layouts through ReadForecast (issue 12): small synthetic files written here with
// the NetCDF C API, each with a KNOWN flow (direction, speed, land) whose read-back is asserted.
#include <netcdf.h>

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "server/ingest/errors.h"
#include "server/ingest/reader.h"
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
  // corner (an eliminated land processor) has lon = lat = 0 and zero velocities.
  const int ny = 15, nx = 20;
  auto block = [](int j, int i) { return j >= 11 && i >= 15; };
  auto node = [&](int j, int i) {
    return block(j, i) ? std::make_pair(0.0, 0.0) : std::make_pair(20 + 0.1 * i, 50 + 0.1 * j);
  };
  const std::string path =
      Write("origin_block",
            CurvilinearFile(
                2, ny, nx, node, [&](int, int j, int i) { return block(j, i) ? 0.0 : 0.4; },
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

}  // namespace
}  // namespace hh
