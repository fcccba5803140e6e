// Api (api.h): the forbidden-zone RPCs (ZoneService) and the zone checks of CreateMission.
#include <algorithm>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "google/protobuf/empty.pb.h"
#include "server/serving/api.h"
#include "server/serving/api_internal.h"
#include "server/serving/errors.h"
#include "server/serving/names.h"
#include "server/serving/zones.h"

namespace hh::serving {

namespace v1 = hitchhike::v1;
using api_internal::Paginate;
using google::protobuf::Message;

namespace {

constexpr size_t kMaxDisplayNameBytes = 200;

// The zone as the API shows it: with the operator's missions that list it.
v1::Zone Shown(const v1::Zone& z, const ServingSnapshot& snap, const std::string& operator_id) {
  v1::Zone out = z;
  out.clear_missions();
  for (const v1::Mission& m : snap.ListMissions(operator_id, 0)) {
    if (std::find(m.zones().begin(), m.zones().end(), z.name()) != m.zones().end()) {
      out.add_missions(m.name());
    }
  }
  return out;
}

absl::Status CheckZoneBody(const std::string& name, const v1::Zone& z) {
  if (z.display_name().size() > kMaxDisplayNameBytes) {
    return absl::InvalidArgumentError(
        absl::StrFormat("display_name must be at most %d bytes", kMaxDisplayNameBytes));
  }
  if (!z.has_geometry()) {
    return absl::InvalidArgumentError(
        "zone.geometry is required: a GeoJSON Polygon or MultiPolygon");
  }
  return ParseZoneGeometry("zone " + name, z.geometry()).status();
}

// Whether any of `polygons` contains the target (its boundary included).
bool Covers(const std::vector<Polygon>& polygons, const v1::LonLat& target) {
  return std::any_of(polygons.begin(), polygons.end(), [&](const Polygon& p) {
    return PolygonContains(p, target.lon_deg(), target.lat_deg());
  });
}

}  // namespace

absl::Status Api::CheckMissionZones(const Caller& c, const ServingSnapshot& snap,
                                    const google::protobuf::RepeatedPtrField<std::string>& zones,
                                    const v1::LonLat& target) const {
  if (zones.size() > kMaxMissionZones) {
    return absl::InvalidArgumentError(absl::StrFormat("a mission lists at most %d zones, got %d",
                                                      kMaxMissionZones, zones.size()));
  }
  std::set<std::string> seen;
  for (const std::string& name : zones) {
    if (absl::Status s = CheckOwner(c, "zones", name, "zones"); !s.ok()) return s;
    if (!seen.insert(name).second) {
      return absl::InvalidArgumentError("zones lists " + name + " twice");
    }
    const std::shared_ptr<const v1::Zone> z = snap.fleet->zones.Get(name);
    if (!z) return absl::NotFoundError("zone " + name + " not found");
    auto polygons = ParseZoneGeometry("zone " + name, z->geometry());
    if (!polygons.ok()) return polygons.status();
    if (Covers(*polygons, target)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "the target (%g, %g) is inside zone %s: a mission cannot avoid its own target",
          target.lon_deg(), target.lat_deg(), name));
    }
  }
  return absl::OkStatus();
}

absl::Status Api::CreateZone(const Caller& c, const v1::CreateZoneRequest& r, v1::Zone* out) {
  if (absl::Status s = CheckOwner(c, "parent", r.parent(), ""); !s.ok()) return s;
  if (!IsValidId(r.zone_id())) {
    return absl::InvalidArgumentError(
        absl::StrCat("zone_id must match [a-z]([a-z0-9-]{0,61}[a-z0-9])?, got \"",
                     EchoValue(r.zone_id()), "\""));
  }
  const std::string name = absl::StrCat(r.parent(), "/zones/", r.zone_id());
  if (absl::Status s = CheckZoneBody(name, r.zone()); !s.ok()) return s;
  v1::Zone z;
  z.set_name(name);
  z.set_display_name(r.zone().display_name());
  *z.mutable_geometry() = r.zone().geometry();
  auto created = backend_->CreateZone(c.operator_id, std::move(z));
  if (!created.ok()) return created.status();
  *out = Shown(*created, *backend_->snapshot(), c.operator_id);
  return absl::OkStatus();
}

absl::Status Api::GetZone(const Caller& c, const v1::GetZoneRequest& r, v1::Zone* out) {
  if (absl::Status s = CheckOwner(c, "name", r.name(), "zones"); !s.ok()) return s;
  auto snap = backend_->snapshot();
  const std::shared_ptr<const v1::Zone> z = snap->fleet->zones.Get(r.name());
  if (!z) return absl::NotFoundError("zone " + r.name() + " not found");
  *out = Shown(*z, *snap, c.operator_id);
  return absl::OkStatus();
}

absl::Status Api::ListZones(const Caller& c, const v1::ListZonesRequest& r,
                            v1::ListZonesResponse* out) {
  if (absl::Status s = CheckOwner(c, "parent", r.parent(), ""); !s.ok()) return s;
  auto snap = backend_->snapshot();
  std::vector<std::shared_ptr<const v1::Zone>> all;
  const std::string prefix = r.parent() + "/zones/";
  for (const std::shared_ptr<const v1::Zone>& z : snap->fleet->zones) {
    if (z->name().compare(0, prefix.size(), prefix) == 0) all.push_back(z);
  }
  return Paginate(all, r.page_size(), r.page_token(), limits_.max_page_size,
                  out->mutable_next_page_token(), [&](const std::shared_ptr<const v1::Zone>& z) {
                    *out->add_zones() = Shown(*z, *snap, c.operator_id);
                  });
}

absl::Status Api::UpdateZone(const Caller& c, const v1::UpdateZoneRequest& r, v1::Zone* out) {
  const std::string& name = r.zone().name();
  if (absl::Status s = CheckOwner(c, "zone.name", name, "zones"); !s.ok()) return s;
  if (absl::Status s = CheckZoneBody(name, r.zone()); !s.ok()) return s;
  auto snap = backend_->snapshot();
  if (!snap->fleet->zones.count(name)) return absl::NotFoundError("zone " + name + " not found");
  // The new shape must leave the target of every mission that lists the zone free.
  auto polygons = ParseZoneGeometry("zone " + name, r.zone().geometry());
  if (!polygons.ok()) return polygons.status();
  for (const v1::Mission& m : snap->ListMissions(c.operator_id, 0)) {
    if (std::find(m.zones().begin(), m.zones().end(), name) != m.zones().end() &&
        Covers(*polygons, m.target())) {
      return absl::FailedPreconditionError(absl::StrFormat(
          "the new geometry of zone %s covers the target (%g, %g) of mission %s, which avoids "
          "it; change the mission or the zone",
          name, m.target().lon_deg(), m.target().lat_deg(), m.name()));
    }
  }
  auto updated = backend_->UpdateZone(r.zone(), r.zone().version());
  if (!updated.ok()) return updated.status();
  *out = Shown(*updated, *backend_->snapshot(), c.operator_id);
  return absl::OkStatus();
}

absl::Status Api::DeleteZone(const Caller& c, const v1::DeleteZoneRequest& r, Message*) {
  if (absl::Status s = CheckOwner(c, "name", r.name(), "zones"); !s.ok()) return s;
  return backend_->DeleteZone(r.name());
}

}  // namespace hh::serving
