#include "server/sim/eval/safety_missions.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "absl/strings/str_format.h"
#include "server/ingest/bathy/distance.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/heading.h"
#include "server/sim/synth/random.h"

namespace hh::eval {
namespace {

constexpr double kKmPerDeg = kEarthRadiusM * kDegToRad / 1000;
constexpr int kMaxTargetDraws = 1000;
constexpr int kMaxStartDraws = 20;

bool InRegion(const MissionGenOptions& o, double lon, double lat) {
  return lon >= o.lon0_deg && lon <= o.lon1_deg && lat >= o.lat0_deg && lat <= o.lat1_deg;
}

double CosMax(const LonLatGrid& g, const std::vector<size_t>& nodes) {
  double c = 0;
  for (size_t q : nodes) c = std::max(c, g.cos_lat(static_cast<int>(q / g.nlon)));
  return c;
}

// A node drawn by area, jittered uniformly within its cell.
void DrawJittered(const LonLatGrid& g, const std::vector<size_t>& nodes, double cos_max,
                  synth::Rng& rng, double* lon, double* lat) {
  const size_t q = DrawNodeByArea(g, nodes, cos_max, rng);
  const int i = static_cast<int>(q % g.nlon), j = static_cast<int>(q / g.nlon);
  *lon = g.lon_deg(i) + rng.Uniform(-0.5, 0.5) * g.dlon_deg;
  *lat = g.lat_deg(j) + rng.Uniform(-0.5, 0.5) * g.dlat_deg;
}

std::optional<double> TtrAt(const ValueFunction& vf, double lon, double lat, double t) {
  auto a = QueryPoint(vf, lon, lat, t);
  if (!a.ok() || !a->reachable || !a->ttr_s) return std::nullopt;
  return a->ttr_s;
}

}  // namespace

SafetyMissionOptions DefaultSafetyMissionOptions() {
  SafetyMissionOptions o;
  o.base.t_max_s = 240 * 3600.0;
  o.base.lead_min_s = 5 * 86400.0;
  o.base.lead_max_s = 9 * 86400.0;
  o.base.target_radius_deg = 0.1;
  o.base.min_land_distance_km = 0;
  return o;
}

absl::Status CheckSafetyMissionOptions(const FlowField& truth, const SafetyMissionOptions& o) {
  if (!(o.target_obstacle_min_deg >= 0) ||
      !(o.target_obstacle_max_deg > o.target_obstacle_min_deg)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("the targets' distance from obstacles needs 0 <= MIN < MAX, got %g..%g deg",
                        o.target_obstacle_min_deg, o.target_obstacle_max_deg));
  }
  return CheckMissionGenOptions(truth, o.base);
}

absl::StatusOr<SafetyNodes> SafetyMissionNodes(const FlowField& truth,
                                               const SafetyMissionOptions& o) {
  const LonLatGrid& g = truth.grid();
  if (absl::Status s = CheckStartRegion(g, o.base); !s.ok()) return s;
  const std::vector<float> dist_km = DistanceToObstacleKm(g, truth.land_mask());
  SafetyNodes out;
  const double lo_km = o.target_obstacle_min_deg * kKmPerDeg;
  const double hi_km = o.target_obstacle_max_deg * kKmPerDeg;
  for (int j = 1; j + 1 < g.nlat; ++j) {
    for (int i = 1; i + 1 < g.nlon; ++i) {
      if (!InRegion(o.base, g.lon_deg(i), g.lat_deg(j))) continue;
      const size_t q = g.index(i, j);
      if (truth.land_mask()[q]) continue;
      if (dist_km[q] >= lo_km && dist_km[q] <= hi_km) out.targets.push_back(q);
      if (dist_km[q] >= o.base.min_land_distance_km) out.starts.push_back(q);
    }
  }
  if (out.targets.empty() || out.starts.empty()) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "the region lon %.3f..%.3f lat %.3f..%.3f has %d water nodes %g-%g deg from obstacles "
        "(targets) and %d at least %.1f km from them (starts); both must be > 0",
        o.base.lon0_deg, o.base.lon1_deg, o.base.lat0_deg, o.base.lat1_deg,
        static_cast<int>(out.targets.size()), o.target_obstacle_min_deg, o.target_obstacle_max_deg,
        static_cast<int>(out.starts.size()), o.base.min_land_distance_km));
  }
  return out;
}

absl::StatusOr<GeneratedMission> GenerateSafetyMission(const FlowField& truth,
                                                       const SafetyNodes& nodes,
                                                       const SafetyMissionOptions& so, int index) {
  const MissionGenOptions& o = so.base;
  if (nodes.targets.empty() || nodes.starts.empty()) {
    return absl::InvalidArgumentError("no target or start nodes");
  }
  if (absl::Status s = CheckSafetyMissionOptions(truth, so); !s.ok()) return s;
  const LonLatGrid& g = truth.grid();
  const double target_cos = CosMax(g, nodes.targets);
  const double radius_m = o.target_radius_deg * kDegToRad * kEarthRadiusM;
  const double lo_km = so.target_obstacle_min_deg * kKmPerDeg;
  const double hi_km = so.target_obstacle_max_deg * kKmPerDeg;
  synth::Rng rng(synth::MixSeed(o.seed, static_cast<uint64_t>(index)));
  for (int attempt = 1; attempt <= o.max_attempts; ++attempt) {
    // 1. Start time; 2. the target.
    sim::Mission m;
    m.start_unix_s = DrawStartTime(o, rng);
    m.u_max_mps = o.u_max_mps;
    m.t_max_s = o.t_max_s;
    double tlon = 0, tlat = 0;
    bool found = false;
    for (int draw = 0; draw < kMaxTargetDraws && !found; ++draw) {
      DrawJittered(g, nodes.targets, target_cos, rng, &tlon, &tlat);
      if (truth.IsLandAt(tlon, tlat)) continue;
      const double d = DistanceToObstacleKm(g, truth.land_mask(), tlon, tlat);
      found = d >= lo_km && d <= hi_km;
    }
    if (!found) continue;
    m.target = TargetDisk{tlon, tlat, radius_m};
    // 3. The true backward reachable tube from that target, and a start 5-9 days out on it.
    m.start_lon_deg = tlon;  // SolveTruth reads the target, times and speed only
    m.start_lat_deg = tlat;
    auto value = SolveTruth(truth, m, o);
    if (!value.ok()) return value.status();
    if (!*value) continue;
    const ValueFunction& vf = **value;
    std::vector<size_t> tube;
    for (size_t q : nodes.starts) {
      const int i = static_cast<int>(q % g.nlon), j = static_cast<int>(q / g.nlon);
      const std::optional<double> ttr = TtrAt(vf, g.lon_deg(i), g.lat_deg(j), m.start_unix_s);
      if (ttr && *ttr >= o.lead_min_s && *ttr <= o.lead_max_s) tube.push_back(q);
    }
    if (tube.empty()) continue;
    const double tube_cos = CosMax(g, tube);
    bool placed = false;
    for (int draw = 0; draw < kMaxStartDraws && !placed; ++draw) {
      DrawJittered(g, tube, tube_cos, rng, &m.start_lon_deg, &m.start_lat_deg);
      if (truth.IsLandAt(m.start_lon_deg, m.start_lat_deg)) continue;
      if (o.min_land_distance_km > 0 &&
          DistanceToObstacleKm(g, truth.land_mask(), m.start_lon_deg, m.start_lat_deg) <
              o.min_land_distance_km) {
        continue;
      }
      const std::optional<double> ttr = TtrAt(vf, m.start_lon_deg, m.start_lat_deg, m.start_unix_s);
      placed = ttr && *ttr >= o.lead_min_s && *ttr <= o.lead_max_s;
    }
    if (!placed) continue;
    // 4. Best in hindsight must reach it.
    auto checked = CheckHindsight(truth, m, *std::move(value), o);
    if (!checked.ok()) return checked.status();
    if (!*checked) continue;
    GeneratedMission out = **std::move(checked);
    out.index = index;
    out.lead_s = out.hindsight_ttr_s;
    out.path_control = sim::Control{std::nan(""), 0};
    out.attempts = attempt;
    return out;
  }
  return InfeasibleMissionError(index, o.max_attempts);
}

}  // namespace hh::eval
