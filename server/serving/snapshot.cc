#include "server/serving/snapshot.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/match.h"
#include "server/planning/geo/sphere.h"
#include "server/serving/names.h"

namespace hh::serving {

using hitchhike::v1::Mission;
using hitchhike::v1::Vessel;

namespace {

storage::Region TargetBox(const Mission& m) {
  const double dlat = m.target_radius_m() / (kEarthRadiusM * M_PI / 180.0);
  const double coslat = std::max(0.01, std::cos(m.target().lat_deg() * M_PI / 180.0));
  const double dlon = dlat / coslat;
  return storage::Region{m.target().lon_deg() - dlon, m.target().lon_deg() + dlon,
                         m.target().lat_deg() - dlat, m.target().lat_deg() + dlat};
}

}  // namespace

const storage::ForecastEntry* CoveringForecast(const storage::CatalogSnapshot& cat,
                                               const Mission& m) {
  const storage::Region box = TargetBox(m);
  const double ws = IsSet(m.start_window_start()) ? ToUnixSeconds(m.start_window_start()) : 0;
  const double we = IsSet(m.start_window_end()) ? ToUnixSeconds(m.start_window_end()) : 0;
  for (const storage::ForecastEntry& e : cat.entries()) {  // newest issue first
    if (!storage::EntryCoversRegion(e, box)) continue;
    if (!e.steady() && ws > 0 && e.valid_end_unix_s <= ws + 3600) continue;
    if (!e.steady() && we > 0 && e.valid_start_unix_s > we) continue;
    return &e;
  }
  return nullptr;
}

Mission ComposeMission(Mission m, const MissionValue* v, const std::string* err,
                       bool latest_solve_failed, const storage::CatalogSnapshot& cat) {
  if (v != nullptr) {
    m.set_value_state(Mission::READY);
    m.set_value_version(v->version);
    auto* p = m.mutable_value_provenance();
    p->set_forecast_id(v->forecast_id);
    *p->mutable_forecast_issue_time() = FromUnixSeconds(v->forecast_issue_unix_s);
    p->set_value_version(v->version);
    *p->mutable_computed_time() = FromUnixSeconds(v->computed_unix_s);
    p->set_planning_grid(v->vf.meta().planning_grid);
    p->set_steady_currents(v->vf.meta().steady_currents);
  } else {
    m.set_value_state(Mission::PENDING);
    // FAILED only when the newest solve job failed; a queued retry shows PENDING.
    if (err != nullptr && latest_solve_failed) m.set_value_state(Mission::FAILED);
  }
  if (err != nullptr) {
    m.set_value_error(*err);
  } else if (v == nullptr && CoveringForecast(cat, m) == nullptr) {
    m.set_value_error(
        "no catalogued forecast covers the target disk (and start window) yet; the mission is "
        "solved when one arrives");
  }
  return m;
}

const sim::ErrorCalibration* ServingSnapshot::CalibrationFor(const std::string& forecast_id) const {
  const storage::ForecastEntry* e = catalog ? catalog->Get(forecast_id) : nullptr;
  if (e == nullptr) return nullptr;
  auto it = error_calibrations->find(e->source);
  return it == error_calibrations->end() ? nullptr : &it->second;
}

std::optional<Mission> ServingSnapshot::GetMission(const std::string& name,
                                                   double now_unix_s) const {
  const std::shared_ptr<const Mission> stored = fleet->missions.Get(name);
  if (!stored) return std::nullopt;
  Mission m = *stored;
  if (m.has_value_provenance()) {
    m.mutable_value_provenance()->set_age_s(now_unix_s -
                                            ToUnixSeconds(m.value_provenance().computed_time()));
  }
  return m;
}

std::vector<Mission> ServingSnapshot::ListMissions(const std::string& operator_id,
                                                   double now_unix_s) const {
  std::vector<Mission> out;
  for (const auto& [name, op] : fleet->mission_operator) {
    if (op != operator_id) continue;
    if (auto m = GetMission(name, now_unix_s)) out.push_back(*std::move(m));
  }
  return out;
}

std::optional<Vessel> ServingSnapshot::GetVessel(const std::string& name) const {
  const std::shared_ptr<const Vessel> v = fleet->vessels.Get(name);
  if (!v) return std::nullopt;
  return *v;
}

std::optional<Vessel> ServingSnapshot::VesselByHandle(uint32_t handle) const {
  auto it = fleet->vessel_by_handle.find(handle);
  if (it == fleet->vessel_by_handle.end()) return std::nullopt;
  return GetVessel(it->second);
}

std::vector<Vessel> ServingSnapshot::ListVessels(const std::string& operator_id) const {
  const std::string prefix = "operators/" + operator_id + "/vessels/";
  std::vector<Vessel> out;
  for (const std::shared_ptr<const Vessel>& v : fleet->vessels) {
    if (absl::StartsWith(v->name(), prefix)) out.push_back(*v);
  }
  return out;
}

}  // namespace hh::serving
