// CatalogSnapshot (storage/catalog.h) lookups on hand-made entries: LatestCovering by region and
// time, and steady entries (one time step, a daily mean) that cover every time.
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "storage/catalog.h"

namespace hh::storage {
namespace {

constexpr double kT0 = 1704067200;  // 2024-01-01T00:00:00Z
constexpr double kDay = 86400;

ForecastEntry Entry(const std::string& id, double issue, double valid_end, int num_times) {
  ForecastEntry e;
  e.id = id;
  e.source = "cmems";
  e.issue_unix_s = issue;
  e.valid_start_unix_s = issue;
  e.valid_end_unix_s = valid_end;
  e.lon_min_deg = -80;
  e.lon_max_deg = -60;
  e.lat_min_deg = 20;
  e.lat_max_deg = 40;
  e.num_times = num_times;
  return e;
}

TEST(CatalogSnapshotTest, SteadyEntriesCoverEveryTimeAndNewerCyclesStillWin) {
  // A daily mean (one step) issued first, then a 2-day forecast a day later.
  const CatalogSnapshot snap(
      {Entry("mean", kT0, kT0, 1), Entry("fc", kT0 + kDay, kT0 + 3 * kDay, 17)});
  const Region box{-70, -69, 30, 31};
  EXPECT_TRUE(snap.Get("mean")->steady());
  EXPECT_FALSE(snap.Get("fc")->steady());
  // Inside the forecast's span the newer forecast wins.
  ASSERT_NE(snap.LatestCovering(box, kT0 + 2 * kDay), nullptr);
  EXPECT_EQ(snap.LatestCovering(box, kT0 + 2 * kDay)->id, "fc");
  // Before it and long after it only the steady mean covers the time.
  for (double t : {kT0 - kDay, kT0 + 0.5 * kDay, kT0 + 10 * kDay}) {
    ASSERT_NE(snap.LatestCovering(box, t), nullptr) << (t - kT0) / kDay;
    EXPECT_EQ(snap.LatestCovering(box, t)->id, "mean") << (t - kT0) / kDay;
  }
  // The region still has to be inside the grid.
  EXPECT_EQ(snap.LatestCovering(Region{-90, -85, 30, 31}, kT0), nullptr);
  // Without the mean, a time outside the forecast's span has no cover.
  const CatalogSnapshot only_fc({Entry("fc", kT0 + kDay, kT0 + 3 * kDay, 17)});
  EXPECT_EQ(only_fc.LatestCovering(box, kT0 + 10 * kDay), nullptr);
}

}  // namespace
}  // namespace hh::storage
