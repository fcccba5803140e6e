// Helpers of the import tests (serving_import_test, serving_import_crash_test,
// serving_import_options_test): a small valid forecast as the bytes of a CF NetCDF upload, the
// sorted names in a directory, and an operation once done.
#ifndef HITCHHIKE_TESTS_IMPORT_TEST_UTIL_H_
#define HITCHHIKE_TESTS_IMPORT_TEST_UTIL_H_

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "hitchhike/v1/operations.pb.h"
#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/planning/flow/analytic.h"
#include "server/serving/api.h"
#include "tests/cli_util.h"
#include "tests/wait_util.h"

namespace hh::test {

// A uniform 0.2 m/s eastward current for 48 h from t0 (3-hourly) over lon0..lon0+2, 24..26 N,
// as the bytes of a CF NetCDF file (written to DIR/src.nc on the way).
inline std::string ForecastBytes(const std::string& dir, double t0, double lon0 = -90) {
  auto grid = LonLatGrid::FromBounds(lon0, lon0 + 2, 24, 26, 21, 21);
  EXPECT_TRUE(grid.ok());
  auto flow = SampleFlow(UniformFlow(0.2, 0), *grid, EvenTimes(t0, 48 * 3600.0, 3 * 3600.0));
  EXPECT_TRUE(flow.ok());
  const std::string path = dir + "/src.nc";
  EXPECT_TRUE(WriteCfCurrents(*flow, path).ok());
  return ReadWhole(path);
}

// The operation `name` once done (fails the test after the wait timeout).
inline hitchhike::v1::Operation WaitDone(serving::Api& api, const serving::Caller& caller,
                                         const std::string& name) {
  hitchhike::v1::Operation op;
  hitchhike::v1::GetOperationRequest g;
  g.set_name(name);
  EXPECT_TRUE(WaitUntil([&] { return api.GetOperation(caller, g, &op).ok() && op.done(); },
                        name + " done"));
  return op;
}

// The file names in `dir`, sorted; empty when it does not exist.
inline std::vector<std::string> Names(const std::string& dir) {
  std::vector<std::string> out;
  if (!std::filesystem::exists(dir)) return out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    out.push_back(e.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_IMPORT_TEST_UTIL_H_
