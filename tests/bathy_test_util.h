// A small bathymetry file for tests, written with the netCDF C API (independent of the code under
// test): `elevation(lat, lon)` in metres, positive up, on a regular grid, and the data directory
// layout `hitchhike bathymetry import` leaves (DATA/bathymetry/bathymetry.nc).
#ifndef HITCHHIKE_TESTS_BATHY_TEST_UTIL_H_
#define HITCHHIKE_TESTS_BATHY_TEST_UTIL_H_

#include <netcdf.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace hh::test {

// nlon x nlat nodes from (lon0, lat0) to (lon1, lat1); elevation_m(lon, lat) per node.
inline absl::Status WriteTestBathymetry(const std::string& path, double lon0, double lon1,
                                        double lat0, double lat1, int nlon, int nlat,
                                        const std::function<double(double, double)>& elevation_m) {
  std::vector<double> lon(nlon), lat(nlat);
  for (int i = 0; i < nlon; ++i) lon[i] = lon0 + (lon1 - lon0) * i / (nlon - 1);
  for (int j = 0; j < nlat; ++j) lat[j] = lat0 + (lat1 - lat0) * j / (nlat - 1);
  std::vector<float> z(static_cast<size_t>(nlon) * nlat);
  for (int j = 0; j < nlat; ++j) {
    for (int i = 0; i < nlon; ++i)
      z[j * nlon + i] = static_cast<float>(elevation_m(lon[i], lat[j]));
  }
  int ncid, ydim, xdim, yv, xv, zv;
  auto check = [&](int rc) { return rc == NC_NOERR; };
  if (!check(nc_create(path.c_str(), NC_CLOBBER, &ncid))) {
    return absl::InternalError("cannot create " + path);
  }
  const std::string dn = "degrees_north", de = "degrees_east", m = "m";
  const bool ok =
      check(nc_def_dim(ncid, "lat", nlat, &ydim)) && check(nc_def_dim(ncid, "lon", nlon, &xdim)) &&
      check(nc_def_var(ncid, "lat", NC_DOUBLE, 1, &ydim, &yv)) &&
      check(nc_def_var(ncid, "lon", NC_DOUBLE, 1, &xdim, &xv)) &&
      check(nc_put_att_text(ncid, yv, "units", dn.size(), dn.c_str())) &&
      check(nc_put_att_text(ncid, xv, "units", de.size(), de.c_str())) &&
      [&] {
        const int dims[2] = {ydim, xdim};
        return check(nc_def_var(ncid, "elevation", NC_FLOAT, 2, dims, &zv));
      }() &&
      check(nc_put_att_text(ncid, zv, "units", m.size(), m.c_str())) && check(nc_enddef(ncid)) &&
      check(nc_put_var_double(ncid, yv, lat.data())) &&
      check(nc_put_var_double(ncid, xv, lon.data())) && check(nc_put_var_float(ncid, zv, z.data()));
  nc_close(ncid);
  return ok ? absl::OkStatus() : absl::InternalError("cannot write " + path);
}

// The file as DATA/bathymetry/bathymetry.nc (no settings file: the imported setting is 150 m).
inline absl::Status ImportTestBathymetry(const std::string& data_dir, double lon0, double lon1,
                                         double lat0, double lat1, int nlon, int nlat,
                                         const std::function<double(double, double)>& elevation_m) {
  std::error_code ec;
  std::filesystem::create_directories(data_dir + "/bathymetry", ec);
  if (ec) return absl::InternalError(absl::StrCat("mkdir: ", ec.message()));
  return WriteTestBathymetry(data_dir + "/bathymetry/bathymetry.nc", lon0, lon1, lat0, lat1, nlon,
                             nlat, elevation_m);
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_BATHY_TEST_UTIL_H_
