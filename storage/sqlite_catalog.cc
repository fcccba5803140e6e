#include "storage/sqlite_catalog.h"

#include <dirent.h>
#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/time/time.h"
#include "storage/forecast_blob.h"
#include "storage/fs_util.h"
#include "storage/sqlite_util.h"

namespace hh::storage {
namespace {

namespace fs = std::filesystem;

constexpr char kBlobSuffix[] = ".hhb";
constexpr char kTempSuffix[] = ".tmp";

double NowUnixS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

using Stmt = SqliteStmt;

absl::Status Exec(sqlite3* db, const char* sql) { return SqliteExec(db, sql); }

constexpr char kSchema[] = R"sql(
CREATE TABLE IF NOT EXISTS forecasts (
  id TEXT PRIMARY KEY,
  source TEXT NOT NULL,
  product TEXT NOT NULL,
  issue_unix_s REAL NOT NULL,
  valid_start_unix_s REAL NOT NULL,
  valid_end_unix_s REAL NOT NULL,
  lon_min_deg REAL NOT NULL,
  lon_max_deg REAL NOT NULL,
  lat_min_deg REAL NOT NULL,
  lat_max_deg REAL NOT NULL,
  nlon INTEGER NOT NULL,
  nlat INTEGER NOT NULL,
  num_times INTEGER NOT NULL,
  content_hash TEXT NOT NULL UNIQUE,
  blob_name TEXT NOT NULL,
  blob_bytes INTEGER NOT NULL,
  pinned INTEGER NOT NULL DEFAULT 0,
  ingested_unix_s REAL NOT NULL,
  files TEXT NOT NULL
);
CREATE INDEX IF NOT EXISTS forecasts_by_source_issue ON forecasts (source, issue_unix_s);
CREATE TABLE IF NOT EXISTS catalog_meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
INSERT OR IGNORE INTO catalog_meta (key, value) VALUES ('schema_version', '1');
)sql";

constexpr char kSelectAll[] =
    "SELECT id, source, product, issue_unix_s, valid_start_unix_s, valid_end_unix_s, "
    "lon_min_deg, lon_max_deg, lat_min_deg, lat_max_deg, nlon, nlat, num_times, content_hash, "
    "blob_name, blob_bytes, pinned, ingested_unix_s, files FROM forecasts";

}  // namespace

absl::StatusOr<std::unique_ptr<SqliteCatalog>> SqliteCatalog::Open(const std::string& data_dir,
                                                                   IngestHooks hooks) {
  if (data_dir.empty()) return absl::InvalidArgumentError("empty data directory");
  std::unique_ptr<SqliteCatalog> c(new SqliteCatalog());
  c->hooks_ = std::move(hooks);
  absl::StatusOr<std::string> abs_dir = AbsolutePath(data_dir);
  if (!abs_dir.ok()) return abs_dir.status();
  c->data_dir_ = *abs_dir;
  if (absl::Status s = MakeDir(c->data_dir_); !s.ok()) return s;
  if (absl::Status s = MakeDir(c->data_dir_ + "/blobs"); !s.ok()) return s;
  const std::string lock_path = c->data_dir_ + "/catalog.lock";
  c->lock_fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (c->lock_fd_ < 0) return ErrnoError(absl::StrCat("cannot open ", lock_path));
  if (::flock(c->lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EWOULDBLOCK) {
      return absl::FailedPreconditionError(
          absl::StrCat("data directory ", c->data_dir_, " is in use by another Catalog"));
    }
    return ErrnoError(absl::StrCat("cannot lock ", lock_path));
  }
  const std::string db_path = c->data_dir_ + "/catalog.sqlite";
  auto db = OpenSqlite(db_path);
  if (!db.ok()) return db.status();
  c->db_ = *db;
  if (absl::Status s = Exec(c->db_, kSchema); !s.ok()) return s;
  if (absl::Status s = c->Refresh(); !s.ok()) return s;
  if (absl::Status s = c->Recover(); !s.ok()) return s;
  return c;
}

SqliteCatalog::~SqliteCatalog() {
  if (db_ != nullptr) sqlite3_close(db_);
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

std::shared_ptr<const CatalogSnapshot> SqliteCatalog::snapshot() const {
  std::lock_guard<std::mutex> lock(snapshot_mu_);
  return snapshot_;
}

std::string SqliteCatalog::BlobPath(const std::string& id) const {
  return absl::StrCat(data_dir_, "/blobs/", id, kBlobSuffix);
}

absl::Status SqliteCatalog::Refresh() {
  Stmt q(db_, kSelectAll);
  if (absl::Status s = q.status(); !s.ok()) return s;
  std::vector<ForecastEntry> entries;
  int rc;
  while ((rc = q.Step()) == SQLITE_ROW) {
    ForecastEntry e;
    e.id = q.Text(0);
    e.source = q.Text(1);
    e.product = q.Text(2);
    e.issue_unix_s = q.Double(3);
    e.valid_start_unix_s = q.Double(4);
    e.valid_end_unix_s = q.Double(5);
    e.lon_min_deg = q.Double(6);
    e.lon_max_deg = q.Double(7);
    e.lat_min_deg = q.Double(8);
    e.lat_max_deg = q.Double(9);
    e.nlon = static_cast<int>(q.Int(10));
    e.nlat = static_cast<int>(q.Int(11));
    e.num_times = static_cast<int>(q.Int(12));
    e.content_hash = q.Text(13);
    e.blob_path = absl::StrCat(data_dir_, "/blobs/", q.Text(14));
    e.blob_bytes = q.Int(15);
    e.pinned = q.Int(16) != 0;
    e.ingested_unix_s = q.Double(17);
    const std::string files = q.Text(18);
    if (!files.empty()) e.files = absl::StrSplit(files, '\n');
    entries.push_back(std::move(e));
  }
  if (rc != SQLITE_DONE) return q.Error();
  auto snap = std::make_shared<const CatalogSnapshot>(std::move(entries));
  std::lock_guard<std::mutex> lock(snapshot_mu_);
  snapshot_ = std::move(snap);
  return absl::OkStatus();
}

absl::Status SqliteCatalog::Recover() {
  const std::string dir = data_dir_ + "/blobs";
  const auto snap = snapshot();
  std::set<std::string> live;
  for (const ForecastEntry& e : snap->entries()) live.insert(fs::path(e.blob_path).filename());
  absl::StatusOr<std::vector<std::string>> names = ListDirectory(dir);
  if (!names.ok()) return names.status();
  bool removed = false;
  for (const std::string& name : *names) {
    const bool stray_tmp = absl::EndsWith(name, kTempSuffix);
    const bool orphan = absl::EndsWith(name, kBlobSuffix) && !live.contains(name);
    if (stray_tmp || orphan) {
      const std::string path = absl::StrCat(dir, "/", name);
      if (::unlink(path.c_str()) != 0) return ErrnoError(absl::StrCat("cannot remove ", path));
      removed = true;
    }
  }
  return removed ? FsyncPath(dir, true) : absl::OkStatus();
}

absl::StatusOr<IngestResult> SqliteCatalog::Ingest(const Forecast& forecast,
                                                   const std::string& content_hash) {
  const auto step = [&](IngestStep s) {
    if (hooks_.on_step) hooks_.on_step(s);
  };
  std::lock_guard<std::mutex> lock(write_mu_);
  {
    Stmt q(db_, "SELECT id FROM forecasts WHERE content_hash = ?");
    if (absl::Status s = q.status(); !s.ok()) return s;
    q.Bind(1, content_hash);
    const int rc = q.Step();
    if (rc == SQLITE_ROW) return IngestResult{q.Text(0), true};
    if (rc != SQLITE_DONE) return q.Error();
  }
  absl::StatusOr<std::string> id =
      MakeForecastId(forecast.source, forecast.issue_unix_s, content_hash);
  if (!id.ok()) return id.status();
  if (snapshot()->Get(*id) != nullptr) {
    return absl::AlreadyExistsError(
        absl::StrCat("forecast id ", *id, " exists with a different content hash"));
  }
  const FlowField& flow = forecast.flow;
  if (flow.num_times() == 0) return absl::InvalidArgumentError("forecast has no time steps");

  const std::string final_path = BlobPath(*id);
  const std::string tmp_path = final_path + kTempSuffix;
  const auto fail = [&](absl::Status s) {
    ::unlink(tmp_path.c_str());
    return s;
  };
  if (absl::Status s = WriteForecastBlob(tmp_path, forecast, hooks_.write_fault); !s.ok()) {
    return fail(s);
  }
  step(IngestStep::kTempWritten);
  if (absl::Status s = FsyncPath(tmp_path, false); !s.ok()) return fail(s);
  step(IngestStep::kTempSynced);
  struct stat st;
  if (::stat(tmp_path.c_str(), &st) != 0) return fail(ErrnoError("cannot stat blob"));
  if (::rename(tmp_path.c_str(), final_path.c_str()) != 0) {
    return fail(ErrnoError("cannot rename blob"));
  }
  step(IngestStep::kRenamed);
  const auto fail_final = [&](absl::Status s) {
    ::unlink(final_path.c_str());
    return s;
  };
  if (absl::Status s = FsyncPath(data_dir_ + "/blobs", true); !s.ok()) return fail_final(s);
  step(IngestStep::kDirSynced);

  if (absl::Status s = Exec(db_, "BEGIN IMMEDIATE;"); !s.ok()) return fail_final(s);
  const auto rollback = [&](absl::Status s) {
    (void)Exec(db_, "ROLLBACK;");
    return fail_final(s);
  };
  {
    Stmt ins(db_,
             "INSERT INTO forecasts (id, source, product, issue_unix_s, valid_start_unix_s, "
             "valid_end_unix_s, lon_min_deg, lon_max_deg, lat_min_deg, lat_max_deg, nlon, nlat, "
             "num_times, content_hash, blob_name, blob_bytes, pinned, ingested_unix_s, files) "
             "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 0, ?, ?)");
    if (absl::Status s = ins.status(); !s.ok()) return rollback(s);
    const LonLatGrid& g = flow.grid();
    ins.Bind(1, *id);
    ins.Bind(2, forecast.source);
    ins.Bind(3, forecast.product);
    ins.Bind(4, forecast.issue_unix_s);
    ins.Bind(5, forecast.valid_start_unix_s());
    ins.Bind(6, forecast.valid_end_unix_s());
    ins.Bind(7, g.lon0_deg);
    ins.Bind(8, g.lon_max_deg());
    ins.Bind(9, g.lat0_deg);
    ins.Bind(10, g.lat_max_deg());
    ins.Bind(11, int64_t{g.nlon});
    ins.Bind(12, int64_t{g.nlat});
    ins.Bind(13, int64_t{flow.num_times()});
    ins.Bind(14, content_hash);
    ins.Bind(15, fs::path(final_path).filename().string());
    ins.Bind(16, static_cast<int64_t>(st.st_size));
    ins.Bind(17, NowUnixS());
    ins.Bind(18, absl::StrJoin(forecast.files, "\n"));
    if (ins.Step() != SQLITE_DONE) return rollback(ins.Error());
  }
  step(IngestStep::kBeforeCommit);
  if (absl::Status s = Exec(db_, "COMMIT;"); !s.ok()) return rollback(s);
  step(IngestStep::kCommitted);
  if (absl::Status s = Refresh(); !s.ok()) return s;
  return IngestResult{*id, false};
}

absl::StatusOr<std::shared_ptr<const MappedBlob>> SqliteCatalog::OpenBlob(
    const std::string& id) const {
  const auto snap = snapshot();
  const ForecastEntry* e = snap->Get(id);
  if (e == nullptr) return absl::NotFoundError(absl::StrCat("no forecast ", id));
  return MappedBlob::Open(e->blob_path);
}

absl::StatusOr<Forecast> SqliteCatalog::LoadForecast(const std::string& id) const {
  absl::StatusOr<std::shared_ptr<const MappedBlob>> blob = OpenBlob(id);
  if (!blob.ok()) return blob.status();
  return ForecastFromBlob(**blob);
}

absl::Status SqliteCatalog::DeleteLocked(const std::string& id) {
  const auto snap = snapshot();
  const ForecastEntry* e = snap->Get(id);
  if (e == nullptr) return absl::NotFoundError(absl::StrCat("no forecast ", id));
  if (e->pinned) return absl::FailedPreconditionError(absl::StrCat("forecast ", id, " is pinned"));
  {
    Stmt del(db_, "DELETE FROM forecasts WHERE id = ? AND pinned = 0");
    if (absl::Status s = del.status(); !s.ok()) return s;
    del.Bind(1, id);
    if (del.Step() != SQLITE_DONE) return del.Error();
  }
  // A crash here leaves an unreferenced blob, which the next Open removes.
  if (::unlink(e->blob_path.c_str()) != 0 && errno != ENOENT) {
    return ErrnoError(absl::StrCat("cannot remove ", e->blob_path));
  }
  return absl::OkStatus();
}

absl::Status SqliteCatalog::Delete(const std::string& id) {
  std::lock_guard<std::mutex> lock(write_mu_);
  absl::Status s = DeleteLocked(id);
  if (!s.ok()) return s;
  return Refresh();
}

absl::Status SqliteCatalog::SetPinned(const std::string& id, bool pinned) {
  std::lock_guard<std::mutex> lock(write_mu_);
  Stmt q(db_, "UPDATE forecasts SET pinned = ? WHERE id = ?");
  if (absl::Status s = q.status(); !s.ok()) return s;
  q.Bind(1, int64_t{pinned ? 1 : 0});
  q.Bind(2, id);
  if (q.Step() != SQLITE_DONE) return q.Error();
  if (sqlite3_changes(db_) == 0) return absl::NotFoundError(absl::StrCat("no forecast ", id));
  return Refresh();
}

absl::Status SqliteCatalog::Pin(const std::string& id) { return SetPinned(id, true); }
absl::Status SqliteCatalog::Unpin(const std::string& id) { return SetPinned(id, false); }

absl::StatusOr<std::vector<std::string>> SqliteCatalog::DoApplyRetention(
    const RetentionPolicy& policy, const std::set<std::string>& keep) {
  std::lock_guard<std::mutex> lock(write_mu_);
  const auto snap = snapshot();
  std::vector<std::string> doomed;
  std::set<std::string> doomed_set;
  if (policy.max_cycles_per_source > 0) {
    std::unordered_map<std::string, int> seen;  // entries are newest first
    for (const ForecastEntry& e : snap->entries()) {
      if (++seen[e.source] > policy.max_cycles_per_source && !e.pinned && !keep.contains(e.id)) {
        doomed.push_back(e.id);
        doomed_set.insert(e.id);
      }
    }
  }
  if (policy.max_total_bytes > 0) {
    int64_t bytes = 0;
    for (const ForecastEntry& e : snap->entries()) {
      if (!doomed_set.contains(e.id)) bytes += e.blob_bytes;
    }
    const auto& all = snap->entries();
    for (auto it = all.rbegin(); it != all.rend() && bytes > policy.max_total_bytes; ++it) {
      if (it->pinned || keep.contains(it->id) || doomed_set.contains(it->id)) continue;
      doomed.push_back(it->id);
      doomed_set.insert(it->id);
      bytes -= it->blob_bytes;
    }
  }
  std::vector<std::string> deleted;
  absl::Status status;
  for (const std::string& id : doomed) {
    status = DeleteLocked(id);
    if (!status.ok()) break;
    deleted.push_back(id);
  }
  if (absl::Status s = Refresh(); !s.ok()) return s;
  if (!status.ok()) return status;
  return deleted;
}

}  // namespace hh::storage
