// Synthetic C-grid files for tests/ingest_cgrid_test.cc: a NEMO run split into grid_U, grid_V
// and mesh_mask files, and a ROMS history file, both on a grid rotated by a known angle, with a
// land block given by the masks and a known uniform flow (written as grid-relative face
// components). Built on tests/ingest_layout_files.h's File/Var writer.
#ifndef HITCHHIKE_TESTS_INGEST_CGRID_FILES_H_
#define HITCHHIKE_TESTS_INGEST_CGRID_FILES_H_

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "tests/ingest_layout_files.h"

namespace hh::test {

// Node (j, i), fractional, of a grid whose i axis points theta_deg counter-clockwise from east
// everywhere: a rotated regular grid in Mercator coordinates (conformal, so the angle holds at
// every node and the grid stays orthogonal), cell_deg in Mercator (equatorial) degrees.
struct RotatedGrid {
  int ny = 12, nx = 14;
  double lon0 = 10, lat0 = 50, cell_deg = 0.05, theta_deg = 30;
  // The land block of centre points: rows j0..j1, columns i0..i1.
  int j0 = 4, j1 = 6, i0 = 5, i1 = 7;

  static double Merc(double lat) { return std::log(std::tan(kPi / 4 + lat * kDeg / 2)) / kDeg; }
  static double InvMerc(double y) { return (2 * std::atan(std::exp(y * kDeg)) - kPi / 2) / kDeg; }
  std::pair<double, double> At(double j, double i) const {
    const double th = theta_deg * kDeg;
    const double x = cell_deg * (i * std::cos(th) - j * std::sin(th));
    const double y = cell_deg * (i * std::sin(th) + j * std::cos(th));
    return {lon0 + x, InvMerc(Merc(lat0) + y)};
  }
  // The fractional (j, i) of a point, inverting At.
  std::pair<double, double> Index(double lon, double lat) const {
    const double th = theta_deg * kDeg;
    const double x = (lon - lon0) / cell_deg, y = (Merc(lat) - Merc(lat0)) / cell_deg;
    return {-x * std::sin(th) + y * std::cos(th), x * std::cos(th) + y * std::sin(th)};
  }
  bool Land(int j, int i) const { return j >= j0 && j <= j1 && i >= i0 && i <= i1; }
  // The grid-relative components (along i, along j) of an east/north flow.
  std::pair<double, double> GridComponents(double east, double north) const {
    const double th = theta_deg * kDeg;
    return {east * std::cos(th) + north * std::sin(th),
            -east * std::sin(th) + north * std::cos(th)};
  }
};

// A 2-D variable over (dims...) of a function of (j, i), repeated over `reps` leading elements.
inline Var Field2(const std::string& name, std::vector<std::string> dims, int ny, int nx, int reps,
                  const std::function<double(int, int, int)>& f,
                  std::map<std::string, std::string> text = {}) {
  Var v = MakeVar(name, std::move(dims), std::move(text));
  for (int r = 0; r < reps; ++r) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) v.values.push_back(f(r, j, i));
    }
  }
  return v;
}

// NEMO: mesh_mask (glamt/gphit, glamu/..., tmask/umask/vmask over (t, z, y, x)), grid_U (uo on
// U points, nav_lon/nav_lat the U points) and grid_V. U(j, i) is east of T(j, i), V(j, i) north.
// The surface level (depth 0.5 m, level 0) holds (east, north) as grid components; the level
// below holds a different flow. Closed faces hold 0, as NEMO writes them.
struct NemoFiles {
  File mesh, u, v;
};

inline NemoFiles MakeNemo(const RotatedGrid& g, int nt, double east, double north) {
  const int ny = g.ny, nx = g.nx;
  NemoFiles out;
  out.mesh.dims = {{"t", 1}, {"z", 2}, {"y", ny}, {"x", nx}};
  const double dj[3] = {0, 0, 0.5}, di[3] = {0, 0.5, 0};
  const char* const kP[3] = {"t", "u", "v"};
  for (int p = 0; p < 3; ++p) {
    out.mesh.vars.push_back(
        Field2(std::string("glam") + kP[p], {"t", "y", "x"}, ny, nx, 1,
               [&](int, int j, int i) { return g.At(j + dj[p], i + di[p]).first; }));
    out.mesh.vars.push_back(
        Field2(std::string("gphi") + kP[p], {"t", "y", "x"}, ny, nx, 1,
               [&](int, int j, int i) { return g.At(j + dj[p], i + di[p]).second; }));
  }
  auto wet = [&](int j, int i) { return j >= 0 && j < ny && i >= 0 && i < nx && !g.Land(j, i); };
  auto uopen = [&](int j, int i) { return wet(j, i) && wet(j, i + 1); };
  auto vopen = [&](int j, int i) { return wet(j, i) && wet(j + 1, i); };
  out.mesh.vars.push_back(Field2("tmask", {"t", "z", "y", "x"}, ny, nx, 2,
                                 [&](int, int j, int i) { return wet(j, i) ? 1.0 : 0.0; }));
  out.mesh.vars.push_back(Field2("umask", {"t", "z", "y", "x"}, ny, nx, 2,
                                 [&](int, int j, int i) { return uopen(j, i) ? 1.0 : 0.0; }));
  out.mesh.vars.push_back(Field2("vmask", {"t", "z", "y", "x"}, ny, nx, 2,
                                 [&](int, int j, int i) { return vopen(j, i) ? 1.0 : 0.0; }));
  const std::pair<double, double> gc = g.GridComponents(east, north);
  for (int c = 0; c < 2; ++c) {
    File& f = c == 0 ? out.u : out.v;
    const std::string depth = c == 0 ? "depthu" : "depthv";
    f.dims = {{"time_counter", nt}, {depth, 2}, {"y", ny}, {"x", nx}};
    Var t = MakeVar("time_counter", {"time_counter"}, {{"units", "seconds since 2024-01-01"}});
    for (int k = 0; k < nt; ++k) t.values.push_back(3600.0 * k);
    Var z = MakeVar(depth, {depth}, {{"units", "m"}, {"positive", "down"}});
    z.values = {0.5, 1.5};
    f.vars = {t, z};
    f.vars.push_back(Field2("nav_lon", {"y", "x"}, ny, nx, 1, [&](int, int j, int i) {
      return g.At(j + dj[c + 1], i + di[c + 1]).first;
    }));
    f.vars.push_back(Field2("nav_lat", {"y", "x"}, ny, nx, 1, [&](int, int j, int i) {
      return g.At(j + dj[c + 1], i + di[c + 1]).second;
    }));
    const double value = c == 0 ? gc.first : gc.second;
    f.vars.push_back(
        Field2(c == 0 ? "uo" : "vo", {"time_counter", depth, "y", "x"}, ny, nx, 2 * nt,
               [&](int r, int j, int i) {
                 if (!(c == 0 ? uopen(j, i) : vopen(j, i))) return 0.0;
                 return r % 2 == 0 ? value : -0.7;  // level 1 (below the surface): another flow
               },
               {{"units", "m/s"},
                {"standard_name", c == 0 ? "sea_water_x_velocity" : "sea_water_y_velocity"},
                {"coordinates", "nav_lon nav_lat"}}));
  }
  return out;
}

// ROMS: rho points of g, u on (eta_u = Ny, xi_u = Nx - 1), v on (eta_v = Ny - 1, xi_v = Nx), three
// s_rho levels (no coordinate variable) whose LAST is the surface, holding (east, north) as
// xi/eta components; the levels below hold another flow. `angle` = theta in radians, masks
// mask_rho/u/v, closed faces NaN (_FillValue). ubar/vbar hold (bar_east, bar_north).
inline File MakeRoms(const RotatedGrid& g, int nt, double east, double north, double bar_east,
                     double bar_north) {
  const int ny = g.ny, nx = g.nx;
  File f;
  f.dims = {{"ocean_time", nt}, {"s_rho", 3},     {"eta_rho", ny},   {"xi_rho", nx},
            {"eta_u", ny},      {"xi_u", nx - 1}, {"eta_v", ny - 1}, {"xi_v", nx}};
  Var t = MakeVar("ocean_time", {"ocean_time"}, {{"units", "seconds since 2024-01-01 00:00:00"}});
  for (int k = 0; k < nt; ++k) t.values.push_back(3600.0 * k);
  f.vars.push_back(t);
  f.vars.push_back(Field2("lon_rho", {"eta_rho", "xi_rho"}, ny, nx, 1,
                          [&](int, int j, int i) { return g.At(j, i).first; }));
  f.vars.push_back(Field2("lat_rho", {"eta_rho", "xi_rho"}, ny, nx, 1,
                          [&](int, int j, int i) { return g.At(j, i).second; }));
  f.vars.push_back(Field2("angle", {"eta_rho", "xi_rho"}, ny, nx, 1,
                          [&](int, int, int) { return g.theta_deg * kDeg; },
                          {{"units", "radians"}}));
  auto wet = [&](int j, int i) { return !g.Land(j, i); };
  f.vars.push_back(Field2("mask_rho", {"eta_rho", "xi_rho"}, ny, nx, 1,
                          [&](int, int j, int i) { return wet(j, i) ? 1.0 : 0.0; }));
  f.vars.push_back(Field2("mask_u", {"eta_u", "xi_u"}, ny, nx - 1, 1, [&](int, int j, int i) {
    return wet(j, i) && wet(j, i + 1) ? 1.0 : 0.0;
  }));
  f.vars.push_back(Field2("mask_v", {"eta_v", "xi_v"}, ny - 1, nx, 1, [&](int, int j, int i) {
    return wet(j, i) && wet(j + 1, i) ? 1.0 : 0.0;
  }));
  const std::pair<double, double> gc = g.GridComponents(east, north);
  const std::pair<double, double> bar = g.GridComponents(bar_east, bar_north);
  for (int c = 0; c < 2; ++c) {
    const int fny = c == 0 ? ny : ny - 1, fnx = c == 0 ? nx - 1 : nx;
    const std::string ed = c == 0 ? "eta_u" : "eta_v", xd = c == 0 ? "xi_u" : "xi_v";
    auto open = [&, c](int j, int i) {
      return c == 0 ? wet(j, i) && wet(j, i + 1) : wet(j, i) && wet(j + 1, i);
    };
    const double value = c == 0 ? gc.first : gc.second;
    Var v = Field2(c == 0 ? "u" : "v", {"ocean_time", "s_rho", ed, xd}, fny, fnx, 3 * nt,
                   [&](int r, int j, int i) {
                     if (!open(j, i)) return kNan;
                     return r % 3 == 2 ? value : 0.4;  // the last level is the surface
                   },
                   {{"units", "meter second-1"}});
    v.nan_fill = true;
    f.vars.push_back(v);
    const double bvalue = c == 0 ? bar.first : bar.second;
    Var b = Field2(c == 0 ? "ubar" : "vbar", {"ocean_time", ed, xd}, fny, fnx, nt,
                   [&](int, int j, int i) { return open(j, i) ? bvalue : kNan; },
                   {{"units", "meter second-1"}});
    b.nan_fill = true;
    f.vars.push_back(b);
  }
  return f;
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_INGEST_CGRID_FILES_H_
