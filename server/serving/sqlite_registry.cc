#include "server/serving/sqlite_registry.h"

#include <sqlite3.h>

#include <functional>

#include "absl/strings/str_cat.h"
#include "storage/sqlite_util.h"

namespace hh::serving {
namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS missions(name TEXT PRIMARY KEY, operator TEXT NOT NULL,
                                    proto BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS vessels(name TEXT PRIMARY KEY, operator TEXT NOT NULL,
                                   proto BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS vessel_sequences(vessel TEXT NOT NULL, sequence INTEGER NOT NULL,
                                            PRIMARY KEY(vessel, sequence));
CREATE TABLE IF NOT EXISTS value_versions(mission TEXT NOT NULL, version INTEGER NOT NULL,
                                          forecast_id TEXT NOT NULL, issue REAL NOT NULL,
                                          computed REAL NOT NULL, path TEXT NOT NULL,
                                          PRIMARY KEY(mission, version));
CREATE TABLE IF NOT EXISTS jobs(id TEXT PRIMARY KEY, proto BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS zones(name TEXT PRIMARY KEY, operator TEXT NOT NULL,
                                 proto BLOB NOT NULL);
)sql";

using Stmt = storage::SqliteStmt;

}  // namespace

absl::StatusOr<std::unique_ptr<SqliteRegistry>> SqliteRegistry::Open(const std::string& data_dir) {
  auto db = storage::OpenSqlite(data_dir + "/server.sqlite");
  if (!db.ok()) return db.status();
  std::unique_ptr<SqliteRegistry> r(new SqliteRegistry(*db));
  if (absl::Status s = r->Exec(kSchema); !s.ok()) return s;
  return r;
}

SqliteRegistry::~SqliteRegistry() { sqlite3_close(db_); }

absl::Status SqliteRegistry::Exec(const std::string& sql) {
  return storage::SqliteExec(db_, sql.c_str());
}

namespace {

absl::Status PutNamed(sqlite3* db, const char* sql, const std::string& name, const std::string& op,
                      const std::string& bytes) {
  Stmt st(db, sql);
  if (!st.status().ok()) return st.status();
  st.Bind(1, name);
  st.Bind(2, op);
  st.BindBlob(3, bytes);
  if (st.Step() != SQLITE_DONE) return st.Error();
  return absl::OkStatus();
}

template <typename Msg>
absl::StatusOr<std::vector<Msg>> LoadProtos(sqlite3* db, const char* sql) {
  Stmt st(db, sql);
  if (!st.status().ok()) return st.status();
  std::vector<Msg> out;
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    Msg m;
    if (!m.ParseFromString(st.Blob(0))) {
      return absl::DataLossError("registry: a stored row does not parse");
    }
    out.push_back(std::move(m));
  }
  if (rc != SQLITE_DONE) return st.Error();
  return out;
}

}  // namespace

absl::Status SqliteRegistry::PutMission(const hitchhike::v1::Mission& m, const std::string& op) {
  std::lock_guard<std::mutex> l(mu_);
  return PutNamed(db_, "INSERT OR REPLACE INTO missions(name, operator, proto) VALUES(?,?,?)",
                  m.name(), op, m.SerializeAsString());
}

absl::Status SqliteRegistry::DeleteMission(const std::string& name) {
  std::lock_guard<std::mutex> l(mu_);
  Stmt st(db_, "DELETE FROM missions WHERE name = ?");
  if (!st.status().ok()) return st.status();
  st.Bind(1, name);
  if (st.Step() != SQLITE_DONE) return st.Error();
  return absl::OkStatus();
}

absl::StatusOr<std::vector<hitchhike::v1::Mission>> SqliteRegistry::LoadMissions() {
  std::lock_guard<std::mutex> l(mu_);
  return LoadProtos<hitchhike::v1::Mission>(db_, "SELECT proto FROM missions ORDER BY name");
}

absl::Status SqliteRegistry::PutVessel(const hitchhike::v1::Vessel& v, const std::string& op) {
  std::lock_guard<std::mutex> l(mu_);
  return PutNamed(db_, "INSERT OR REPLACE INTO vessels(name, operator, proto) VALUES(?,?,?)",
                  v.name(), op, v.SerializeAsString());
}

absl::StatusOr<std::vector<hitchhike::v1::Vessel>> SqliteRegistry::LoadVessels() {
  std::lock_guard<std::mutex> l(mu_);
  return LoadProtos<hitchhike::v1::Vessel>(db_, "SELECT proto FROM vessels ORDER BY name");
}

absl::Status SqliteRegistry::DeleteVessel(const std::string& name) {
  std::lock_guard<std::mutex> l(mu_);
  if (absl::Status s = Exec("BEGIN IMMEDIATE"); !s.ok()) return s;
  for (const char* sql :
       {"DELETE FROM vessels WHERE name = ?", "DELETE FROM vessel_sequences WHERE vessel = ?"}) {
    Stmt st(db_, sql);
    absl::Status err = st.status();
    if (err.ok()) {
      st.Bind(1, name);
      if (st.Step() != SQLITE_DONE) err = st.Error();
    }
    if (!err.ok()) {
      (void)Exec("ROLLBACK");
      return err;
    }
  }
  return Exec("COMMIT");
}

absl::StatusOr<bool> SqliteRegistry::MarkSequence(const std::string& vessel, uint32_t sequence) {
  std::lock_guard<std::mutex> l(mu_);
  Stmt st(db_, "INSERT OR IGNORE INTO vessel_sequences(vessel, sequence) VALUES(?,?)");
  if (!st.status().ok()) return st.status();
  st.Bind(1, vessel);
  st.Bind(2, static_cast<int64_t>(sequence));
  if (st.Step() != SQLITE_DONE) return st.Error();
  return sqlite3_changes(db_) > 0;
}

absl::Status SqliteRegistry::PutZone(const hitchhike::v1::Zone& z, const std::string& op) {
  std::lock_guard<std::mutex> l(mu_);
  return PutNamed(db_, "INSERT OR REPLACE INTO zones(name, operator, proto) VALUES(?,?,?)",
                  z.name(), op, z.SerializeAsString());
}

absl::Status SqliteRegistry::DeleteZone(const std::string& name) {
  std::lock_guard<std::mutex> l(mu_);
  Stmt st(db_, "DELETE FROM zones WHERE name = ?");
  if (!st.status().ok()) return st.status();
  st.Bind(1, name);
  if (st.Step() != SQLITE_DONE) return st.Error();
  return absl::OkStatus();
}

absl::StatusOr<std::vector<hitchhike::v1::Zone>> SqliteRegistry::LoadZones() {
  std::lock_guard<std::mutex> l(mu_);
  return LoadProtos<hitchhike::v1::Zone>(db_, "SELECT proto FROM zones ORDER BY name");
}

absl::Status SqliteRegistry::AddValue(const ValueRecord& r) {
  std::lock_guard<std::mutex> l(mu_);
  Stmt st(db_,
          "INSERT OR REPLACE INTO value_versions(mission, version, forecast_id, issue, computed, "
          "path) VALUES(?,?,?,?,?,?)");
  if (!st.status().ok()) return st.status();
  st.Bind(1, r.mission);
  st.Bind(2, r.version);
  st.Bind(3, r.forecast_id);
  st.Bind(4, r.forecast_issue_unix_s);
  st.Bind(5, r.computed_unix_s);
  st.Bind(6, r.path);
  if (st.Step() != SQLITE_DONE) return st.Error();
  return absl::OkStatus();
}

namespace {

absl::StatusOr<std::vector<ValueRecord>> ReadValues(Stmt& st) {
  std::vector<ValueRecord> out;
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    ValueRecord r;
    r.mission = st.Text(0);
    r.version = st.Int(1);
    r.forecast_id = st.Text(2);
    r.forecast_issue_unix_s = st.Double(3);
    r.computed_unix_s = st.Double(4);
    r.path = st.Text(5);
    out.push_back(std::move(r));
  }
  if (rc != SQLITE_DONE) return st.Error();
  return out;
}

}  // namespace

absl::StatusOr<std::vector<ValueRecord>> SqliteRegistry::LatestValues() {
  std::lock_guard<std::mutex> l(mu_);
  Stmt st(db_,
          "SELECT v.mission, v.version, v.forecast_id, v.issue, v.computed, v.path FROM "
          "value_versions v JOIN (SELECT mission, MAX(version) AS mv FROM value_versions GROUP "
          "BY mission) m ON v.mission = m.mission AND v.version = m.mv ORDER BY v.mission");
  if (!st.status().ok()) return st.status();
  return ReadValues(st);
}

absl::StatusOr<std::vector<ValueRecord>> SqliteRegistry::OldValues(const std::string& mission,
                                                                   int keep) {
  std::lock_guard<std::mutex> l(mu_);
  Stmt st(db_,
          "SELECT mission, version, forecast_id, issue, computed, path FROM value_versions "
          "WHERE mission = ? ORDER BY version DESC LIMIT -1 OFFSET ?");
  if (!st.status().ok()) return st.status();
  st.Bind(1, mission);
  st.Bind(2, static_cast<int64_t>(keep));
  return ReadValues(st);
}

absl::Status SqliteRegistry::DeleteValue(const std::string& mission, int64_t version) {
  std::lock_guard<std::mutex> l(mu_);
  Stmt st(db_, "DELETE FROM value_versions WHERE mission = ? AND version = ?");
  if (!st.status().ok()) return st.status();
  st.Bind(1, mission);
  st.Bind(2, version);
  if (st.Step() != SQLITE_DONE) return st.Error();
  return absl::OkStatus();
}

absl::Status SqliteRegistry::PutJob(const JobRecord& j) {
  std::lock_guard<std::mutex> l(mu_);
  Stmt st(db_, "INSERT OR REPLACE INTO jobs(id, proto) VALUES(?,?)");
  if (!st.status().ok()) return st.status();
  st.Bind(1, j.id);
  st.BindBlob(2, j.meta.SerializeAsString());
  if (st.Step() != SQLITE_DONE) return st.Error();
  return absl::OkStatus();
}

absl::StatusOr<std::vector<JobRecord>> SqliteRegistry::LoadJobs() {
  std::lock_guard<std::mutex> l(mu_);
  Stmt st(db_, "SELECT id, proto FROM jobs ORDER BY rowid");
  if (!st.status().ok()) return st.status();
  std::vector<JobRecord> out;
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    JobRecord j;
    j.id = st.Text(0);
    if (!j.meta.ParseFromString(st.Blob(1))) return absl::DataLossError("registry: bad job row");
    out.push_back(std::move(j));
  }
  if (rc != SQLITE_DONE) return st.Error();
  return out;
}

}  // namespace hh::serving
