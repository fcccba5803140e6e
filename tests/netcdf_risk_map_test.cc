// ingest/netcdf/netcdf_risk_map.h: the CF layout of a regional risk map. Read back with the
// NetCDF C API it holds the map's probabilities (NaN on obstacles), horizons in hours and
// times to strand (NaN where none); xarray opens it without a warning.
#include "server/ingest/netcdf/netcdf_risk_map.h"

#include <gtest/gtest.h>
#include <netcdf.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

#include "tests/risk_map_test_util.h"
#include "tests/temp_dir.h"

namespace hh {
namespace {

TEST(RiskMapNetcdf, HoldsTheMapInTheCfLayout) {
  RiskMap m = test::MakeMap();
  const size_t n = m.grid.size();
  m.obstacle[2] = 1;
  m.time_to_strand_p90_s[m.CellIndex(1, 5)] = std::numeric_limits<float>::infinity();
  m.error_model = "fourier-modes rmse=0.2 m/s";
  m.forecast_end_unix_s = 1000 + 86400.0;
  const std::string path = test::TestTempDir() + "/risk_map.nc";
  ASSERT_TRUE(WriteRiskMapNetcdf(m, path, 1000, {{"mission", "operators/a/missions/m"}}).ok());

  int nc = -1;
  ASSERT_EQ(nc_open(path.c_str(), NC_NOWRITE, &nc), NC_NOERR);
  int tid, hid, yid, xid;
  size_t nt, nh, ny, nx;
  ASSERT_EQ(nc_inq_dimid(nc, "time", &tid), NC_NOERR);
  ASSERT_EQ(nc_inq_dimid(nc, "horizon", &hid), NC_NOERR);
  ASSERT_EQ(nc_inq_dimid(nc, "lat", &yid), NC_NOERR);
  ASSERT_EQ(nc_inq_dimid(nc, "lon", &xid), NC_NOERR);
  nc_inq_dimlen(nc, tid, &nt);
  nc_inq_dimlen(nc, hid, &nh);
  nc_inq_dimlen(nc, yid, &ny);
  nc_inq_dimlen(nc, xid, &nx);
  EXPECT_EQ(nt, 3u);
  EXPECT_EQ(nh, 2u);
  EXPECT_EQ(ny * nx, n);
  int var;
  ASSERT_EQ(nc_inq_varid(nc, "horizon", &var), NC_NOERR);
  double hours[2];
  nc_get_var_double(nc, var, hours);
  EXPECT_DOUBLE_EQ(hours[0], 24);
  EXPECT_DOUBLE_EQ(hours[1], 72);
  ASSERT_EQ(nc_inq_varid(nc, "stranding_probability", &var), NC_NOERR);
  std::vector<float> p(3 * 2 * n);
  ASSERT_EQ(nc_get_var_float(nc, var, p.data()), NC_NOERR);
  for (int s = 0; s < 3; ++s) {
    for (int h = 0; h < 2; ++h) {
      for (size_t q = 0; q < n; ++q) {
        const float got = p[(s * 2 + h) * n + q];
        if (q == 2) {
          EXPECT_TRUE(std::isnan(got));
        } else {
          EXPECT_EQ(got, m.probability[m.ProbabilityIndex(s, h, q)]);
        }
      }
    }
  }
  ASSERT_EQ(nc_inq_varid(nc, "time_to_strand_p90_s", &var), NC_NOERR);
  std::vector<float> p90(3 * n);
  nc_get_var_float(nc, var, p90.data());
  EXPECT_TRUE(std::isnan(p90[1 * n + 5]));  // does not strand: NaN, not infinity
  EXPECT_EQ(p90[0 * n + 5], 0.0f);
  size_t len = 0;
  ASSERT_EQ(nc_inq_attlen(nc, NC_GLOBAL, "mission", &len), NC_NOERR);
  EXPECT_EQ(len, std::string("operators/a/missions/m").size());
  nc_close(nc);

  // xarray opens it with every warning an error, decodes time and keeps the dimensions.
  const std::string py =
      "import sys, xarray as xr\n"
      "ds = xr.open_dataset(sys.argv[1])\n"
      "assert ds['time'].dtype.kind == 'M', ds['time'].dtype\n"
      "assert ds['stranding_probability'].dims == ('time', 'horizon', 'lat', 'lon')\n"
      "assert ds['stranding_probability'].attrs['units'] == '1'\n"
      "assert ds.attrs['members'] == 20\n"
      "assert [float(h) for h in ds['horizon'].values] == [24.0, 72.0], ds['horizon'].values\n"
      "assert float(ds['stranding_probability'].isel(time=0, horizon=0).max()) <= 1\n";
  const std::string script = test::TestTempDir() + "/risk_map_check.py";
  { std::ofstream(script) << py; }
  EXPECT_EQ(std::system(("/usr/bin/python3 -W error " + script + " " + path).c_str()), 0);
}

TEST(RiskMapNetcdf, RefusesAnInvalidMap) {
  RiskMap m = test::MakeMap();
  m.starts_unix_s.clear();
  const absl::Status s = WriteRiskMapNetcdf(m, test::TestTempDir() + "/bad.nc", 0);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("starts"), std::string::npos);
}

}  // namespace
}  // namespace hh
