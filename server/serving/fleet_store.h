// FleetStore: the server's missions (with their operator), vessels, SBD handles, schedule
// sequence numbers and forbidden zones, persisted through the Registry.
//
// Contract:
// - Open() loads missions and vessels from the registry (DataLoss on a stored mission whose name
//   does not parse); new vessels get SBD handles above every stored one.
// - Fixes: each vessel keeps its newest kMaxKeptFixes fixes (Vessel.recent_fixes, newest first,
//   distinct times); last_position/last_position_time/last_sog_mps are always recent_fixes[0]
//   (cleared when none is left). A fix arriving late is inserted in time order; one with the
//   time of a kept fix, or older than every kept fix when the list is full, is dropped. The
//   store does not judge times (the API refuses future and unset ones).
// - Zones: CreateZone sets version 1 and both times; UpdateZone replaces display_name and
//   geometry, +1 on the version (ABORTED when expected_version is non-zero and not the stored
//   one); names and tenancy are the API's to check.
// - Writers (Create/Delete/Register/ReportFix/RetractFix/DeleteVessel/SetLatestOperation and the
//   zone writers) take
//   the store's lock, write
//   the registry first (when the change is durable) and then publish a new immutable view; the
//   lock is held across the registry write, so writes are serialized and a failed registry write
//   changes nothing in memory. Schedule sequence numbers and latest_operation live in memory
//   only (as they always did).
// - view() never takes the lock: it loads the newest published FleetSnapshot atomically. Its
//   missions are as stored (value_state unset; latest_operation as last set); composing them
//   with value state is the Backend's publish (snapshot.h). A published view shares the maps
//   a change did not touch with the view before it (a fix replaces one vessel and shares the
//   missions), so a publish costs pointer copies.
// - on_change (optional) is called after every published change, outside the lock, on the
//   writer's thread. Thread-safe.
#ifndef HITCHHIKE_SERVER_SERVING_FLEET_STORE_H_
#define HITCHHIKE_SERVER_SERVING_FLEET_STORE_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "hitchhike/v1/mission.pb.h"
#include "hitchhike/v1/vessel.pb.h"
#include "server/serving/registry.h"
#include "server/serving/snapshot.h"

namespace hh::serving {

// What ReportFix did with a fix.
enum class FixOutcome {
  kStored,             // kept (it is the new last position when it is the newest)
  kDropped,            // same time as a kept fix, or older than all of a full list
  kDuplicateSequence,  // (vessel, sequence) was seen before: nothing done
};

inline constexpr int kMaxKeptFixes = 16;

struct FleetStoreOptions {
  // Called after every published change, outside the store's lock.
  std::function<void()> on_change = nullptr;
  // Test hook: called by every writer while it holds the store's lock, before the registry
  // write and before the new view is published.
  std::function<void()> while_writing = nullptr;
};

class FleetStore {
 public:
  // `registry` must outlive the store.
  static absl::StatusOr<std::unique_ptr<FleetStore>> Open(FleetRecords* registry,
                                                          FleetStoreOptions options = {});

  // The newest published view; lock-free.
  std::shared_ptr<const FleetSnapshot> view() const {
    return view_.load(std::memory_order_acquire);
  }

  // AlreadyExists when a mission of that name exists; value_state is cleared before storing.
  absl::StatusOr<hitchhike::v1::Mission> CreateMission(const std::string& operator_id,
                                                       hitchhike::v1::Mission mission);
  // NotFound when unknown (the registry row is deleted first either way).
  absl::Status DeleteMission(const std::string& name);
  // Sets a mission's latest_operation (in memory); false when the mission is unknown or already
  // had that operation (nothing published then).
  bool SetLatestOperation(const std::string& mission, const std::string& operation);

  // AlreadyExists when a vessel of that name exists. Assigns the SBD handle, create_time
  // (`now_unix_s`) and last_sog_mps = -1.
  absl::StatusOr<hitchhike::v1::Vessel> RegisterVessel(const std::string& operator_id,
                                                       hitchhike::v1::Vessel vessel,
                                                       double now_unix_s);
  // Stores a fix (see the contract). With a sequence, (vessel, sequence) is recorded first and
  // kDuplicateSequence returned when it was seen. NotFound for an unknown vessel.
  absl::StatusOr<FixOutcome> ReportFix(const std::string& vessel, double lon_deg, double lat_deg,
                                       double t_unix_s, double sog_mps,
                                       std::optional<uint32_t> sequence);
  // Removes the kept fix whose time is exactly `time` (NotFound when the vessel is unknown or
  // keeps no such fix); returns the vessel as stored after the change.
  absl::StatusOr<hitchhike::v1::Vessel> RetractFix(const std::string& vessel,
                                                   const google::protobuf::Timestamp& time);
  // Removes a vessel, its SBD handle and its seen sequences (NotFound when unknown). Its handle is
  // not given to another vessel while this store runs (after a restart, new handles start above
  // the stored ones).
  absl::Status DeleteVessel(const std::string& name);
  // Next schedule sequence number of a vessel (1, 2, ...).
  uint32_t NextScheduleSequence(const std::string& vessel);

  // AlreadyExists when a zone of that name exists.
  absl::StatusOr<hitchhike::v1::Zone> CreateZone(const std::string& operator_id,
                                                 hitchhike::v1::Zone zone, double now_unix_s);
  // NotFound when unknown; see the contract for the version.
  absl::StatusOr<hitchhike::v1::Zone> UpdateZone(const hitchhike::v1::Zone& zone,
                                                 int64_t expected_version, double now_unix_s);
  absl::Status DeleteZone(const std::string& name);

 private:
  FleetStore(FleetRecords* registry, FleetStoreOptions options)
      : registry_(registry), options_(std::move(options)) {}
  void PublishLocked();  // requires mu_
  void Changed();        // after a publish, without mu_

  FleetRecords* registry_;
  FleetStoreOptions options_;
  std::atomic<std::shared_ptr<const FleetSnapshot>> view_{std::make_shared<const FleetSnapshot>()};

  std::mutex mu_;  // guards everything below (writers only)
  FleetSnapshot state_;
  std::map<std::string, uint32_t> schedule_seq_;
  uint32_t next_handle_ = 1;
};

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_FLEET_STORE_H_
