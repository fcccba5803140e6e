#include "server/ingest/inbox.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "gtest/gtest.h"
#include "server/planning/flow/analytic.h"
#include "storage/hash.h"
#include "tests/temp_dir.h"

namespace hh::ingest {
namespace {

using storage::Catalog;
using storage::ForecastEntry;
using storage::HashFiles;

namespace fs = std::filesystem;
constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z

std::string FreshDir(const std::string& name) {
  const std::string dir = test::FreshTestDir(name);
  fs::create_directories(dir + "/inbox");
  return dir;
}

void Write(const std::string& path, const std::string& text, bool old = true) {
  std::ofstream(path, std::ios::binary) << text;
  if (old) {
    const auto t = fs::last_write_time(path) - std::chrono::hours(1);
    fs::last_write_time(path, t);
  }
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Fake reader: a file whose text starts with "good" is one time step (its issue hour is the
// number after "good"); anything else is rejected as unreadable.
absl::StatusOr<std::pair<Forecast, std::string>> FakeReader(const std::vector<std::string>& paths,
                                                            const ReadOptions& = {}) {
  const LonLatGrid grid = *LonLatGrid::FromBounds(-80, -60, 20, 40, 6, 6);
  std::vector<double> times;
  double issue = 0;
  for (size_t k = 0; k < paths.size(); ++k) {
    const std::string text = ReadAll(paths[k]);
    if (text.rfind("good", 0) != 0) {
      return absl::InvalidArgumentError("not a forecast file: " +
                                        fs::path(paths[k]).filename().string());
    }
    if (k == 0) issue = kT0 + 3600.0 * std::stoi(text.substr(4));
    times.push_back(issue + 3600.0 * k);
  }
  absl::StatusOr<std::string> hash = HashFiles(paths);
  if (!hash.ok()) return hash.status();
  Forecast fc;
  fc.source = "cf";
  fc.issue_unix_s = issue;
  fc.files = paths;
  absl::StatusOr<FlowField> flow = SampleFlow(UniformFlow(0.2, 0.1), grid, times);
  if (!flow.ok()) return flow.status();
  fc.flow = *std::move(flow);
  return std::make_pair(std::move(fc), *hash);
}

std::set<std::string> Names(const std::string& dir) {
  std::set<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& de : fs::directory_iterator(dir)) out.insert(de.path().filename());
  return out;
}

const InboxItem* Find(const std::vector<InboxItem>& items, const std::string& name) {
  for (const InboxItem& i : items) {
    if (i.name == name) return &i;
  }
  return nullptr;
}

TEST(InboxTest, GoodBadAndInProgressFiles) {
  const std::string dir = FreshDir("mix");
  auto cat = *Catalog::Open(dir);
  const std::string in = dir + "/inbox/";
  Write(in + "a_good.nc", "good1");
  Write(in + "b_bad.nc", "garbage");
  Write(in + "c_writing.nc.part", "good2");
  Write(in + "d_fresh.nc", "good3", /*old=*/false);
  fs::create_directories(in + "e_cycle");
  Write(in + "e_cycle/t000.nc", "good5");
  Write(in + "e_cycle/t001.nc", "good5 second step");
  Write(in + "e_cycle/t002.nc", "good5 third step");
  fs::last_write_time(in + "e_cycle", fs::last_write_time(in + "e_cycle/t000.nc"));

  auto items = ProcessInbox(dir, *cat, FakeReader, {.min_age_s = 60});
  ASSERT_TRUE(items.ok()) << items.status();
  ASSERT_EQ(items->size(), 5u);  // every entry is reported

  const InboxItem* good = Find(*items, "a_good.nc");
  ASSERT_NE(good, nullptr);
  EXPECT_EQ(good->outcome, InboxOutcome::kIngested);
  EXPECT_EQ(good->moved_to, dir + "/archive/a_good.nc");
  EXPECT_NE(cat->snapshot()->Get(good->forecast_id), nullptr);

  const InboxItem* bad = Find(*items, "b_bad.nc");
  ASSERT_NE(bad, nullptr);
  EXPECT_EQ(bad->outcome, InboxOutcome::kRejected);
  EXPECT_EQ(bad->status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ReadAll(dir + "/failed/b_bad.nc"), "garbage");
  EXPECT_EQ(ReadAll(dir + "/failed/b_bad.nc.reason"),
            "INVALID_ARGUMENT: not a forecast file: b_bad.nc\n");

  EXPECT_EQ(Find(*items, "c_writing.nc.part")->outcome, InboxOutcome::kDeferred);
  EXPECT_EQ(Find(*items, "d_fresh.nc")->outcome, InboxOutcome::kDeferred);

  const InboxItem* cycle = Find(*items, "e_cycle");
  ASSERT_NE(cycle, nullptr);
  ASSERT_EQ(cycle->outcome, InboxOutcome::kIngested) << cycle->status;
  const ForecastEntry* e = cat->snapshot()->Get(cycle->forecast_id);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->num_times, 3);  // three files merged into one forecast
  EXPECT_EQ(e->content_hash,
            *HashFiles({dir + "/archive/e_cycle/t000.nc", dir + "/archive/e_cycle/t001.nc",
                        dir + "/archive/e_cycle/t002.nc"}));

  EXPECT_EQ(Names(dir + "/inbox"), (std::set<std::string>{"c_writing.nc.part", "d_fresh.nc"}));
  EXPECT_EQ(Names(dir + "/archive"), (std::set<std::string>{"a_good.nc", "e_cycle"}));
  EXPECT_EQ(Names(dir + "/failed"), (std::set<std::string>{"b_bad.nc", "b_bad.nc.reason"}));
  EXPECT_EQ(cat->snapshot()->entries().size(), 2u);

  // Once finished and old enough, the deferred files go through.
  fs::rename(in + "c_writing.nc.part", in + "c_writing.nc");
  fs::last_write_time(in + "c_writing.nc", fs::last_write_time(dir + "/archive/a_good.nc"));
  items = ProcessInbox(dir, *cat, FakeReader, {.min_age_s = 0});
  ASSERT_TRUE(items.ok());
  EXPECT_EQ(Find(*items, "c_writing.nc")->outcome, InboxOutcome::kIngested);
  EXPECT_EQ(Find(*items, "d_fresh.nc")->outcome, InboxOutcome::kIngested);
  EXPECT_TRUE(Names(dir + "/inbox").empty());
  EXPECT_EQ(cat->snapshot()->entries().size(), 4u);
}

TEST(InboxTest, DuplicateIsArchivedWithTheExistingIdAndNameClashesAreKept) {
  const std::string dir = FreshDir("dup");
  auto cat = *Catalog::Open(dir);
  Write(dir + "/inbox/x.nc", "good7");
  auto first = ProcessInbox(dir, *cat, FakeReader, {.min_age_s = 0});
  ASSERT_TRUE(first.ok());
  ASSERT_EQ((*first)[0].outcome, InboxOutcome::kIngested);
  Write(dir + "/inbox/x.nc", "good7");  // the same bytes again, same name
  auto second = ProcessInbox(dir, *cat, FakeReader, {.min_age_s = 0});
  ASSERT_TRUE(second.ok());
  ASSERT_EQ(second->size(), 1u);
  EXPECT_EQ((*second)[0].outcome, InboxOutcome::kDuplicate);
  EXPECT_EQ((*second)[0].forecast_id, (*first)[0].forecast_id);
  EXPECT_EQ((*second)[0].moved_to, dir + "/archive/x.nc.1");
  EXPECT_EQ(Names(dir + "/archive"), (std::set<std::string>{"x.nc", "x.nc.1"}));
  EXPECT_EQ(cat->snapshot()->entries().size(), 1u);
}

TEST(InboxTest, DataDirOverloadOpensTheCatalog) {
  const std::string dir = FreshDir("by_dir");
  Write(dir + "/inbox/w.nc", "good4");
  {
    auto held = *Catalog::Open(dir);
    EXPECT_EQ(ProcessInbox(dir, FakeReader, {.min_age_s = 0}).status().code(),
              absl::StatusCode::kFailedPrecondition);
  }
  EXPECT_TRUE(fs::exists(dir + "/inbox/w.nc"));
  auto items = ProcessInbox(dir, FakeReader, {.min_age_s = 0});
  ASSERT_TRUE(items.ok()) << items.status();
  ASSERT_EQ(items->size(), 1u);
  EXPECT_EQ((*items)[0].outcome, InboxOutcome::kIngested);
  EXPECT_EQ((*Catalog::Open(dir))->snapshot()->Get((*items)[0].forecast_id)->issue_unix_s,
            kT0 + 4 * 3600);
}

TEST(InboxTest, SymlinksAndEmptyCyclesAreRejected) {
  const std::string dir = FreshDir("symlink");
  auto cat = *Catalog::Open(dir);
  Write(dir + "/outside.nc", "good1");
  fs::create_symlink(dir + "/outside.nc", dir + "/inbox/link.nc");
  fs::create_directories(dir + "/inbox/empty");
  fs::last_write_time(dir + "/inbox/empty", fs::last_write_time(dir + "/outside.nc"));
  auto items = ProcessInbox(dir, *cat, FakeReader, {.min_age_s = 60});
  ASSERT_TRUE(items.ok());
  ASSERT_EQ(items->size(), 2u);
  for (const InboxItem& i : *items) {
    EXPECT_EQ(i.outcome, InboxOutcome::kRejected) << i.name;
    EXPECT_TRUE(fs::exists(dir + "/failed/" + i.name + ".reason")) << i.name;
  }
  EXPECT_TRUE(fs::exists(dir + "/outside.nc"));  // the link target is untouched
  EXPECT_TRUE(cat->snapshot()->entries().empty());
}

TEST(InboxTest, ResolveInboxPathRejectsEscapes) {
  const std::string dir = FreshDir("resolve");
  auto ok = ResolveInboxPath(dir, "a.nc");
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_EQ(*ok, fs::path(dir + "/inbox/a.nc").lexically_normal().string());
  EXPECT_TRUE(ResolveInboxPath(dir, "cycle/t000.nc").ok());
  for (const std::string& bad : std::vector<std::string>{
           "", "../x.nc", "cycle/../../x.nc", "/etc/passwd", "..", std::string("a\0b", 3), "."}) {
    auto r = ResolveInboxPath(dir, bad);
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << "'" << bad << "'";
  }
  // A symlink inside the inbox that points out of it.
  fs::create_directories(dir + "/elsewhere");
  fs::create_directory_symlink(dir + "/elsewhere", dir + "/inbox/sneaky");
  EXPECT_EQ(ResolveInboxPath(dir, "sneaky/x.nc").status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(InboxTest, CatalogFailureLeavesTheFileInTheInbox) {
  const std::string dir = FreshDir("catalog_failure");
  auto cat = *Catalog::Open(dir);
  Write(dir + "/inbox/y.nc", "good1");
  // A reader that produces a forecast the catalog cannot take: disk-full style errors must not
  // move the file to failed/, invalid forecasts must.
  auto full_disk = [](const std::vector<std::string>&,
                      const ReadOptions&) -> absl::StatusOr<std::pair<Forecast, std::string>> {
    return absl::ResourceExhaustedError("reader scratch space full");
  };
  auto items = ProcessInbox(dir, *cat, full_disk, {.min_age_s = 0});
  ASSERT_TRUE(items.ok());
  // Reader errors are the input's fault and always rejected.
  EXPECT_EQ((*items)[0].outcome, InboxOutcome::kRejected);
  Write(dir + "/inbox/z.nc", "good2");
  fs::remove_all(dir + "/blobs");
  std::ofstream(dir + "/blobs") << "not a directory";  // makes every blob write fail
  items = ProcessInbox(dir, *cat, FakeReader, {.min_age_s = 0});
  ASSERT_TRUE(items.ok());
  ASSERT_EQ(items->size(), 1u);
  EXPECT_EQ((*items)[0].outcome, InboxOutcome::kDeferred);
  EXPECT_FALSE((*items)[0].status.ok());
  EXPECT_TRUE(fs::exists(dir + "/inbox/z.nc"));
  EXPECT_TRUE(cat->snapshot()->entries().empty());
}

}  // namespace
}  // namespace hh::ingest
