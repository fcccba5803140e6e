// Small NetCDF files in model-output layouts for the reader tests (tests/ingest_*_test.cc):
// a File is dimensions, variables (text attributes, values in file order) and global attributes,
// written with the NetCDF C API into the test's temp dir. The builders give a regular lon/lat file
// and a curvilinear one (2-D nav_lon/nav_lat) with flows given as functions of (k, j, i).
#ifndef HITCHHIKE_TESTS_INGEST_LAYOUT_FILES_H_
#define HITCHHIKE_TESTS_INGEST_LAYOUT_FILES_H_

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

namespace hh::test {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180;
inline constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// A variable: its dimensions (names), text attributes and values in file order.
struct Var {
  std::string name;
  std::vector<std::string> dims;
  std::map<std::string, std::string> text;
  std::vector<double> values;
  nc_type type = NC_DOUBLE;
  bool nan_fill = false;  // _FillValue NaN
};

inline Var MakeVar(std::string name, std::vector<std::string> dims,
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

inline void WriteFile(const std::string& path, const File& f) {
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

inline std::string Write(const std::string& name, const File& f) {
  const std::string path = test::TestTempDir() + "/" + name + ".nc";
  WriteFile(path, f);
  return path;
}

inline Var TimeVar(int nt, const std::string& units_att = "units") {
  Var t = MakeVar("time", {"time"}, {{units_att, "hours since 2024-01-01"}});
  for (int k = 0; k < nt; ++k) t.values.push_back(3.0 * k);
  return t;
}

// A regular lon/lat file: lon 10 + 0.1 i (nx), lat 40 + 0.1 j (ny), nt steps every 3 h, u and v
// from functions of (k, j, i).
inline File RegularFile(int nt, int ny, int nx, const std::function<double(int, int, int)>& u,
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

inline float U(const Forecast& f, int k, int i, int j) {
  return f.flow.u_slice(k)[f.flow.grid().index(i, j)];
}
inline float V(const Forecast& f, int k, int i, int j) {
  return f.flow.v_slice(k)[f.flow.grid().index(i, j)];
}

inline std::string Meta(const Forecast& f, const std::string& key) {
  for (const auto& [k, v] : f.ingest_meta) {
    if (k == key) return v;
  }
  return "";
}

// A curvilinear file (dims y, x; 2-D nav_lon/nav_lat) whose node (j, i) is at node(j, i), with
// eastward/northward components u(k, j, i), v(k, j, i).
inline File CurvilinearFile(int nt, int ny, int nx,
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

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_INGEST_LAYOUT_FILES_H_
