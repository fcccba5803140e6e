// Registry: the server's durable record of API resources, as three narrow interfaces, one per
// caller (FleetRecords for the fleet store, ValueRecords for the solve publisher, JobRecords for
// the backend's job history), and the store that implements all three. The embedded default is
// SqliteRegistry (DATA/server.sqlite, sqlite_registry.h); another implementation (e.g. a
// database shared by several nodes) plugs in behind the same interfaces.
//
// Contract (every implementation; tests/serving_registry_contract_test.cc checks it):
// - Holds missions, vessels and forbidden zones (by name, with their operator), seen (vessel,
// sequence) pairs of
//   SBD reports, published value-function versions (mission, version, forecast, blob path) and
//   solve jobs (SolveMetadata). Every Put/Add/Delete is durable once it returns OK: the row
//   survives a crash and is seen by the next Open of the same store.
// - Put* of an existing name (id; mission and version) replaces the row. LoadMissions,
//   LoadVessels and LoadZones return every row once, by name; LoadJobs every job once with its last
//   metadata, in the order of the last PutJob of each.
// - It is a plain store: it checks nothing about tenants or the meaning of rows (the service
//   does). Thread-safe.
#ifndef HITCHHIKE_SERVER_SERVING_REGISTRY_H_
#define HITCHHIKE_SERVER_SERVING_REGISTRY_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "hitchhike/v1/mission.pb.h"
#include "hitchhike/v1/operations.pb.h"
#include "hitchhike/v1/vessel.pb.h"
#include "hitchhike/v1/zone.pb.h"

namespace hh::serving {

struct ValueRecord {
  std::string mission;
  int64_t version = 0;
  std::string forecast_id;
  double forecast_issue_unix_s = 0;
  double computed_unix_s = 0;
  std::string path;
};

struct JobRecord {
  std::string id;  // "operations/..."
  hitchhike::v1::SolveMetadata meta;
};

// Missions, vessels, the SBD sequences seen per vessel and zones: what FleetStore keeps.
class FleetRecords {
 public:
  virtual ~FleetRecords() = default;
  virtual absl::Status PutMission(const hitchhike::v1::Mission& m,
                                  const std::string& operator_id) = 0;
  // OK when there is no such mission.
  virtual absl::Status DeleteMission(const std::string& name) = 0;
  virtual absl::StatusOr<std::vector<hitchhike::v1::Mission>> LoadMissions() = 0;

  virtual absl::Status PutVessel(const hitchhike::v1::Vessel& v,
                                 const std::string& operator_id) = 0;
  virtual absl::StatusOr<std::vector<hitchhike::v1::Vessel>> LoadVessels() = 0;
  // Deletes the vessel row and its seen sequences, in one transaction; OK when there is none.
  virtual absl::Status DeleteVessel(const std::string& name) = 0;
  // Records (vessel, sequence); false if it was recorded before.
  virtual absl::StatusOr<bool> MarkSequence(const std::string& vessel, uint32_t sequence) = 0;

  virtual absl::Status PutZone(const hitchhike::v1::Zone& z, const std::string& operator_id) = 0;
  // OK when there is no such zone.
  virtual absl::Status DeleteZone(const std::string& name) = 0;
  virtual absl::StatusOr<std::vector<hitchhike::v1::Zone>> LoadZones() = 0;
};

// Published value-function versions: what SolvePublisher records and prunes.
class ValueRecords {
 public:
  virtual ~ValueRecords() = default;
  virtual absl::Status AddValue(const ValueRecord& r) = 0;
  // The newest version of every mission, by mission.
  virtual absl::StatusOr<std::vector<ValueRecord>> LatestValues() = 0;
  // All versions of a mission except the newest `keep`, newest first (for retention).
  virtual absl::StatusOr<std::vector<ValueRecord>> OldValues(const std::string& mission,
                                                             int keep) = 0;
  virtual absl::Status DeleteValue(const std::string& mission, int64_t version) = 0;
};

// Solve jobs and their last metadata: what the Backend restores after a restart.
class JobRecords {
 public:
  virtual ~JobRecords() = default;
  virtual absl::Status PutJob(const JobRecord& j) = 0;
  virtual absl::StatusOr<std::vector<JobRecord>> LoadJobs() = 0;
};

// The three, in one store (one database, one Open): what a deployment opens and hands out, each
// part to the component that uses it.
class Registry : public FleetRecords, public ValueRecords, public JobRecords {
 public:
  // The embedded default for `data_dir`: SqliteRegistry::Open.
  static absl::StatusOr<std::unique_ptr<Registry>> Open(const std::string& data_dir);
};

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_REGISTRY_H_
