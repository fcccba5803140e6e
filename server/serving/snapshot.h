// The immutable serving state that queries read: published value functions by mission, the
// forecast catalog they came from, and the fleet (missions and vessels) as the API shows it.
//
// Contract:
// - A ServingSnapshot never changes after it is published. SnapshotHolder::Publish swaps in a
//   new one atomically; readers that loaded the old one keep it alive (shared_ptr) until they
//   finish, so a request in flight during a swap completes on the old version and every later
//   request sees the new one. A request that loads one snapshot reads values, catalog, missions
//   and vessels of the same moment, and takes no lock.
// - A MissionValue's ValueFunction typically points into a memory-mapped blob; `flow` is the
//   forecast it was solved on, with the mission's obstacles (shared by every mission on that
//   forecast with the same obstacles), used to predict tracks.
// - FleetSnapshot holds every mission composed as GetMission shows it (value state, version,
//   error and provenance of the same snapshot; only the provenance's age_s is filled at read
//   time), every vessel, every forbidden zone and the SBD handle map. It is never null in a
//   published snapshot. Its maps and `values` are shared with the snapshots before and after that
//   did not change them (immutable_maps.h): a vessel fix shares every mission and value.
#ifndef HITCHHIKE_SERVER_SERVING_SNAPSHOT_H_
#define HITCHHIKE_SERVER_SERVING_SNAPSHOT_H_

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hitchhike/v1/mission.pb.h"
#include "hitchhike/v1/vessel.pb.h"
#include "hitchhike/v1/zone.pb.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/hj/value_function.h"
#include "server/planning/risk/risk_map.h"
#include "server/serving/immutable_maps.h"
#include "server/sim/error_calibration.h"
#include "storage/catalog.h"

namespace hh::serving {

struct MissionValue {
  const std::string& name() const { return mission; }  // the key in a NamedMap
  std::string mission;
  int64_t version = 0;
  std::string forecast_id;
  double forecast_issue_unix_s = 0;
  double computed_unix_s = 0;
  ValueFunction vf;
  // The forecast with the mission's obstacles (obstacles.h) as it was solved on; shared by
  // every mission on that forecast with the same obstacles.
  std::shared_ptr<const FlowField> flow;
  // The inevitable set of vf's forecast, obstacles and horizon (planning/hj/avoid.h); null when
  // none was stored with this version.
  std::shared_ptr<const ValueFunction> avoid;
  // The regional stranding-risk map over vf's box (planning/risk/risk_map.h), computed after the
  // value was published; null until then, or when maps are off.
  std::shared_ptr<const RiskMap> risk_map;
};

// Copying one copies four pointers (immutable_maps.h); a change replaces only the map it changes.
struct FleetSnapshot {
  NamedMap<hitchhike::v1::Mission> missions;             // by name, composed
  SharedMap<std::string, std::string> mission_operator;  // mission name -> operator id
  NamedMap<hitchhike::v1::Vessel> vessels;               // by name
  SharedMap<uint32_t, std::string> vessel_by_handle;     // SBD handle -> vessel name
  NamedMap<hitchhike::v1::Zone> zones;                   // by name, as stored
};

struct ServingSnapshot {
  uint64_t epoch = 0;
  NamedMap<MissionValue> values;  // by mission name
  std::shared_ptr<const storage::CatalogSnapshot> catalog;
  // Issue time of the newest catalogued forecast (0 when none).
  double newest_issue_unix_s = 0;
  std::shared_ptr<const FleetSnapshot> fleet = std::make_shared<const FleetSnapshot>();
  // Forecast-error calibrations by source (sim/error_calibration.h), for the risk ensembles; a
  // source without one uses the flag's RMSE.
  std::shared_ptr<const std::map<std::string, sim::ErrorCalibration>> error_calibrations =
      std::make_shared<const std::map<std::string, sim::ErrorCalibration>>();

  // The calibration of `forecast_id`'s source, or nullptr.
  const sim::ErrorCalibration* CalibrationFor(const std::string& forecast_id) const;

  // `name` is the full resource name; `now_unix_s` fills the provenance's age_s.
  std::optional<hitchhike::v1::Mission> GetMission(const std::string& name,
                                                   double now_unix_s) const;
  std::vector<hitchhike::v1::Mission> ListMissions(const std::string& operator_id,
                                                   double now_unix_s) const;
  std::optional<hitchhike::v1::Vessel> GetVessel(const std::string& name) const;
  std::optional<hitchhike::v1::Vessel> VesselByHandle(uint32_t handle) const;
  std::vector<hitchhike::v1::Vessel> ListVessels(const std::string& operator_id) const;
};

// The newest catalogued forecast that covers the mission's target disk and start window
// (a steady one, with one time step, covers any window; nullptr when none).
const storage::ForecastEntry* CoveringForecast(const storage::CatalogSnapshot& cat,
                                               const hitchhike::v1::Mission& m);

// A stored mission as the API shows it: value state (READY with a value; FAILED when the newest
// solve failed and there is none; else PENDING), version, error and provenance (age_s left 0).
hitchhike::v1::Mission ComposeMission(hitchhike::v1::Mission stored, const MissionValue* value,
                                      const std::string* last_error, bool latest_solve_failed,
                                      const storage::CatalogSnapshot& cat);

class SnapshotHolder {
 public:
  SnapshotHolder() : current_(std::make_shared<const ServingSnapshot>()) {}
  std::shared_ptr<const ServingSnapshot> Load() const {
    return current_.load(std::memory_order_acquire);
  }
  void Publish(std::shared_ptr<const ServingSnapshot> s) {
    current_.store(std::move(s), std::memory_order_release);
  }

 private:
  std::atomic<std::shared_ptr<const ServingSnapshot>> current_;
};

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_SNAPSHOT_H_
