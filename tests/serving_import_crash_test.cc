// Nothing lost in a crash (issue 13): a child process imports a forecast upload and is SIGKILLed
// at each step of the import (the Backend's ImportStep hooks and the catalog's IngestStep hooks);
// the parent then opens the data directory again and checks that the import ends either DONE
// (the forecast catalogued once) or FAILED with the upload in DATA/failed/ and its reason, never
// pending and never 404, and that nothing stays in DATA/imports/ but finished records.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "hitchhike/v1/forecast.pb.h"
#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/planning/flow/analytic.h"
#include "server/serving/backend.h"
#include "storage/sqlite_catalog.h"
#include "tests/import_test_util.h"
#include "tests/temp_dir.h"
#include "tests/test_util.h"
#include "tests/wait_util.h"

namespace hh::serving {
namespace {

namespace fs = std::filesystem;
namespace v1 = hitchhike::v1;
using test::kT0;
using test::Names;

BackendOptions At(const std::string& data_dir) {
  BackendOptions o;
  o.data_dir = data_dir;
  return o;
}

struct KillPoint {
  const char* name;
  std::optional<ImportStep> import_step;
  std::optional<storage::IngestStep> ingest_step;
  bool good_file = true;
};

std::ostream& operator<<(std::ostream& os, const KillPoint& k) { return os << k.name; }

// The child: opens the backend with the hooks, imports `content` as fc.nc, waits for it to be
// done. Exit 3 when the kill point was never reached.
[[noreturn]] void ChildImport(const std::string& data_dir, const KillPoint& k,
                              const std::string& content) {
  BackendOptions o;
  o.data_dir = data_dir;
  o.import_step = [&k](ImportStep s) {
    if (k.import_step && s == *k.import_step) ::raise(SIGKILL);
  };
  o.stores.open_catalog =
      [&k](const std::string& dir) -> absl::StatusOr<std::unique_ptr<storage::Catalog>> {
    storage::IngestHooks hooks;
    hooks.on_step = [&k](storage::IngestStep s) {
      if (k.ingest_step && s == *k.ingest_step) ::raise(SIGKILL);
    };
    return storage::SqliteCatalog::Open(dir, std::move(hooks));
  };
  auto b = Backend::Open(o);
  if (!b.ok()) ::_exit(2);
  ImportRequest r;
  r.filename = "fc.nc";
  r.content = &content;
  auto id = (*b)->Import(r);
  if (!id.ok()) ::_exit(4);
  for (int i = 0; i < 30000; ++i) {  // at most 30 s
    auto op = (*b)->GetOperation(*id);
    if (op.ok() && op->done()) ::_exit(3);
    ::usleep(1000);
  }
  ::_exit(5);
}

// Runs ChildImport in a child process and checks it died of SIGKILL.
void KillAChild(const std::string& data_dir, const KillPoint& k, const std::string& content) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) ChildImport(data_dir, k, content);
  int wstatus = 0;
  ASSERT_EQ(::waitpid(pid, &wstatus, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(wstatus)) << "child exit " << WEXITSTATUS(wstatus);
  ASSERT_EQ(WTERMSIG(wstatus), SIGKILL);
}

// The import operations the backend lists, once every one is done.
std::vector<v1::Operation> DoneImports(Backend& b) {
  std::vector<v1::Operation> out;
  EXPECT_TRUE(test::WaitUntil(
      [&] {
        out.clear();
        for (v1::Operation& op : b.ListOperations("")) {
          if (op.name().starts_with("operations/import-")) out.push_back(op);
        }
        return std::all_of(out.begin(), out.end(), [](const v1::Operation& o) { return o.done(); });
      },
      "every import done"));
  return out;
}

class ImportCrashTest : public ::testing::TestWithParam<KillPoint> {};

TEST_P(ImportCrashTest, AKilledImportEndsDoneOrFailedAfterTheRestart) {
  const KillPoint& k = GetParam();
  const std::string dir = test::TestTempDir();
  const std::string data = dir + "/data";
  const std::string content =
      k.good_file ? test::ForecastBytes(dir, kT0) : std::string("not NetCDF at all");
  KillAChild(data, k, content);
  if (HasFatalFailure()) return;

  for (int restart = 0; restart < 2; ++restart) {  // the outcome is also stable over restarts
    SCOPED_TRACE("restart " + std::to_string(restart));
    auto b = Backend::Open(At(data));
    ASSERT_TRUE(b.ok()) << b.status();
    const std::vector<v1::Operation> ops = DoneImports(**b);
    const auto cat = (*b)->snapshot()->catalog;
    std::vector<std::string> leftovers;
    for (const std::string& n : Names(data + "/imports")) {
      if (!n.ends_with(".done")) leftovers.push_back(n);
    }
    EXPECT_TRUE(leftovers.empty()) << leftovers[0];
    if (k.import_step == ImportStep::kStaged) {
      // The client never got an operation: no operation, the upload is in failed/.
      EXPECT_TRUE(ops.empty());
      const std::vector<std::string> failed = Names(data + "/failed");
      ASSERT_EQ(failed.size(), 2u);
      std::ifstream reason(data + "/failed/" + failed[1]);
      std::string line;
      std::getline(reason, line);
      EXPECT_TRUE(line.starts_with("ABORTED: ORPHANED")) << line;
      EXPECT_EQ(cat->entries().size(), 0u);
      continue;
    }
    ASSERT_EQ(ops.size(), 1u);
    const v1::Operation& op = ops[0];
    if (k.good_file) {
      ASSERT_TRUE(op.has_response()) << op.DebugString();
      v1::ImportForecastResponse resp;
      ASSERT_TRUE(op.response().UnpackTo(&resp));
      ASSERT_EQ(cat->entries().size(), 1u);
      EXPECT_EQ(resp.forecast().forecast_id(), cat->entries()[0].id);
      EXPECT_TRUE(Names(data + "/failed").empty());
    } else {
      ASSERT_TRUE(op.has_error()) << op.DebugString();
      EXPECT_EQ(op.error().code(), static_cast<int>(absl::StatusCode::kInvalidArgument));
      EXPECT_EQ(Names(data + "/failed"), (std::vector<std::string>{"fc.nc", "fc.nc.reason"}));
      EXPECT_EQ(cat->entries().size(), 0u);
    }
  }
}

using storage::IngestStep;
INSTANTIATE_TEST_SUITE_P(
    EveryStep, ImportCrashTest,
    ::testing::Values(KillPoint{"Staged", ImportStep::kStaged, {}},
                      KillPoint{"Accepted", ImportStep::kAccepted, {}},
                      KillPoint{"Started", ImportStep::kStarted, {}},
                      KillPoint{"BlobTempWritten", {}, IngestStep::kTempWritten},
                      KillPoint{"BlobTempSynced", {}, IngestStep::kTempSynced},
                      KillPoint{"BlobRenamed", {}, IngestStep::kRenamed},
                      KillPoint{"BlobDirSynced", {}, IngestStep::kDirSynced},
                      KillPoint{"BeforeCommit", {}, IngestStep::kBeforeCommit},
                      KillPoint{"Committed", {}, IngestStep::kCommitted},
                      KillPoint{"Ingested", ImportStep::kIngested, {}},
                      KillPoint{"Finished", ImportStep::kFinished, {}},
                      KillPoint{"BadFileStarted", ImportStep::kStarted, {}, false},
                      KillPoint{"BadFileIngested", ImportStep::kIngested, {}, false},
                      KillPoint{"BadFileFinished", ImportStep::kFinished, {}, false}),
    [](const ::testing::TestParamInfo<KillPoint>& info) { return std::string(info.param.name); });

// An upload that kills the server every time it is read (here: a kill as soon as the job starts)
// is not retried forever: after import_max_attempts interrupted starts it is FAILED (ABORTED)
// and the upload is in failed/ with the reason.
TEST(ImportCrashLoopTest, AnImportInterruptedAgainAndAgainFailsAfterMaxAttempts) {
  const std::string dir = test::TestTempDir();
  const std::string data = dir + "/data";
  const std::string content = test::ForecastBytes(dir, kT0);
  const KillPoint k{"Started", ImportStep::kStarted, {}};
  KillAChild(data, k, content);  // attempt 1, killed
  if (HasFatalFailure()) return;
  // Attempts 2 and 3: a restart runs the pending import again, and it is killed again.
  for (int i = 0; i < 2; ++i) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      BackendOptions o;
      o.data_dir = data;
      o.import_step = [](ImportStep s) {
        if (s == ImportStep::kStarted) ::raise(SIGKILL);
      };
      auto b = Backend::Open(o);
      if (!b.ok()) ::_exit(2);
      ::sleep(30);
      ::_exit(3);
    }
    int wstatus = 0;
    ASSERT_EQ(::waitpid(pid, &wstatus, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(wstatus)) << "restart " << i << ": exit " << WEXITSTATUS(wstatus);
  }
  auto b = Backend::Open(At(data));
  ASSERT_TRUE(b.ok()) << b.status();
  const std::vector<v1::Operation> ops = DoneImports(**b);
  ASSERT_EQ(ops.size(), 1u);
  ASSERT_TRUE(ops[0].has_error()) << ops[0].DebugString();
  EXPECT_EQ(ops[0].error().code(), static_cast<int>(absl::StatusCode::kAborted));
  EXPECT_NE(ops[0].error().message().find("interrupted 3 times"), std::string::npos)
      << ops[0].error().message();
  EXPECT_EQ(Names(data + "/failed"), (std::vector<std::string>{"fc.nc", "fc.nc.reason"}));
  EXPECT_EQ((*b)->snapshot()->catalog->entries().size(), 0u);
}

}  // namespace
}  // namespace hh::serving
