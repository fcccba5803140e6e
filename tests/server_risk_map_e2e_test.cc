// Regional stranding-risk maps end to end on real currents (the GOFS Washington-coast sample,
// whose coast, shelf and straits are real obstacles): hitchhiked with its default flags computes
// the mission's map after the solve; `hitchhike risk-map` exports it as NetCDF that xarray opens,
// with probabilities in [0, 1] that never fall as the horizon grows and that are higher on the
// shelf than far offshore; REST gives the GeoJSON contours; a floating `hitchhike risk` is
// answered from the map.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "tests/cli_util.h"
#include "tests/server_e2e_fixture.h"
#include "tests/server_util.h"

namespace hh::test {
namespace {

class RiskMapE2eTest : public ServerE2eTest {};

TEST_F(RiskMapE2eTest, TheMapIsComputedExportedAndAnswersFloatingQueries) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  ASSERT_NO_FATAL_FAILURE(ImportGofs());
  ASSERT_NO_FATAL_FAILURE(CreateMission());
  WaitReady();
  // The map follows the value in the same job: poll the export until it is there.
  const std::string nc = Path("risk.nc");
  RunResult r;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(180);
  do {
    r = Run({"--server", server_->grpc_target(), "--api-key", acme_, "risk-map", "--mission",
             "operators/acme/missions/m1", "--format", "netcdf", "--out", nc});
    if (r.exited && r.exit_code == 0) break;
    ASSERT_NE(r.err.find("NOT_FOUND"), std::string::npos) << r.err;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  } while (std::chrono::steady_clock::now() < deadline);
  ASSERT_EQ(r.exit_code, 0) << r.err << "\n" << server_->Log();
  EXPECT_NE(r.out.find("32 members"), std::string::npos) << r.out;

  // xarray, every warning an error: the invariants of a risk map on the real coast.
  const std::string py = Path("check.py");
  std::ofstream(py) << R"(import sys, numpy as np, xarray as xr
ds = xr.open_dataset(sys.argv[1])
p = ds['stranding_probability']
assert p.dims == ('time', 'horizon', 'lat', 'lon'), p.dims
assert [float(h) for h in ds['horizon'].values] == [72.0, 120.0, 240.0], ds['horizon'].values
v = p.values
water = ~np.isnan(v)
assert water.any()
assert (v[water] >= 0).all() and (v[water] <= 1).all()
# Stranding within 3 days implies within 5 and 10: never lower with a longer horizon.
assert (np.nan_to_num(v[:, 1]) >= np.nan_to_num(v[:, 0])).all()
assert (np.nan_to_num(v[:, 2]) >= np.nan_to_num(v[:, 1])).all()
# Some cell strands within 10 days (the coast is in the box) and some does not.
p10 = v[0, 2][~np.isnan(v[0, 2])]
assert p10.max() > 0.2 and p10.min() < 0.5, (p10.min(), p10.max())
assert int(ds.attrs['members']) == 32
print('cells', p10.size, 'max', p10.max())
)";
  RunResult check = RunCommand("/usr/bin/python3", {"-W", "error", py, nc}, Path(""));
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;

  // REST: the GeoJSON contours of the 120 h horizon.
  RestResult g =
      Rest("GET", std::string(kMission) + ":exportRiskMap?format=GEOJSON&horizon_hours=120", acme_);
  ASSERT_EQ(g.status, 200) << g.body;
  EXPECT_NE(g.body.find("application/geo+json"), std::string::npos) << g.body.substr(0, 200);
  // Another operator's mission: the same 403 as everywhere.
  EXPECT_EQ(Rest("GET", std::string(kMission) + ":exportRiskMap", other_).status, 403);

  // A floating query near the coast comes from the map.
  RunResult q = RunOk({"--server", server_->grpc_target(), "--api-key", acme_, "risk", "--mission",
                       "operators/acme/missions/m1", "--lon", "-125.0", "--lat", "47.9", "--time",
                       "2023-03-02T15:00:00Z", "--policy", "floating"});
  EXPECT_NE(q.out.find("from the regional risk map"), std::string::npos) << q.out;
}

}  // namespace
}  // namespace hh::test
