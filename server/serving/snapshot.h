// The immutable serving state that queries read: published value functions by mission, and
// the forecast catalog they came from.
//
// Contract:
// - A ServingSnapshot never changes after it is published. SnapshotHolder::Publish swaps in a
//   new one atomically; readers that loaded the old one keep it alive (shared_ptr) until they
//   finish, so a request in flight during a swap completes on the old version and every later
//   request sees the new one.
// - A MissionValue's ValueFunction typically points into a memory-mapped blob; `flow` is the
//   forecast it was solved on (shared by every mission on that forecast), used to predict tracks.
#ifndef HITCHHIKE_SERVER_SERVING_SNAPSHOT_H_
#define HITCHHIKE_SERVER_SERVING_SNAPSHOT_H_

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>

#include "server/planning/flow/flow_field.h"
#include "server/planning/hj/value_function.h"
#include "storage/catalog.h"

namespace hh::serving {

struct MissionValue {
  std::string mission;
  int64_t version = 0;
  std::string forecast_id;
  double forecast_issue_unix_s = 0;
  double computed_unix_s = 0;
  ValueFunction vf;
  std::shared_ptr<const FlowField> flow;
};

struct ServingSnapshot {
  uint64_t epoch = 0;
  std::unordered_map<std::string, std::shared_ptr<const MissionValue>> values;
  std::shared_ptr<const storage::CatalogSnapshot> catalog;
  // Issue time of the newest catalogued forecast (0 when none).
  double newest_issue_unix_s = 0;
};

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
