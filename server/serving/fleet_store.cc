#include "server/serving/fleet_store.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "server/serving/names.h"

namespace hh::serving {

using hitchhike::v1::Mission;
using hitchhike::v1::PositionFix;
using hitchhike::v1::Vessel;

namespace {

bool SameTime(const google::protobuf::Timestamp& a, const google::protobuf::Timestamp& b) {
  return a.seconds() == b.seconds() && a.nanos() == b.nanos();
}

bool Before(const google::protobuf::Timestamp& a, const google::protobuf::Timestamp& b) {
  return a.seconds() < b.seconds() || (a.seconds() == b.seconds() && a.nanos() < b.nanos());
}

// last_* from recent_fixes[0], or cleared.
void SyncLast(Vessel& v) {
  if (v.recent_fixes().empty()) {
    v.clear_last_position();
    v.clear_last_position_time();
    v.set_last_sog_mps(-1);
    return;
  }
  const PositionFix& f = v.recent_fixes(0);
  *v.mutable_last_position() = f.position();
  *v.mutable_last_position_time() = f.time();
  v.set_last_sog_mps(f.sog_mps());
}

}  // namespace

absl::StatusOr<std::unique_ptr<FleetStore>> FleetStore::Open(FleetRecords* registry,
                                                             FleetStoreOptions options) {
  auto missions = registry->LoadMissions();
  if (!missions.ok()) return missions.status();
  auto vessels = registry->LoadVessels();
  if (!vessels.ok()) return vessels.status();
  auto zones = registry->LoadZones();
  if (!zones.ok()) return zones.status();
  std::unique_ptr<FleetStore> f(new FleetStore(registry, std::move(options)));
  std::lock_guard<std::mutex> l(f->mu_);
  for (Mission& m : *missions) {
    auto parsed = ParseChildName("name", m.name(), "missions");
    if (!parsed.ok()) return absl::DataLossError("registry holds a bad mission name " + m.name());
    f->state_.mission_operator.Set(m.name(), parsed->operator_id);
    f->state_.missions = f->state_.missions.With(std::make_shared<const Mission>(std::move(m)));
  }
  for (Vessel& v : *vessels) {
    if (v.recent_fixes().empty() && v.has_last_position()) {  // stored before fixes were kept
      PositionFix* fix = v.add_recent_fixes();
      *fix->mutable_position() = v.last_position();
      *fix->mutable_time() = v.last_position_time();
      fix->set_sog_mps(v.last_sog_mps());
    }
    f->next_handle_ = std::max(f->next_handle_, v.sbd_handle() + 1);
    f->state_.vessel_by_handle.Set(v.sbd_handle(), v.name());
    f->state_.vessels = f->state_.vessels.With(std::make_shared<const Vessel>(std::move(v)));
  }
  for (hitchhike::v1::Zone& z : *zones) {
    f->state_.zones =
        f->state_.zones.With(std::make_shared<const hitchhike::v1::Zone>(std::move(z)));
  }
  f->PublishLocked();
  return f;
}

void FleetStore::PublishLocked() {
  view_.store(std::make_shared<const FleetSnapshot>(state_), std::memory_order_release);
}

void FleetStore::Changed() {
  if (options_.on_change) options_.on_change();
}

absl::StatusOr<Mission> FleetStore::CreateMission(const std::string& operator_id, Mission m) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (options_.while_writing) options_.while_writing();
    if (state_.missions.count(m.name())) {
      return absl::AlreadyExistsError("mission " + m.name() + " already exists");
    }
    m.clear_value_state();
    if (absl::Status s = registry_->PutMission(m, operator_id); !s.ok()) return s;
    state_.missions = state_.missions.With(std::make_shared<const Mission>(m));
    state_.mission_operator.Set(m.name(), operator_id);
    PublishLocked();
  }
  Changed();
  return m;
}

absl::Status FleetStore::DeleteMission(const std::string& name) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (options_.while_writing) options_.while_writing();
    if (absl::Status s = registry_->DeleteMission(name); !s.ok()) return s;
    if (!state_.missions.count(name)) return absl::NotFoundError("mission " + name + " not found");
    state_.missions = state_.missions.Without(name);
    state_.mission_operator.Erase(name);
    PublishLocked();
  }
  Changed();
  return absl::OkStatus();
}

bool FleetStore::SetLatestOperation(const std::string& mission, const std::string& operation) {
  {
    std::lock_guard<std::mutex> l(mu_);
    const std::shared_ptr<const Mission> stored = state_.missions.Get(mission);
    if (!stored || stored->latest_operation() == operation) return false;
    if (options_.while_writing) options_.while_writing();
    auto m = std::make_shared<Mission>(*stored);
    m->set_latest_operation(operation);
    state_.missions = state_.missions.With(std::move(m));
    PublishLocked();
  }
  Changed();
  return true;
}

absl::StatusOr<Vessel> FleetStore::RegisterVessel(const std::string& operator_id, Vessel v,
                                                  double now_unix_s) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (options_.while_writing) options_.while_writing();
    if (state_.vessels.count(v.name())) {
      return absl::AlreadyExistsError("vessel " + v.name() + " already exists");
    }
    v.set_sbd_handle(next_handle_++);
    *v.mutable_create_time() = FromUnixSeconds(now_unix_s);
    v.set_last_sog_mps(-1);
    if (absl::Status s = registry_->PutVessel(v, operator_id); !s.ok()) return s;
    state_.vessels = state_.vessels.With(std::make_shared<const Vessel>(v));
    state_.vessel_by_handle.Set(v.sbd_handle(), v.name());
    PublishLocked();
  }
  Changed();
  return v;
}

absl::StatusOr<FixOutcome> FleetStore::ReportFix(const std::string& vessel, double lon, double lat,
                                                 double t, double sog_mps,
                                                 std::optional<uint32_t> sequence) {
  if (sequence) {
    auto fresh = registry_->MarkSequence(vessel, *sequence);
    if (!fresh.ok()) return fresh.status();
    if (!*fresh) return FixOutcome::kDuplicateSequence;
  }
  {
    std::lock_guard<std::mutex> l(mu_);
    if (options_.while_writing) options_.while_writing();
    const std::shared_ptr<const Vessel> stored = state_.vessels.Get(vessel);
    if (!stored) return absl::NotFoundError("vessel " + vessel + " not found");
    PositionFix fix;
    fix.mutable_position()->set_lon_deg(lon);
    fix.mutable_position()->set_lat_deg(lat);
    *fix.mutable_time() = FromUnixSeconds(t);
    fix.set_sog_mps(sog_mps);
    // recent_fixes is newest first: insert before the first older one.
    int at = 0;
    for (; at < stored->recent_fixes_size(); ++at) {
      const auto& kept = stored->recent_fixes(at).time();
      if (SameTime(kept, fix.time())) return FixOutcome::kDropped;
      if (Before(kept, fix.time())) break;
    }
    if (at >= kMaxKeptFixes) return FixOutcome::kDropped;
    auto v = std::make_shared<Vessel>(*stored);
    auto* fixes = v->mutable_recent_fixes();
    *fixes->Add() = std::move(fix);
    for (int i = fixes->size() - 1; i > at; --i) fixes->SwapElements(i, i - 1);
    while (fixes->size() > kMaxKeptFixes) fixes->RemoveLast();
    SyncLast(*v);
    const std::string op = ParseChildName("name", vessel, "vessels")->operator_id;
    if (absl::Status s = registry_->PutVessel(*v, op); !s.ok()) return s;
    // Only the vessel map changes: the new view shares every mission and every other vessel.
    state_.vessels = state_.vessels.With(std::move(v));
    PublishLocked();
  }
  Changed();
  return FixOutcome::kStored;
}

absl::StatusOr<Vessel> FleetStore::RetractFix(const std::string& vessel,
                                              const google::protobuf::Timestamp& time) {
  std::shared_ptr<Vessel> v;
  {
    std::lock_guard<std::mutex> l(mu_);
    if (options_.while_writing) options_.while_writing();
    const std::shared_ptr<const Vessel> stored = state_.vessels.Get(vessel);
    if (!stored) return absl::NotFoundError("vessel " + vessel + " not found");
    int at = 0;
    while (at < stored->recent_fixes_size() && !SameTime(stored->recent_fixes(at).time(), time)) {
      ++at;
    }
    if (at == stored->recent_fixes_size()) {
      return absl::NotFoundError("vessel " + vessel + " keeps no fix at that time");
    }
    v = std::make_shared<Vessel>(*stored);
    v->mutable_recent_fixes()->DeleteSubrange(at, 1);
    SyncLast(*v);
    const std::string op = ParseChildName("name", vessel, "vessels")->operator_id;
    if (absl::Status s = registry_->PutVessel(*v, op); !s.ok()) return s;
    state_.vessels = state_.vessels.With(v);
    PublishLocked();
  }
  Changed();
  return *v;
}

absl::Status FleetStore::DeleteVessel(const std::string& name) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (options_.while_writing) options_.while_writing();
    const std::shared_ptr<const Vessel> stored = state_.vessels.Get(name);
    if (!stored) return absl::NotFoundError("vessel " + name + " not found");
    if (absl::Status s = registry_->DeleteVessel(name); !s.ok()) return s;
    state_.vessels = state_.vessels.Without(name);
    state_.vessel_by_handle.Erase(stored->sbd_handle());
    schedule_seq_.erase(name);
    PublishLocked();
  }
  Changed();
  return absl::OkStatus();
}

uint32_t FleetStore::NextScheduleSequence(const std::string& vessel) {
  std::lock_guard<std::mutex> l(mu_);
  return ++schedule_seq_[vessel];
}

}  // namespace hh::serving

namespace hh::serving {

using hitchhike::v1::Zone;

absl::StatusOr<Zone> FleetStore::CreateZone(const std::string& operator_id, Zone z,
                                            double now_unix_s) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (options_.while_writing) options_.while_writing();
    if (state_.zones.count(z.name())) {
      return absl::AlreadyExistsError("zone " + z.name() + " already exists");
    }
    z.set_version(1);
    *z.mutable_create_time() = FromUnixSeconds(now_unix_s);
    *z.mutable_update_time() = z.create_time();
    z.clear_missions();
    if (absl::Status s = registry_->PutZone(z, operator_id); !s.ok()) return s;
    state_.zones = state_.zones.With(std::make_shared<const Zone>(z));
    PublishLocked();
  }
  Changed();
  return z;
}

absl::StatusOr<Zone> FleetStore::UpdateZone(const Zone& zone, int64_t expected_version,
                                            double now_unix_s) {
  Zone z;
  {
    std::lock_guard<std::mutex> l(mu_);
    if (options_.while_writing) options_.while_writing();
    const std::shared_ptr<const Zone> stored = state_.zones.Get(zone.name());
    if (!stored) return absl::NotFoundError("zone " + zone.name() + " not found");
    if (expected_version != 0 && expected_version != stored->version()) {
      return absl::AbortedError(absl::StrCat("zone ", zone.name(), " is at version ",
                                             stored->version(), ", not ", expected_version,
                                             ": get it again and reapply the change"));
    }
    z = *stored;
    z.set_display_name(zone.display_name());
    *z.mutable_geometry() = zone.geometry();
    z.set_version(stored->version() + 1);
    *z.mutable_update_time() = FromUnixSeconds(now_unix_s);
    const std::string op = ParseChildName("name", z.name(), "zones")->operator_id;
    if (absl::Status s = registry_->PutZone(z, op); !s.ok()) return s;
    state_.zones = state_.zones.With(std::make_shared<const Zone>(z));
    PublishLocked();
  }
  Changed();
  return z;
}

absl::Status FleetStore::DeleteZone(const std::string& name) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (options_.while_writing) options_.while_writing();
    if (!state_.zones.count(name)) return absl::NotFoundError("zone " + name + " not found");
    if (absl::Status s = registry_->DeleteZone(name); !s.ok()) return s;
    state_.zones = state_.zones.Without(name);
    PublishLocked();
  }
  Changed();
  return absl::OkStatus();
}

}  // namespace hh::serving
