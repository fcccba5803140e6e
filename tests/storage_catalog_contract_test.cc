// Catalog (catalog.h): the contract every implementation keeps (idempotent ingest by content
// hash, the id scheme, immutable snapshots that show every finished change, pins that survive
// Delete and retention, everything durable across a reopen), written against the interface and
// instantiated for each implementation: today SqliteCatalog. A new implementation (e.g. a
// database shared by several nodes) adds an opener to Implementations below.
// storage_sqlite_catalog_test.cc has what only SqliteCatalog promises (files, crash recovery,
// lock).
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "server/planning/flow/analytic.h"
#include "storage/catalog.h"
#include "storage/sqlite_catalog.h"
#include "tests/contract_test_util.h"

namespace hh::storage {
namespace {

constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z
constexpr double kDayS = 86400.0;

struct SqliteStore {
  static constexpr char kName[] = "Sqlite";
  // Opens the catalog behind `dir` (the same catalog again on a second call).
  static absl::StatusOr<std::unique_ptr<Catalog>> Open(const std::string& dir) {
    return SqliteCatalog::Open(dir);
  }
};

template <typename Impl>
class CatalogContract : public test::StoreContract<Catalog, Impl> {};

using Implementations = ::testing::Types<SqliteStore>;
TYPED_TEST_SUITE(CatalogContract, Implementations, test::ImplName);

// A uniform (u_mps, -0.1) current on [-80, -60] x [20, 40], valid for 24 h from its issue time.
Forecast MakeForecast(const std::string& source, double issue_unix_s, double u_mps = 0.3) {
  const LonLatGrid grid = *LonLatGrid::FromBounds(-80, -60, 20, 40, 11, 11);
  Forecast fc;
  fc.source = source;
  fc.product = "p";
  fc.issue_unix_s = issue_unix_s;
  fc.files = {"a.nc", "b.nc"};
  fc.flow = *SampleFlow(UniformFlow(u_mps, -0.1), grid, EvenTimes(issue_unix_s, kDayS, 21600));
  return fc;
}

std::string Hash(int k) { return absl::StrFormat("%016x", 0xabcdef0000000000ULL + k); }

TYPED_TEST(CatalogContract, IngestIsIdempotentByContentHashAndNamesIdsByTheScheme) {
  auto cat = this->Open();
  ASSERT_NE(cat, nullptr);
  auto first = cat->Ingest(MakeForecast("hycom", kT0 + 1800), Hash(1));
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(first->id, *MakeForecastId("hycom", kT0 + 1800, Hash(1)));
  EXPECT_EQ(first->id, "fc-hycom-20240101T0030Z-abcdef00");
  EXPECT_FALSE(first->already_present);
  // The same content again (even under another issue time) writes nothing.
  auto again = cat->Ingest(MakeForecast("hycom", kT0 + 7200), Hash(1));
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->id, first->id);
  EXPECT_TRUE(again->already_present);
  EXPECT_EQ(cat->snapshot()->entries().size(), 1u);
  EXPECT_EQ(cat->snapshot()->Get(first->id)->issue_unix_s, kT0 + 1800);
  // A source outside the id scheme is refused.
  EXPECT_TRUE(
      absl::IsInvalidArgument(cat->Ingest(MakeForecast("Bad-Source", kT0), Hash(2)).status()));
  EXPECT_EQ(cat->snapshot()->entries().size(), 1u);
}

TYPED_TEST(CatalogContract, SnapshotsAreImmutableAndShowEveryFinishedChange) {
  auto cat = this->Open();
  ASSERT_NE(cat, nullptr);
  const auto empty = cat->snapshot();
  ASSERT_TRUE(empty->entries().empty());
  auto r = cat->Ingest(MakeForecast("cmems", kT0, 0.4), Hash(3));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(empty->entries().empty());  // the old snapshot does not change
  const auto one = cat->snapshot();
  const ForecastEntry* e = one->Get(r->id);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->source, "cmems");
  EXPECT_EQ(e->product, "p");
  EXPECT_EQ(e->content_hash, Hash(3));
  EXPECT_EQ(e->valid_start_unix_s, kT0);
  EXPECT_EQ(e->valid_end_unix_s, kT0 + kDayS);
  EXPECT_DOUBLE_EQ(e->lon_min_deg, -80);
  EXPECT_DOUBLE_EQ(e->lat_max_deg, 40);
  EXPECT_EQ(e->nlon, 11);
  EXPECT_EQ(e->num_times, 5);
  EXPECT_EQ(e->files, (std::vector<std::string>{"a.nc", "b.nc"}));
  EXPECT_FALSE(e->pinned);
  auto loaded = cat->LoadForecast(r->id);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  Velocity v;
  ASSERT_TRUE(loaded->flow.Sample(-70, 30, kT0 + 3600, &v));
  EXPECT_NEAR(v.u_mps, 0.4, 1e-6);
  EXPECT_NEAR(v.v_mps, -0.1, 1e-6);
  EXPECT_TRUE(absl::IsNotFound(cat->LoadForecast("fc-none").status()));
  ASSERT_TRUE(cat->Delete(r->id).ok());
  EXPECT_NE(one->Get(r->id), nullptr);  // still in the snapshot taken before the delete
  EXPECT_EQ(cat->snapshot()->Get(r->id), nullptr);
  EXPECT_TRUE(absl::IsNotFound(cat->LoadForecast(r->id).status()));
}

TYPED_TEST(CatalogContract, PinnedForecastsSurviveDeleteAndRetention) {
  auto cat = this->Open();
  ASSERT_NE(cat, nullptr);
  std::vector<std::string> ids;
  for (int d = 0; d < 3; ++d) {
    auto r = cat->Ingest(MakeForecast("hycom", kT0 + d * kDayS), Hash(10 + d));
    ASSERT_TRUE(r.ok()) << r.status();
    ids.push_back(r->id);
  }
  ASSERT_TRUE(cat->Pin(ids[0]).ok());
  EXPECT_TRUE(cat->snapshot()->Get(ids[0])->pinned);
  EXPECT_TRUE(absl::IsFailedPrecondition(cat->Delete(ids[0])));
  EXPECT_TRUE(absl::IsNotFound(cat->Delete("fc-none")));
  EXPECT_TRUE(absl::IsNotFound(cat->Pin("fc-none")));
  // Keep one cycle per source: the newest stays, the pinned oldest too, the middle one goes.
  auto deleted = cat->ApplyRetention({.max_cycles_per_source = 1});
  ASSERT_TRUE(deleted.ok()) << deleted.status();
  EXPECT_EQ(*deleted, std::vector<std::string>{ids[1]});
  EXPECT_EQ(cat->snapshot()->entries().size(), 2u);
  ASSERT_TRUE(cat->Unpin(ids[0]).ok());
  EXPECT_FALSE(cat->snapshot()->Get(ids[0])->pinned);
  EXPECT_TRUE(cat->Delete(ids[0]).ok());
  EXPECT_EQ(cat->snapshot()->entries().size(), 1u);
  EXPECT_EQ(cat->snapshot()->entries()[0].id, ids[2]);
}

TYPED_TEST(CatalogContract, RowsAndPinsSurviveAReopen) {
  std::string id;
  {
    auto cat = this->Open();
    ASSERT_NE(cat, nullptr);
    auto r = cat->Ingest(MakeForecast("hycom", kT0), Hash(20));
    ASSERT_TRUE(r.ok()) << r.status();
    id = r->id;
    ASSERT_TRUE(cat->Pin(id).ok());
  }
  auto cat = this->Open();
  ASSERT_NE(cat, nullptr);
  const ForecastEntry* e = cat->snapshot()->Get(id);
  ASSERT_NE(e, nullptr);
  EXPECT_TRUE(e->pinned);
  EXPECT_EQ(e->files, (std::vector<std::string>{"a.nc", "b.nc"}));
  EXPECT_TRUE(cat->LoadForecast(id).ok());
}

}  // namespace
}  // namespace hh::storage
