// SqliteCatalog (storage/sqlite_catalog.h): what only the embedded catalogue promises beyond the
// Catalog contract (storage_catalog_contract_test.cc): its files and lock, crash recovery, disk
// full, corruption, lookups that do not wait for an ingest, and retention on its rows.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <random>
#include <set>

#include "absl/strings/str_format.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/planning/flow/analytic.h"
#include "storage/catalog.h"
#include "storage/sqlite_catalog.h"
#include "tests/temp_dir.h"

namespace hh::storage {
namespace {

namespace fs = std::filesystem;
constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z

// Not created: Catalog::Open creates it.
std::string FreshDir(const std::string& name) {
  const std::string dir = test::TestTempDir() + "/" + name;
  fs::remove_all(dir);
  return dir;
}

// A forecast on [lon0, lon0+20] x [lat0, lat0+20], valid for 24 h from its issue time.
Forecast MakeForecast(const std::string& source, double issue_unix_s, double lon0 = -80,
                      double lat0 = 20, int n = 11) {
  const LonLatGrid grid = *LonLatGrid::FromBounds(lon0, lon0 + 20, lat0, lat0 + 20, n, n);
  Forecast fc;
  fc.source = source;
  fc.product = "p";
  fc.issue_unix_s = issue_unix_s;
  fc.files = {"a.nc"};
  fc.flow = *SampleFlow(UniformFlow(0.3, -0.1), grid, EvenTimes(issue_unix_s, 86400, 21600));
  return fc;
}

std::string Hash(int k) { return absl::StrFormat("%016x", 0x1234567800000000ULL + k); }

std::set<std::string> BlobFiles(const std::string& dir) {
  std::set<std::string> out;
  for (const auto& de : fs::directory_iterator(dir + "/blobs")) out.insert(de.path().filename());
  return out;
}

TEST(SqliteCatalogTest, IngestGetLoadAndReopen) {
  const std::string dir = FreshDir("basic");
  {
    auto cat = SqliteCatalog::Open(dir);
    ASSERT_TRUE(cat.ok()) << cat.status();
    EXPECT_EQ((*cat)->data_dir(), fs::absolute(dir).string());
    EXPECT_TRUE(fs::exists(dir + "/catalog.sqlite"));
    const Forecast fc = MakeForecast("hycom", kT0 + 1800);
    auto r = (*cat)->Ingest(fc, "abcdef0123456789");
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->id, "fc-hycom-20240101T0030Z-abcdef01");
    EXPECT_FALSE(r->already_present);
    const auto snap = (*cat)->snapshot();
    const ForecastEntry* e = snap->Get(r->id);
    ASSERT_NE(e, nullptr);
    EXPECT_EQ(e->content_hash, "abcdef0123456789");
    EXPECT_EQ(e->valid_start_unix_s, kT0 + 1800);
    EXPECT_EQ(e->valid_end_unix_s, kT0 + 1800 + 86400);
    EXPECT_DOUBLE_EQ(e->lon_max_deg, -60);
    EXPECT_EQ(e->num_times, 5);
    EXPECT_EQ(e->blob_bytes, static_cast<int64_t>(fs::file_size(e->blob_path)));
    auto loaded = (*cat)->LoadForecast(r->id);
    ASSERT_TRUE(loaded.ok()) << loaded.status();
    EXPECT_EQ(loaded->flow.times_unix_s(), fc.flow.times_unix_s());
    Velocity vel;
    ASSERT_TRUE(loaded->flow.Sample(-70, 30, kT0 + 7200, &vel));
    EXPECT_NEAR(vel.u_mps, 0.3, 1e-6);
    EXPECT_EQ((*cat)->LoadForecast("fc-nope").status().code(), absl::StatusCode::kNotFound);
  }
  auto again = Catalog::Open(dir);
  ASSERT_TRUE(again.ok());
  ASSERT_EQ((*again)->snapshot()->entries().size(), 1u);
  EXPECT_EQ((*again)->snapshot()->entries()[0].files, std::vector<std::string>{"a.nc"});
}

TEST(SqliteCatalogTest, OneOpenCatalogPerDataDirectory) {
  const std::string dir = FreshDir("lock");
  auto first = Catalog::Open(dir);
  ASSERT_TRUE(first.ok());
  auto second = Catalog::Open(dir);
  EXPECT_EQ(second.status().code(), absl::StatusCode::kFailedPrecondition) << second.status();
  first->reset();
  EXPECT_TRUE(Catalog::Open(dir).ok());
}

TEST(SqliteCatalogTest, SameContentHashIsANoOp) {
  const std::string dir = FreshDir("idempotent");
  auto cat = *Catalog::Open(dir);
  auto a = cat->Ingest(MakeForecast("cf", kT0), Hash(1));
  ASSERT_TRUE(a.ok());
  const auto before = BlobFiles(dir);
  const auto snap_before = cat->snapshot();
  // Same bytes, even if the reader reported another issue time: the hash decides.
  auto b = cat->Ingest(MakeForecast("cf", kT0 + 3600), Hash(1));
  ASSERT_TRUE(b.ok());
  EXPECT_TRUE(b->already_present);
  EXPECT_EQ(b->id, a->id);
  EXPECT_EQ(cat->snapshot()->entries().size(), 1u);
  EXPECT_EQ(cat->snapshot(), snap_before);  // nothing changed, no new snapshot
  EXPECT_EQ(BlobFiles(dir), before);
}

TEST(SqliteCatalogTest, RejectsBadIdsWithoutWriting) {
  const std::string dir = FreshDir("badid");
  auto cat = *Catalog::Open(dir);
  EXPECT_EQ(cat->Ingest(MakeForecast("../evil", kT0), Hash(1)).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(cat->Ingest(MakeForecast("cf", kT0), "xyz").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(cat->snapshot()->entries().empty());
  EXPECT_TRUE(BlobFiles(dir).empty());
  EXPECT_EQ(*MakeForecastId("cmems", kT0 + 12 * 3600 + 59, "00ff00ff99"),
            "fc-cmems-20240101T1200Z-00ff00ff");
}

TEST(SqliteCatalogTest, LatestCoveringPicksNewestIssueThatCoversRegionAndTime) {
  const std::string dir = FreshDir("latest");
  auto cat = *Catalog::Open(dir);
  auto old_fc = cat->Ingest(MakeForecast("hycom", kT0), Hash(1));
  auto new_fc = cat->Ingest(MakeForecast("hycom", kT0 + 43200), Hash(2));
  auto other = cat->Ingest(MakeForecast("cmems", kT0 + 3600, 0, -10), Hash(3));  // elsewhere
  auto pacific = cat->Ingest(MakeForecast("cf", kT0, 170, 0), Hash(4));          // 170..190
  ASSERT_TRUE(old_fc.ok() && new_fc.ok() && other.ok() && pacific.ok());
  const auto snap = cat->snapshot();
  const Region box{-75, -70, 25, 30};
  // Before the newer issue is valid only the old one covers.
  ASSERT_NE(snap->LatestCovering(box, kT0 + 3600), nullptr);
  EXPECT_EQ(snap->LatestCovering(box, kT0 + 3600)->id, old_fc->id);
  EXPECT_EQ(snap->LatestCovering(box, kT0 + 50000)->id, new_fc->id);
  EXPECT_EQ(snap->LatestCovering(box, kT0 + 43200 + 86400)->id, new_fc->id);  // last step
  EXPECT_EQ(snap->LatestCovering(box, kT0 + 43200 + 86401), nullptr);
  EXPECT_EQ(snap->LatestCovering(box, kT0 - 1), nullptr);
  EXPECT_EQ(snap->LatestCovering({-85, -70, 25, 30}, kT0 + 3600), nullptr);  // sticks out west
  EXPECT_EQ(snap->LatestCovering({-75, -70, 25, 41}, kT0 + 3600), nullptr);  // sticks out north
  EXPECT_EQ(snap->LatestCovering(box, kT0 + 3600, "cmems"), nullptr);
  EXPECT_EQ(snap->LatestCovering({5, 6, 0, 1}, kT0 + 7200)->id, other->id);
  // Across the date line, in either longitude convention.
  EXPECT_EQ(snap->LatestCovering({175, 185, 5, 6}, kT0)->id, pacific->id);
  EXPECT_EQ(snap->LatestCovering({-179, -175, 5, 6}, kT0)->id, pacific->id);
  EXPECT_EQ(snap->LatestCovering({-169, -165, 5, 6}, kT0), nullptr);
}

TEST(SqliteCatalogTest, ListBySourceAndIssueTime) {
  const std::string dir = FreshDir("list");
  auto cat = *Catalog::Open(dir);
  for (int k = 0; k < 4; ++k)
    ASSERT_TRUE(cat->Ingest(MakeForecast("hycom", kT0 + k * 86400), Hash(k)).ok());
  ASSERT_TRUE(cat->Ingest(MakeForecast("cmems", kT0 + 86400), Hash(10)).ok());
  const auto snap = cat->snapshot();
  const auto hy = snap->List("hycom", kT0 + 86400, kT0 + 2 * 86400);
  ASSERT_EQ(hy.size(), 2u);
  EXPECT_EQ(hy[0]->issue_unix_s, kT0 + 2 * 86400);  // newest first
  EXPECT_EQ(hy[1]->issue_unix_s, kT0 + 86400);
  EXPECT_EQ(snap->List("", kT0 + 86400, kT0 + 86400).size(), 2u);
  EXPECT_EQ(snap->List("cf", 0, 1e12).size(), 0u);
}

TEST(SqliteCatalogTest, DeleteRemovesRowAndBlobAndSnapshotsStayImmutable) {
  const std::string dir = FreshDir("delete");
  auto cat = *Catalog::Open(dir);
  auto a = *cat->Ingest(MakeForecast("cf", kT0), Hash(1));
  auto b = *cat->Ingest(MakeForecast("cf", kT0 + 3600), Hash(2));
  const auto held = cat->snapshot();
  const std::string blob_a = held->Get(a.id)->blob_path;
  ASSERT_TRUE(fs::exists(blob_a));
  ASSERT_TRUE(cat->Delete(a.id).ok());
  EXPECT_FALSE(fs::exists(blob_a));
  EXPECT_EQ(cat->snapshot()->Get(a.id), nullptr);
  EXPECT_NE(cat->snapshot()->Get(b.id), nullptr);
  // The snapshot taken before the delete is unchanged.
  EXPECT_EQ(held->entries().size(), 2u);
  EXPECT_NE(held->Get(a.id), nullptr);
  EXPECT_EQ(cat->Delete(a.id).code(), absl::StatusCode::kNotFound);
  cat.reset();
  auto again = *Catalog::Open(dir);
  EXPECT_EQ(again->snapshot()->entries().size(), 1u);
}

TEST(SqliteCatalogTest, PinnedForecastsSurviveDeleteAndRetention) {
  const std::string dir = FreshDir("pin");
  auto cat = *Catalog::Open(dir);
  std::vector<std::string> ids;
  for (int k = 0; k < 5; ++k) {
    ids.push_back(cat->Ingest(MakeForecast("hycom", kT0 + k * 86400), Hash(k))->id);
  }
  const std::string other = cat->Ingest(MakeForecast("cmems", kT0), Hash(20))->id;
  ASSERT_TRUE(cat->Pin(ids[0]).ok());
  EXPECT_EQ(cat->Pin("fc-missing").code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE(cat->snapshot()->Get(ids[0])->pinned);
  EXPECT_EQ(cat->Delete(ids[0]).code(), absl::StatusCode::kFailedPrecondition);

  // Keep the newest 2 hycom cycles: ids[1], ids[2] go; ids[0] is pinned; cmems untouched.
  auto deleted = cat->ApplyRetention({.max_cycles_per_source = 2});
  ASSERT_TRUE(deleted.ok()) << deleted.status();
  EXPECT_THAT(*deleted, ::testing::UnorderedElementsAre(ids[1], ids[2]));
  const auto snap = cat->snapshot();
  EXPECT_NE(snap->Get(ids[0]), nullptr);
  EXPECT_NE(snap->Get(ids[3]), nullptr);
  EXPECT_NE(snap->Get(ids[4]), nullptr);
  EXPECT_NE(snap->Get(other), nullptr);
  EXPECT_EQ(BlobFiles(dir).size(), 4u);

  // A byte budget of one blob: oldest unpinned go first, the pinned one stays.
  const int64_t one = snap->Get(ids[4])->blob_bytes;
  deleted = cat->ApplyRetention({.max_total_bytes = one});
  ASSERT_TRUE(deleted.ok());
  EXPECT_THAT(*deleted, ::testing::UnorderedElementsAre(other, ids[3], ids[4]));
  EXPECT_EQ(cat->snapshot()->entries().size(), 1u);
  EXPECT_NE(cat->snapshot()->Get(ids[0]), nullptr);

  // Persisted: after reopening the pin still holds; once unpinned it can go.
  cat.reset();
  cat = *Catalog::Open(dir);
  EXPECT_TRUE(cat->snapshot()->Get(ids[0])->pinned);
  ASSERT_TRUE(cat->Unpin(ids[0]).ok());
  deleted = cat->ApplyRetention({.max_total_bytes = 1});
  ASSERT_TRUE(deleted.ok());
  EXPECT_THAT(*deleted, ::testing::ElementsAre(ids[0]));
  EXPECT_TRUE(BlobFiles(dir).empty());
}

// The ids a caller keeps (forecasts in use: a served value's, a running solve's) survive both
// rules like pinned ones, without being pinned or persisted.
TEST(SqliteCatalogTest, RetentionSkipsTheIdsToKeep) {
  const std::string dir = FreshDir("keep");
  auto cat = *Catalog::Open(dir);
  std::vector<std::string> ids;
  for (int k = 0; k < 3; ++k) {
    ids.push_back(cat->Ingest(MakeForecast("hycom", kT0 + k * 86400), Hash(k))->id);
  }
  auto deleted = cat->ApplyRetention({.max_cycles_per_source = 1}, {ids[0]});
  ASSERT_TRUE(deleted.ok()) << deleted.status();
  EXPECT_THAT(*deleted, ::testing::ElementsAre(ids[1]));
  EXPECT_NE(cat->snapshot()->Get(ids[0]), nullptr);
  EXPECT_FALSE(cat->snapshot()->Get(ids[0])->pinned);
  deleted = cat->ApplyRetention({.max_total_bytes = 1}, {ids[0]});
  ASSERT_TRUE(deleted.ok());
  EXPECT_THAT(*deleted, ::testing::ElementsAre(ids[2]));
  EXPECT_EQ(cat->snapshot()->entries().size(), 1u);
  deleted = cat->ApplyRetention({.max_total_bytes = 1});  // no longer kept: it goes
  ASSERT_TRUE(deleted.ok());
  EXPECT_THAT(*deleted, ::testing::ElementsAre(ids[0]));
}

TEST(SqliteCatalogTest, DiskFullLeavesCatalogUnchangedAndNoTempFile) {
  const std::string dir = FreshDir("enospc");
  // The hooks act only once armed, after the first (good) ingest.
  bool armed = false;
  bool wrote_something = false;
  std::vector<IngestStep> steps;
  IngestHooks hooks;
  hooks.write_fault = [&](size_t written) {
    if (!armed || written == 0) return 0;  // let the first chunk through, then fail
    wrote_something = true;
    return ENOSPC;
  };
  hooks.on_step = [&](IngestStep s) {
    if (armed) steps.push_back(s);
  };
  auto cat = *SqliteCatalog::Open(dir, hooks);
  ASSERT_TRUE(cat->Ingest(MakeForecast("cf", kT0), Hash(1)).ok());
  const auto before_files = BlobFiles(dir);
  const auto before = cat->snapshot();
  armed = true;
  // Large enough for two write chunks (8 MiB each).
  const Forecast big = MakeForecast("cf", kT0 + 3600, -80, 20, 700);
  auto r = cat->Ingest(big, Hash(2));
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(wrote_something);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kResourceExhausted) << r.status();
  EXPECT_TRUE(steps.empty());
  EXPECT_EQ(cat->snapshot(), before);
  EXPECT_EQ(BlobFiles(dir), before_files);
  cat.reset();
  EXPECT_EQ((*Catalog::Open(dir))->snapshot()->entries().size(), 1u);
}

TEST(SqliteCatalogTest, OpenRemovesStrayTempsAndUnreferencedBlobs) {
  const std::string dir = FreshDir("recover");
  {
    auto cat = *Catalog::Open(dir);
    ASSERT_TRUE(cat->Ingest(MakeForecast("cf", kT0), Hash(1)).ok());
  }
  std::ofstream(dir + "/blobs/fc-cf-x.hhb.tmp") << "partial";
  std::ofstream(dir + "/blobs/fc-cf-orphan.hhb") << "no row";
  auto cat = *Catalog::Open(dir);
  const auto files = BlobFiles(dir);
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(*files.begin(), fs::path(cat->snapshot()->entries()[0].blob_path).filename());
  EXPECT_TRUE(cat->LoadForecast(cat->snapshot()->entries()[0].id).ok());
}

TEST(SqliteCatalogTest, CorruptedBlobLoadsAsDataLoss) {
  const std::string dir = FreshDir("corrupt");
  auto cat = *Catalog::Open(dir);
  const std::string id = cat->Ingest(MakeForecast("cf", kT0), Hash(1))->id;
  const std::string path = cat->snapshot()->Get(id)->blob_path;
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(path) / 2));
    f.put('\x7f');
  }
  const auto r = cat->LoadForecast(id);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss) << r.status();
}

// Readers are never blocked by a writer: while an ingest sits inside its transaction (holding
// the writer lock), another thread takes a snapshot and looks up, and sees the old state.
TEST(SqliteCatalogTest, LookupsDoNotWaitForAnIngest) {
  const std::string dir = FreshDir("concurrent");
  std::unique_ptr<SqliteCatalog> cat;
  bool armed = false;  // after the first ingest
  bool reader_done = false;
  std::string seen;
  IngestHooks hooks;
  hooks.on_step = [&](IngestStep s) {
    if (!armed || s != IngestStep::kBeforeCommit) return;
    auto fut = std::async(std::launch::async, [&] {
      const ForecastEntry* e = cat->snapshot()->LatestCovering({-75, -70, 25, 30}, kT0 + 7200);
      return e ? e->id : std::string();
    });
    reader_done = fut.wait_for(std::chrono::seconds(5)) == std::future_status::ready;
    if (reader_done) seen = fut.get();
  };
  cat = *SqliteCatalog::Open(dir, hooks);
  const std::string old_id = cat->Ingest(MakeForecast("cf", kT0), Hash(1))->id;
  armed = true;
  auto r = cat->Ingest(MakeForecast("cf", kT0 + 3600), Hash(2));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(reader_done);
  EXPECT_EQ(seen, old_id);
  EXPECT_EQ(cat->snapshot()->LatestCovering({-75, -70, 25, 30}, kT0 + 7200)->id, r->id);
}

// Crash consistency: a child process ingests and is SIGKILLed at each step; the parent then
// reopens the catalog and checks it holds either nothing (and no blob) or the complete forecast.
class StorageCatalogCrashTest : public ::testing::TestWithParam<IngestStep> {};

TEST_P(StorageCatalogCrashTest, KilledIngestLeavesOldOrNewState) {
  const IngestStep kill_at = GetParam();
  const std::string dir = FreshDir("crash" + std::to_string(static_cast<int>(kill_at)));
  std::string kept_id;
  {
    auto cat = *Catalog::Open(dir);
    kept_id = cat->Ingest(MakeForecast("cf", kT0), Hash(1))->id;
  }
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    IngestHooks hooks;
    hooks.on_step = [&](IngestStep s) {
      if (s == kill_at) ::raise(SIGKILL);
    };
    auto cat = SqliteCatalog::Open(dir, hooks);
    if (!cat.ok()) ::_exit(2);
    (void)(*cat)->Ingest(MakeForecast("cf", kT0 + 3600), Hash(2));
    ::_exit(3);  // the hook did not fire
  }
  int wstatus = 0;
  ASSERT_EQ(::waitpid(pid, &wstatus, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(wstatus)) << "child exit " << WEXITSTATUS(wstatus);
  ASSERT_EQ(WTERMSIG(wstatus), SIGKILL);

  auto cat = Catalog::Open(dir);
  ASSERT_TRUE(cat.ok()) << cat.status();
  const auto snap = (*cat)->snapshot();
  ASSERT_NE(snap->Get(kept_id), nullptr);
  ASSERT_TRUE((*cat)->LoadForecast(kept_id).ok());
  const std::string new_id = *MakeForecastId("cf", kT0 + 3600, Hash(2));
  const bool committed = kill_at == IngestStep::kCommitted;
  std::set<std::string> expected_files = {kept_id + ".hhb"};
  if (committed) {
    ASSERT_EQ(snap->entries().size(), 2u);
    ASSERT_NE(snap->Get(new_id), nullptr);
    auto fc = (*cat)->LoadForecast(new_id);
    ASSERT_TRUE(fc.ok()) << fc.status();
    EXPECT_EQ(fc->issue_unix_s, kT0 + 3600);
    expected_files.insert(new_id + ".hhb");
  } else {
    EXPECT_EQ(snap->entries().size(), 1u);
    EXPECT_EQ(snap->Get(new_id), nullptr);
  }
  EXPECT_EQ(BlobFiles(dir), expected_files);
  // And the interrupted ingest can simply be retried.
  auto retry = (*cat)->Ingest(MakeForecast("cf", kT0 + 3600), Hash(2));
  ASSERT_TRUE(retry.ok()) << retry.status();
  EXPECT_EQ(retry->id, new_id);
  EXPECT_EQ(retry->already_present, committed);
  EXPECT_TRUE((*cat)->LoadForecast(new_id).ok());
}

std::string StepName(const ::testing::TestParamInfo<IngestStep>& info) {
  static const char* const kNames[] = {"TempWritten", "TempSynced",   "Renamed",
                                       "DirSynced",   "BeforeCommit", "Committed"};
  return kNames[static_cast<int>(info.param)];
}

INSTANTIATE_TEST_SUITE_P(EveryStep, StorageCatalogCrashTest,
                         ::testing::Values(IngestStep::kTempWritten, IngestStep::kTempSynced,
                                           IngestStep::kRenamed, IngestStep::kDirSynced,
                                           IngestStep::kBeforeCommit, IngestStep::kCommitted),
                         StepName);

// 1000 forecasts in the snapshot (the covering lookup is a scan over a flat key array; its speed
// is bench/storage_bench.cc's BM_LatestCovering1000 and BM_LatestCoveringMiss1000): hits and full
// scans without a hit, with and without a source, agree with a brute-force reading of the
// contract (the newest issue, ties by id, whose grid contains the region and whose valid times
// contain t).
TEST(SqliteCatalogTest, LatestCoveringMatchesABruteForceScanOver1000Forecasts) {
  std::vector<ForecastEntry> entries;
  for (int k = 0; k < 1000; ++k) {
    ForecastEntry e;
    e.id = "fc-" + std::to_string(k);
    e.source = k % 2 ? "hycom" : "cmems";
    // Every 7th issue time is shared by two forecasts: ties are broken by id.
    e.issue_unix_s = kT0 + (k - (k % 7 == 1)) * 3600.0;
    e.valid_start_unix_s = e.issue_unix_s;
    e.valid_end_unix_s = e.issue_unix_s + 5 * 86400;
    e.lon_min_deg = (k % 10) * 10.0;
    e.lon_max_deg = e.lon_min_deg + 30;
    e.lat_min_deg = -10 + (k % 3) * 5;
    e.lat_max_deg = 30;
    entries.push_back(e);
  }
  const CatalogSnapshot snap(entries);
  const Region box{1, 2, 0, 1};         // only k % 10 == 0 covers
  const double t = kT0 + 100 * 3600.0;  // only k <= 100 and k >= 100 - 120 are valid
  const ForecastEntry* hit = snap.LatestCovering(box, t);
  ASSERT_NE(hit, nullptr);
  EXPECT_EQ(hit->id, "fc-100");
  EXPECT_EQ(snap.LatestCovering({-50, -49, 0, 1}, t), nullptr);  // no hit: the whole scan

  // Brute force over the unsorted input.
  auto expected = [&](const Region& r, double when, const std::string& source) {
    const ForecastEntry* best = nullptr;
    for (const ForecastEntry& e : entries) {
      if (!source.empty() && e.source != source) continue;
      if (when < e.valid_start_unix_s || when > e.valid_end_unix_s) continue;
      if (r.lon_min_deg < e.lon_min_deg || r.lon_max_deg > e.lon_max_deg) continue;
      if (r.lat_min_deg < e.lat_min_deg || r.lat_max_deg > e.lat_max_deg) continue;
      if (best == nullptr || e.issue_unix_s > best->issue_unix_s ||
          (e.issue_unix_s == best->issue_unix_s && e.id < best->id)) {
        best = &e;
      }
    }
    return best;
  };
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> lon(-20, 130), lat(-20, 35), width(0.5, 25),
      when(kT0 - 86400, kT0 + 1200 * 3600.0);
  int hits = 0, misses = 0;
  for (int q = 0; q < 3000; ++q) {
    const double x = lon(rng), y = lat(rng);
    const Region r{x, x + width(rng), y, y + width(rng) / 4};
    const double at = when(rng);
    const std::string source = q % 3 == 0 ? "" : (q % 3 == 1 ? "hycom" : "cmems");
    const ForecastEntry* want = expected(r, at, source);
    const ForecastEntry* got = snap.LatestCovering(r, at, source);
    if (want == nullptr) {
      ++misses;
      EXPECT_EQ(got, nullptr) << "query " << q << ": got " << got->id;
    } else {
      ++hits;
      ASSERT_NE(got, nullptr) << "query " << q << ": want " << want->id;
      EXPECT_EQ(got->id, want->id) << "query " << q;
    }
  }
  EXPECT_GT(hits, 300);
  EXPECT_GT(misses, 300);
}

}  // namespace
}  // namespace hh::storage
