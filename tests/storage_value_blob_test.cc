// Value-function blobs: bit-exact round trip through a memory mapping, checksums, atomic publish.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "server/planning/flow/analytic.h"
#include "server/planning/hj/solver.h"
#include "storage/value_blob.h"
#include "tests/temp_dir.h"
#include "tests/test_util.h"

namespace hh::storage {
namespace {

namespace fs = std::filesystem;
using test::kT0;

ValueFunction Solve() {
  auto grid = LonLatGrid::FromBounds(-90, -88, 24, 26, 41, 41);
  EXPECT_TRUE(grid.ok());
  auto flow = SampleFlow(UniformFlow(0.2, 0.1), *grid, EvenTimes(kT0, 24 * 3600.0, 3 * 3600.0));
  EXPECT_TRUE(flow.ok());
  std::vector<uint8_t> island(grid->size(), 0);
  for (int j = 18; j < 23; ++j) {
    for (int i = 5; i < 9; ++i) island[grid->index(i, j)] = 1;
  }
  EXPECT_TRUE(flow->AddObstacles(island).ok());
  auto problem = MakeReachProblem(*flow, TargetDisk{-88.5, 25, 15000}, 0.5, kT0, 24 * 3600.0);
  EXPECT_TRUE(problem.ok());
  SolverOptions o;
  o.forecast_id = "fc-test";
  auto vf = SolveBackward(*problem, *flow, o);
  EXPECT_TRUE(vf.ok());
  return *std::move(vf);
}

TEST(ValueBlob, PublishAndMapRoundTripsBitForBit) {
  const std::string dir = test::TestTempDir() + "/store";
  const ValueFunction vf = Solve();
  auto path = PublishValueBlob(dir + "/values/acme/m1", "v000001.hhb", vf,
                               {{"mission", "operators/acme/missions/m1"}});
  ASSERT_TRUE(path.ok()) << path.status();
  EXPECT_FALSE(fs::exists(*path + ".tmp"));
  auto back = LoadValueBlob(*path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->grid().nlon, vf.grid().nlon);
  EXPECT_EQ(back->grid().lat0_deg, vf.grid().lat0_deg);
  EXPECT_EQ(back->times_unix_s(), vf.times_unix_s());
  ASSERT_EQ(back->values().size(), vf.values().size());
  EXPECT_EQ(0, std::memcmp(back->values().data(), vf.values().data(), vf.values().size() * 4));
  EXPECT_TRUE(std::ranges::equal(back->obstacle(), vf.obstacle()));
  EXPECT_GT(std::count(vf.obstacle().begin(), vf.obstacle().end(), 1), 0);
  EXPECT_EQ(back->meta().forecast_id, "fc-test");
  EXPECT_EQ(back->meta().u_max_mps, 0.5);
  EXPECT_EQ(back->meta().target.radius_m, 15000);
  EXPECT_EQ(back->meta().spatial_scheme, vf.meta().spatial_scheme);
  EXPECT_FALSE(back->meta().steady_currents);
  ValueMeta steady = vf.meta();
  steady.steady_currents = true;
  auto sp = PublishValueBlob(dir + "/values/acme/m1", "v000002.hhb", vf.WithMeta(steady), {});
  ASSERT_TRUE(sp.ok()) << sp.status();
  EXPECT_TRUE(LoadValueBlob(*sp)->meta().steady_currents);
  // Copies share the mapping: the data outlive the first ValueFunction.
  ValueFunction copy = *back;
  back = absl::InternalError("dropped");
  EXPECT_EQ(copy.values()[100], vf.values()[100]);
}

TEST(ValueBlob, CorruptionIsDataLoss) {
  const std::string dir = test::TestTempDir() + "/store";
  auto path = PublishValueBlob(dir, "v1.hhb", Solve());
  ASSERT_TRUE(path.ok());
  {
    std::fstream f(*path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(*path) / 2));
    f.put('\x5a');
  }
  EXPECT_TRUE(absl::IsDataLoss(LoadValueBlob(*path).status()));
}

TEST(ValueBlob, AFailedWriteLeavesNoFile) {
  const std::string dir = test::TestTempDir() + "/store";
  auto path = PublishValueBlob(dir, "v1.hhb", Solve(), {}, [](size_t) { return ENOSPC; });
  EXPECT_TRUE(absl::IsResourceExhausted(path.status())) << path.status();
  EXPECT_FALSE(fs::exists(dir + "/v1.hhb"));
  EXPECT_FALSE(fs::exists(dir + "/v1.hhb.tmp"));
}

}  // namespace
}  // namespace hh::storage
