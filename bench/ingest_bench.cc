// Ingest speed of a curvilinear file against a regular file of the same node count (issue 12:
// "ingest speed stays within 2x of today's per byte"). Writes, into DIR (default /tmp), an
// ORCA025-sized curvilinear file (1442 x 1021 nodes, 2-D nav_lon/nav_lat, grid-relative
// sea_water_x/y_velocity, so the rotation and the regrid run) and a regular lon/lat file of the
// same nodes and steps, then times ReadForecast on each N times and prints the medians, the
// bytes per second and the ratio. Usage: ingest_bench [--dir DIR] [--steps 4] [--runs 5]
// [--nx 1442] [--ny 1021]. A measurement tool, not a test.
#include <netcdf.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "server/ingest/reader.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

void Check(int status, const char* what) {
  if (status != NC_NOERR) {
    std::fprintf(stderr, "netcdf: %s: %s\n", what, nc_strerror(status));
    std::exit(1);
  }
}

void PutText(int ncid, int var, const char* name, const char* value) {
  Check(nc_put_att_text(ncid, var, name, std::strlen(value), value), name);
}

// Writes a (time, y, x) file. Curvilinear: 2-D nav_lon/nav_lat of a smoothly bent grid whose i
// axis turns by up to 20 deg, u/v grid-relative; regular: 1-D lon/lat, u/v east/north. The flow
// is 0.5 m/s east plus a slow wave, written in the file's frame.
void WriteFile(const std::string& path, bool curvilinear, int nt, int ny, int nx) {
  int ncid = 0;
  Check(nc_create(path.c_str(), NC_CLOBBER | NC_NETCDF4, &ncid), "create");
  int dt = 0, dy = 0, dx = 0;
  Check(nc_def_dim(ncid, "time", nt, &dt), "time");
  Check(nc_def_dim(ncid, curvilinear ? "y" : "lat", ny, &dy), "y");
  Check(nc_def_dim(ncid, curvilinear ? "x" : "lon", nx, &dx), "x");
  int tv = 0, lonv = 0, latv = 0, uv = 0, vv = 0;
  Check(nc_def_var(ncid, "time", NC_DOUBLE, 1, &dt, &tv), "time var");
  PutText(ncid, tv, "units", "hours since 2024-01-01 00:00:00");
  const int d2[2] = {dy, dx};
  if (curvilinear) {
    Check(nc_def_var(ncid, "nav_lon", NC_FLOAT, 2, d2, &lonv), "nav_lon");
    Check(nc_def_var(ncid, "nav_lat", NC_FLOAT, 2, d2, &latv), "nav_lat");
  } else {
    Check(nc_def_var(ncid, "lon", NC_DOUBLE, 1, &dx, &lonv), "lon");
    Check(nc_def_var(ncid, "lat", NC_DOUBLE, 1, &dy, &latv), "lat");
  }
  PutText(ncid, lonv, "units", "degrees_east");
  PutText(ncid, latv, "units", "degrees_north");
  const int d3[3] = {dt, dy, dx};
  Check(nc_def_var(ncid, "uo", NC_FLOAT, 3, d3, &uv), "uo");
  Check(nc_def_var(ncid, "vo", NC_FLOAT, 3, d3, &vv), "vo");
  for (int id : {uv, vv}) {
    PutText(ncid, id, "units", "m s-1");
    if (curvilinear) PutText(ncid, id, "coordinates", "nav_lon nav_lat");
  }
  PutText(ncid, uv, "standard_name",
          curvilinear ? "sea_water_x_velocity" : "eastward_sea_water_velocity");
  PutText(ncid, vv, "standard_name",
          curvilinear ? "sea_water_y_velocity" : "northward_sea_water_velocity");
  Check(nc_enddef(ncid), "enddef");
  std::vector<double> t(nt);
  for (int k = 0; k < nt; ++k) t[k] = 3.0 * k;
  Check(nc_put_var_double(ncid, tv, t.data()), "put time");
  // Spacing: 0.25 deg in lon over 360 deg, latitudes -70 .. 83 (as ORCA025's range).
  const double dlon = 360.0 / nx, dlat = 153.0 / ny;
  std::vector<float> lon2, lat2;
  if (curvilinear) {
    lon2.resize(static_cast<size_t>(ny) * nx);
    lat2.resize(lon2.size());
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        // The i axis tilts by a few degrees, varying over the grid (a smoothly bent grid).
        const size_t q = static_cast<size_t>(j) * nx + i;
        lon2[q] = static_cast<float>(-180 + dlon * i);
        lat2[q] = static_cast<float>(-70 + dlat * j +
                                     std::sin(6 * kPi * i / nx) * std::cos(2 * kPi * j / ny));
      }
    }
    Check(nc_put_var_float(ncid, lonv, lon2.data()), "put nav_lon");
    Check(nc_put_var_float(ncid, latv, lat2.data()), "put nav_lat");
  } else {
    std::vector<double> lon(nx), lat(ny);
    for (int i = 0; i < nx; ++i) lon[i] = -180 + dlon * i;
    for (int j = 0; j < ny; ++j) lat[j] = -70 + dlat * j;
    Check(nc_put_var_double(ncid, lonv, lon.data()), "put lon");
    Check(nc_put_var_double(ncid, latv, lat.data()), "put lat");
  }
  std::vector<float> u(static_cast<size_t>(ny) * nx), v(u.size());
  for (int k = 0; k < nt; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const size_t q = static_cast<size_t>(j) * nx + i;
        u[q] = static_cast<float>(0.5 + 0.1 * std::sin(0.01 * i + 0.3 * k));
        v[q] = static_cast<float>(0.1 * std::cos(0.013 * j));
      }
    }
    const size_t start[3] = {static_cast<size_t>(k), 0, 0};
    const size_t count[3] = {1, static_cast<size_t>(ny), static_cast<size_t>(nx)};
    Check(nc_put_vara_float(ncid, uv, start, count, u.data()), "put uo");
    Check(nc_put_vara_float(ncid, vv, start, count, v.data()), "put vo");
  }
  Check(nc_close(ncid), "close");
}

double CpuS() {
  struct rusage u;
  ::getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Median wall-clock ms of ReadForecast over `runs`; *cpu_ms the median CPU (user + system) ms,
// which a loaded machine disturbs less.
double MedianMs(const std::string& path, int runs, hh::ReadOptions options, int* nodes_out,
                double* cpu_ms) {
  std::vector<double> ms, cpu;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = CpuS();
    absl::StatusOr<hh::Forecast> f = hh::ReadForecast({path}, options);
    cpu.push_back(1e3 * (CpuS() - c0));
    const auto t1 = std::chrono::steady_clock::now();
    if (!f.ok()) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), f.status().ToString().c_str());
      std::exit(1);
    }
    *nodes_out = f->flow.grid().nlon * f->flow.grid().nlat;
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  std::sort(cpu.begin(), cpu.end());
  *cpu_ms = cpu[cpu.size() / 2];
  return ms[ms.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "/tmp";
  int steps = 4, runs = 5, nx = 1442, ny = 1021;
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string k = argv[a];
    if (k == "--dir")
      dir = argv[a + 1];
    else if (k == "--steps")
      steps = std::atoi(argv[a + 1]);
    else if (k == "--runs")
      runs = std::atoi(argv[a + 1]);
    else if (k == "--nx")
      nx = std::atoi(argv[a + 1]);
    else if (k == "--ny")
      ny = std::atoi(argv[a + 1]);
  }
  const std::string tag = std::to_string(::getpid());
  const std::string curv = dir + "/ingest_bench_curvilinear_" + tag + ".nc";
  const std::string reg = dir + "/ingest_bench_regular_" + tag + ".nc";
  WriteFile(curv, true, steps, ny, nx);
  WriteFile(reg, false, steps, ny, nx);
  hh::ReadOptions o;
  o.max_decoded_bytes = -1;
  int curv_nodes = 0, reg_nodes = 0;
  double reg_cpu = 0, curv_cpu = 0;
  const double reg_ms = MedianMs(reg, runs, o, &reg_nodes, &reg_cpu);
  const double curv_ms = MedianMs(curv, runs, o, &curv_nodes, &curv_cpu);
  // The same at the regular file's 0.25 deg longitude spacing (--grid-deg): fewer stored nodes
  // than the native (finer of the two directions) default.
  hh::ReadOptions coarse = o;
  coarse.regrid_deg = 360.0 / nx;
  int coarse_nodes = 0;
  double coarse_cpu = 0;
  const double coarse_ms = MedianMs(curv, runs, coarse, &coarse_nodes, &coarse_cpu);
  const double reg_mb = std::filesystem::file_size(reg) / 1e6;
  const double curv_mb = std::filesystem::file_size(curv) / 1e6;
  std::printf("source nodes %d x %d, %d steps, median of %d runs\n", nx, ny, steps, runs);
  std::printf("regular      wall %7.1f ms  cpu %7.1f ms  %6.1f MB  (stored %d nodes)\n", reg_ms,
              reg_cpu, reg_mb, reg_nodes);
  std::printf("curvilinear  wall %7.1f ms  cpu %7.1f ms  %6.1f MB  (stored %d nodes)\n", curv_ms,
              curv_cpu, curv_mb, curv_nodes);
  std::printf("  --grid-deg  wall %7.1f ms  cpu %7.1f ms  %6.1f MB  (stored %d nodes)\n", coarse_ms,
              coarse_cpu, curv_mb, coarse_nodes);
  std::printf("ratio curvilinear/regular: cpu %.2f per file, %.2f per byte; wall %.2f per file\n",
              curv_cpu / reg_cpu, (curv_cpu / curv_mb) / (reg_cpu / reg_mb), curv_ms / reg_ms);
  std::printf("ratio at --grid-deg %.4g: cpu %.2f per file, %.2f per byte\n", coarse.regrid_deg,
              coarse_cpu / reg_cpu, (coarse_cpu / curv_mb) / (reg_cpu / reg_mb));
  std::filesystem::remove(curv);
  std::filesystem::remove(reg);
  return 0;
}
