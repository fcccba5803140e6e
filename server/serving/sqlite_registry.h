// SqliteRegistry: the embedded default Registry (registry.h) in DATA/server.sqlite (SQLite,
// WAL). Every Put/Add is one committed transaction; one connection behind a mutex (calls are
// short).
#ifndef HITCHHIKE_SERVER_SERVING_SQLITE_REGISTRY_H_
#define HITCHHIKE_SERVER_SERVING_SQLITE_REGISTRY_H_

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/serving/registry.h"

struct sqlite3;

namespace hh::serving {

class SqliteRegistry final : public Registry {
 public:
  // Creates DATA/server.sqlite and its schema as needed.
  static absl::StatusOr<std::unique_ptr<SqliteRegistry>> Open(const std::string& data_dir);
  ~SqliteRegistry() override;
  SqliteRegistry(const SqliteRegistry&) = delete;
  SqliteRegistry& operator=(const SqliteRegistry&) = delete;

  absl::Status PutMission(const hitchhike::v1::Mission& m, const std::string& operator_id) override;
  absl::Status DeleteMission(const std::string& name) override;
  absl::StatusOr<std::vector<hitchhike::v1::Mission>> LoadMissions() override;

  absl::Status PutVessel(const hitchhike::v1::Vessel& v, const std::string& operator_id) override;
  absl::StatusOr<std::vector<hitchhike::v1::Vessel>> LoadVessels() override;
  absl::Status DeleteVessel(const std::string& name) override;
  absl::StatusOr<bool> MarkSequence(const std::string& vessel, uint32_t sequence) override;

  absl::Status PutZone(const hitchhike::v1::Zone& z, const std::string& operator_id) override;
  absl::Status DeleteZone(const std::string& name) override;
  absl::StatusOr<std::vector<hitchhike::v1::Zone>> LoadZones() override;

  absl::Status AddValue(const ValueRecord& r) override;
  absl::StatusOr<std::vector<ValueRecord>> LatestValues() override;
  absl::StatusOr<std::vector<ValueRecord>> OldValues(const std::string& mission, int keep) override;
  absl::Status DeleteValue(const std::string& mission, int64_t version) override;

  absl::Status PutJob(const JobRecord& j) override;
  absl::StatusOr<std::vector<JobRecord>> LoadJobs() override;

 private:
  explicit SqliteRegistry(sqlite3* db) : db_(db) {}
  absl::Status Exec(const std::string& sql);

  std::mutex mu_;
  sqlite3* db_;
};

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_SQLITE_REGISTRY_H_
