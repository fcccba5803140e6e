// Synthetic files on CF grid_mapping grids (1-D projected or rotated axes, no 2-D lon/lat) and in
// POP's layout (ULONG/ULAT, ANGLE, UVEL/VVEL in cm/s), for tests/ingest_projection_test.cc. Each
// carries a known flow: 1 m/s towards true east everywhere, written in the grid's own frame, so a
// reader that does not rotate, or rotates the wrong way, reads it as something else.
#ifndef HITCHHIKE_TESTS_INGEST_PROJECTION_FILES_H_
#define HITCHHIKE_TESTS_INGEST_PROJECTION_FILES_H_

#include <netcdf.h>

#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "server/ingest/projection.h"
#include "tests/ingest_layout_files.h"

namespace hh::test {

// Numeric attributes added to a written file (CF grid_mapping parameters are numbers).
using NumAtts = std::map<std::string, std::map<std::string, std::vector<double>>>;

inline void PutNumAtts(const std::string& path, const NumAtts& atts) {
  int ncid = -1;
  NC_OK(nc_open(path.c_str(), NC_WRITE, &ncid));
  NC_OK(nc_redef(ncid));
  for (const auto& [var, list] : atts) {
    int id = -1;
    NC_OK(nc_inq_varid(ncid, var.c_str(), &id));
    for (const auto& [name, values] : list) {
      NC_OK(nc_put_att_double(ncid, id, name.c_str(), NC_DOUBLE, values.size(), values.data()));
    }
  }
  NC_OK(nc_close(ncid));
}

// The direction of true east at (lon, lat) in the projection's (x, y) frame, as a unit vector:
// a small step east, mapped forward (all three supported mappings are conformal).
inline std::pair<double, double> EastInGrid(const ingest::Projection& p, double lon, double lat) {
  const double step = 1e-4 / std::max(std::cos(lat * kDeg), 1e-6);
  const auto [x0, y0] = p.Forward(lon, lat);
  const auto [x1, y1] = p.Forward(lon + step, lat);
  double dx = x1 - x0, dy = y1 - y0;
  if (p.Describe() == "rotated_latitude_longitude") {  // rotated degrees: scale lon by cos(lat)
    dx = std::remainder(dx, 360.0) * std::cos(y0 * kDeg);
  }
  const double norm = std::hypot(dx, dy);
  return {dx / norm, dy / norm};
}

struct MappedSpec {
  std::map<std::string, std::string> mapping_text;  // grid_mapping_name, ...
  std::map<std::string, std::vector<double>> mapping_num;
  std::vector<double> x, y;  // axis values in file units
  std::string x_units = "m", y_units = "m";
  std::string x_std = "projection_x_coordinate", y_std = "projection_y_coordinate";
  double to_projection = 1;  // file units -> the projection's units (1000 for km)
  std::string u_std = "sea_water_x_velocity", v_std = "sea_water_y_velocity";
  std::string u_name = "u", v_name = "v";
  // Land: true where the node is land (written as NaN).
  std::function<bool(double lon, double lat)> land = [](double, double) { return false; };
};

// A file (time, y, x) with 2 steps of 1 m/s true east written as grid components, plus `crs`.
inline std::string WriteMappedFile(const std::string& name, const MappedSpec& s) {
  ingest::MappingParams params;
  File f;
  const int nx = static_cast<int>(s.x.size()), ny = static_cast<int>(s.y.size()), nt = 2;
  f.dims = {{"time", nt}, {"y", ny}, {"x", nx}};
  f.vars.push_back(TimeVar(nt));
  Var x = MakeVar("x", {"x"}, {{"units", s.x_units}, {"standard_name", s.x_std}});
  Var y = MakeVar("y", {"y"}, {{"units", s.y_units}, {"standard_name", s.y_std}});
  x.values = s.x;
  y.values = s.y;
  f.vars.push_back(x);
  f.vars.push_back(y);
  Var crs = MakeVar("crs", {}, s.mapping_text);
  crs.type = NC_INT;
  f.vars.push_back(crs);
  Var uv[2] = {
      MakeVar(s.u_name, {"time", "y", "x"}, {{"units", "m s-1"}, {"grid_mapping", "crs"}}),
      MakeVar(s.v_name, {"time", "y", "x"}, {{"units", "m s-1"}, {"grid_mapping", "crs"}})};
  uv[0].nan_fill = uv[1].nan_fill = true;
  if (!s.u_std.empty()) uv[0].text["standard_name"] = s.u_std;
  if (!s.v_std.empty()) uv[1].text["standard_name"] = s.v_std;
  // The test's own projection (projection_test.cc checks it against published values).
  params.name = s.mapping_text.at("grid_mapping_name");
  auto num = [&s](const char* k, double fallback) {
    auto it = s.mapping_num.find(k);
    return it == s.mapping_num.end() ? fallback : it->second[0];
  };
  params.earth_radius_m = num("earth_radius", 0);
  params.semi_major_m = num("semi_major_axis", 0);
  params.inverse_flattening = num("inverse_flattening", 0);
  params.false_easting_m = num("false_easting", 0);
  params.false_northing_m = num("false_northing", 0);
  if (auto it = s.mapping_num.find("standard_parallel"); it != s.mapping_num.end()) {
    params.standard_parallel_deg = it->second;
  }
  params.origin_latitude_deg = num("latitude_of_projection_origin", 0);
  params.central_longitude_deg =
      num(params.name == "polar_stereographic" ? "straight_vertical_longitude_from_pole"
                                               : "longitude_of_central_meridian",
          0);
  params.pole_latitude_deg = num("grid_north_pole_latitude", 90);
  params.pole_longitude_deg = num("grid_north_pole_longitude", 0);
  absl::StatusOr<ingest::Projection> proj = ingest::MakeProjection(params);
  EXPECT_TRUE(proj.ok()) << proj.status();
  for (int k = 0; k < nt; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const auto [lon, lat] = proj->Inverse(s.x[i] * s.to_projection, s.y[j] * s.to_projection);
        double ue = kNan, vn = kNan;
        if (!s.land(lon, lat) && std::abs(lat) < 89.99) {
          std::tie(ue, vn) = EastInGrid(*proj, lon, lat);
        }
        uv[0].values.push_back(ue);
        uv[1].values.push_back(vn);
      }
    }
  }
  f.vars.push_back(uv[0]);
  f.vars.push_back(uv[1]);
  const std::string path = Write(name, f);
  PutNumAtts(path, {{"crs", s.mapping_num}});
  return path;
}

// The forecast's node nearest (lon, lat) (longitudes compared modulo 360), or -1 outside it.
inline int NodeNear(const Forecast& f, double lon, double lat) {
  const LonLatGrid& g = f.flow.grid();
  for (double l : {lon, lon - 360, lon + 360, lon - 720, lon + 720}) {
    const int i = static_cast<int>(std::lround((l - g.lon0_deg) / g.dlon_deg));
    const int j = static_cast<int>(std::lround((lat - g.lat0_deg) / g.dlat_deg));
    if (i >= 0 && i < g.nlon && j >= 0 && j < g.nlat) return static_cast<int>(g.index(i, j));
  }
  return -1;
}

// Checks every ocean node of step k: 1 m/s within 2 %, towards east within 0.5 deg. Returns the
// number of ocean nodes checked.
inline int ExpectEastward(const Forecast& f, int k, double max_lat = 89.0) {
  const LonLatGrid& g = f.flow.grid();
  int checked = 0, bad = 0;
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      const size_t q = g.index(i, j);
      if (f.flow.land_mask()[q] || std::abs(g.lat_deg(j)) > max_lat) continue;
      const double u = f.flow.u_slice(k)[q], v = f.flow.v_slice(k)[q];
      const double dir_deg = std::atan2(v, u) / kDeg;
      ++checked;
      if (std::abs(dir_deg) > 0.5 || std::abs(std::hypot(u, v) - 1.0) > 0.02) {
        if (++bad <= 5) {
          ADD_FAILURE() << "node lon " << g.lon_deg(i) << " lat " << g.lat_deg(j) << ": u " << u
                        << " v " << v << " (" << dir_deg << " deg from east)";
        }
      }
    }
  }
  EXPECT_EQ(bad, 0) << "of " << checked << " ocean nodes";
  return checked;
}

// POP: (nlat, nlon) with ULONG/ULAT in radians (or degrees), ANGLE in radians, UVEL/VVEL in cm/s
// along the grid's axes, optionally a depth z_t and no time axis. The grid is a lon/lat grid
// turned by `angle_deg`; the flow is 1 m/s true east; nodes where land() is true are 0 (POP's
// land at U points).
struct PopSpec {
  int ny = 30, nx = 40;
  double angle_deg = 35;
  bool radians = true;
  bool with_time = false;
  std::function<bool(int j, int i)> land = [](int, int) { return false; };
};

inline std::string WritePopFile(const std::string& name, const PopSpec& s) {
  File f;
  f.dims = {{"z_t", 2}, {"nlat", s.ny}, {"nlon", s.nx}};
  if (s.with_time) f.dims.insert(f.dims.begin(), {"time", 1});
  if (s.with_time) f.vars.push_back(TimeVar(1));
  Var z = MakeVar("z_t", {"z_t"}, {{"units", "centimeters"}});
  z.values = {500, 1500};
  f.vars.push_back(z);
  const std::string unit = s.radians ? "radians" : "degrees";
  Var lon = MakeVar("ULONG", {"nlat", "nlon"}, {{"units", s.radians ? "radians" : "degrees_east"}});
  Var lat = MakeVar("ULAT", {"nlat", "nlon"}, {{"units", s.radians ? "radians" : "degrees_north"}});
  Var angle = MakeVar("ANGLE", {"nlat", "nlon"}, {{"units", "radians"}});
  const double a = s.angle_deg * kDeg, scale = s.radians ? kDeg : 1.0;
  for (int j = 0; j < s.ny; ++j) {
    for (int i = 0; i < s.nx; ++i) {
      lon.values.push_back((200 + 0.2 * (i * std::cos(a) - j * std::sin(a))) * scale);
      lat.values.push_back((20 + 0.2 * (i * std::sin(a) + j * std::cos(a))) * scale);
      angle.values.push_back(a);
    }
  }
  f.vars.push_back(lon);
  f.vars.push_back(lat);
  f.vars.push_back(angle);
  std::vector<std::string> dims = {"z_t", "nlat", "nlon"};
  if (s.with_time) dims.insert(dims.begin(), "time");
  Var uv[2] = {MakeVar("UVEL", dims, {{"units", "centimeter/s"}}),
               MakeVar("VVEL", dims, {{"units", "centimeter/s"}})};
  uv[0].text["long_name"] = "Velocity in grid-x direction";
  uv[1].text["long_name"] = "Velocity in grid-y direction";
  for (int level = 0; level < 2; ++level) {
    for (int j = 0; j < s.ny; ++j) {
      for (int i = 0; i < s.nx; ++i) {
        const bool dry = s.land(j, i);
        // Grid components of 100 cm/s east: east = u cos A - v sin A, north = u sin A + v cos A.
        uv[0].values.push_back(dry ? 0.0 : 100 * std::cos(a) * (level == 0 ? 1 : 0.5));
        uv[1].values.push_back(dry ? 0.0 : -100 * std::sin(a) * (level == 0 ? 1 : 0.5));
      }
    }
  }
  f.vars.push_back(uv[0]);
  f.vars.push_back(uv[1]);
  return Write(name, f);
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_INGEST_PROJECTION_FILES_H_
