// The serving tests' common rig: a real Backend on DIR/data whose clock reads kT0 + 1 h (unless
// the options set one), holding one catalogued forecast (the given field, optionally with a land
// box, written as CF NetCDF to DIR/f.nc and ingested), and an Api on it with default limits;
// and the missions the serving tests create (a disk target, a speed).
#ifndef HITCHHIKE_TESTS_SERVING_TEST_UTIL_H_
#define HITCHHIKE_TESTS_SERVING_TEST_UTIL_H_

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/planning/flow/flow_field.h"
#include "server/serving/api.h"
#include "tests/test_util.h"

namespace hh::serving::test_rig {

struct Rig {
  std::unique_ptr<Backend> backend;
  std::unique_ptr<Api> api;
};

// Nodes of the forecast inside this lon/lat box (degrees, bounds included) are land (NaN).
struct LandBox {
  double lon_min_deg = 0, lon_max_deg = 0, lat_min_deg = 0, lat_max_deg = 0;
};

// `flow` with the nodes inside `land` set to NaN at every time.
inline absl::StatusOr<FlowField> WithLand(const FlowField& flow, const LandBox& land) {
  const LonLatGrid& grid = flow.grid();
  std::vector<float> u, v;
  for (int k = 0; k < flow.num_times(); ++k) {
    for (size_t q = 0; q < grid.size(); ++q) {
      const double lon = grid.lon_deg(static_cast<int>(q % grid.nlon));
      const double lat = grid.lat_deg(static_cast<int>(q / grid.nlon));
      const bool is_land = lon >= land.lon_min_deg && lon <= land.lon_max_deg &&
                           lat >= land.lat_min_deg && lat <= land.lat_max_deg;
      u.push_back(is_land ? std::numeric_limits<float>::quiet_NaN() : flow.u_slice(k)[q]);
      v.push_back(is_land ? std::numeric_limits<float>::quiet_NaN() : flow.v_slice(k)[q]);
    }
  }
  return FlowField::Create(grid, flow.times_unix_s(), std::move(u), std::move(v));
}

// A navigation mission `name` ("operators/<op>/missions/<id>") to a disk of radius_m at
// (lon_deg, lat_deg), at u_max_mps: what Backend::CreateMission takes.
inline hitchhike::v1::Mission NavigationMission(const std::string& name, double lon_deg,
                                                double lat_deg, double radius_m, double u_max_mps) {
  hitchhike::v1::Mission m;
  m.set_name(name);
  m.mutable_target()->set_lon_deg(lon_deg);
  m.mutable_target()->set_lat_deg(lat_deg);
  m.set_target_radius_m(radius_m);
  m.set_u_max_mps(u_max_mps);
  m.set_objective(hitchhike::v1::Mission::NAVIGATION);
  return m;
}

// The CreateMission request of <parent>/missions/<id> to a disk of radius_m at (lon_deg,
// lat_deg), at u_max_mps, with `objective` (unset by default: the server's default).
inline hitchhike::v1::CreateMissionRequest MissionRequest(
    const std::string& parent, const std::string& id, double lon_deg, double lat_deg,
    double radius_m, double u_max_mps,
    hitchhike::v1::Mission::Objective objective = hitchhike::v1::Mission::OBJECTIVE_UNSPECIFIED) {
  hitchhike::v1::CreateMissionRequest r;
  r.set_parent(parent);
  r.set_mission_id(id);
  r.mutable_target()->set_lon_deg(lon_deg);
  r.mutable_target()->set_lat_deg(lat_deg);
  r.set_target_radius_m(radius_m);
  r.set_u_max_mps(u_max_mps);
  if (objective != hitchhike::v1::Mission::OBJECTIVE_UNSPECIFIED) r.set_objective(objective);
  return r;
}

inline absl::Status Open(const std::string& dir, const FlowField& forecast, BackendOptions o,
                         Rig* rig, const std::optional<LandBox>& land = std::nullopt) {
  o.data_dir = dir + "/data";
  if (!o.now) o.now = [] { return test::kT0 + 3600; };
  auto b = Backend::Open(o);
  if (!b.ok()) return b.status();
  rig->backend = *std::move(b);
  rig->api = std::make_unique<Api>(rig->backend.get(), ApiLimits{});
  if (land) {
    absl::StatusOr<FlowField> with_land = WithLand(forecast, *land);
    if (!with_land.ok()) return with_land.status();
    if (absl::Status s = WriteCfCurrents(*with_land, dir + "/f.nc"); !s.ok()) return s;
  } else if (absl::Status s = WriteCfCurrents(forecast, dir + "/f.nc"); !s.ok()) {
    return s;
  }
  return rig->backend->IngestFiles({dir + "/f.nc"}, "", "", "").status();
}

}  // namespace hh::serving::test_rig

#endif  // HITCHHIKE_TESTS_SERVING_TEST_UTIL_H_
