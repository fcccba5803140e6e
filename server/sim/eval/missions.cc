#include "server/sim/eval/missions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/cord.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/ingest/bathy/distance.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/forward_reach.h"
#include "server/planning/hj/heading.h"
#include "server/planning/hj/mission_solve.h"
#include "server/planning/hj/reach_problem.h"
#include "server/sim/controllers.h"
#include "server/sim/synth/random.h"

namespace hh::eval {
namespace {

// The path and best-in-hindsight controllers ignore forecasts: a source with nothing in it.
class NoForecasts : public sim::ForecastSource {
 public:
  absl::StatusOr<sim::ForecastCycle> CycleIssuedAt(double issue_unix_s) override {
    return sim::ForecastCycle{"none", issue_unix_s, nullptr};
  }
};

constexpr int kMaxStartDraws = 1000;

struct ForwardTarget {
  double lon_deg = 0, lat_deg = 0, lead_s = 0;
};

// Step 2 by forward reachability (missions.h). The forward solve starts from a disk of half the
// target radius, on the truth solve's spacing (truth_grid), so a node's arrival is that of the
// start point to within half a radius; the lead of a target centre y is then the earliest
// arrival at any node within the other half radius of y: the start point's arrival at the disk
// around y. Measured against best in hindsight's TTR on the eval tests' eddy field
// (eval_test_util.h, 16 missions): TTR/lead 0.81-1.23 so; 0.63-1.17 on a grid twice as coarse (the
// fixed-time solve's dissipation erodes a disk one cell wide, and the leads come out
// late); 1.02-2.06 from a full-radius disk with the full-radius neighbourhood (twice the slack). A
// target centre is drawn uniformly in area over the nodes whose lead lies in [lead_min, lead_max],
// at least 2 radii from the start and on the truth's water, and jittered within its cell. nullopt
// when there is none.
absl::StatusOr<std::optional<ForwardTarget>> DrawForwardTarget(const FlowField& truth,
                                                               const sim::Mission& m,
                                                               double radius_m,
                                                               const MissionGenOptions& o,
                                                               synth::Rng& rng) {
  SolverOptions so = o.solver;
  so.forecast_id = "truth (time-reversed)";
  PlanningGridOptions grid = o.truth_grid;
  grid.min_target_cells *= 0.5;  // of the half radius: the truth solve's spacing
  const double half_m = 0.5 * radius_m;
  auto fr = ForwardReach(truth, TargetDisk{m.start_lon_deg, m.start_lat_deg, half_m}, m.u_max_mps,
                         m.start_unix_s, o.lead_max_s, so, grid);
  // A start whose disk the planning grid cannot hold (on land at the grid's scale): redraw.
  if (fr.status().code() == absl::StatusCode::kInvalidArgument) return std::nullopt;
  if (!fr.ok()) return fr.status();
  const LonLatGrid& g = fr->grid;
  const int reach_i = static_cast<int>(
      std::ceil(half_m / (g.dlon_deg * kDegToRad * kEarthRadiusM * g.cos_lat_at(m.start_lat_deg))));
  const int reach_j =
      static_cast<int>(std::ceil(half_m / (g.dlat_deg * kDegToRad * kEarthRadiusM)));
  // The lead of a target centred on node (i, j): the earliest arrival within half a radius.
  auto lead_at = [&](int i, int j) {
    double best = std::numeric_limits<double>::infinity();
    for (int b = std::max(0, j - reach_j); b <= std::min(g.nlat - 1, j + reach_j); ++b) {
      for (int a = std::max(0, i - reach_i); a <= std::min(g.nlon - 1, i + reach_i); ++a) {
        const double t = fr->arrival_at(a, b);
        if (!(t < best)) continue;
        if (GreatCircleDistanceM(g.lon_deg(a), g.lat_deg(b), g.lon_deg(i), g.lat_deg(j)) <=
            half_m) {
          best = t;
        }
      }
    }
    return best;
  };
  std::vector<size_t> candidates;
  double cos_max = 0;
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      // The planning grid's obstacles already hold the truth's land: a node is land there when
      // any truth node it interpolates from is, its nearest (IsLandAt's) included.
      if (fr->obstacle[g.index(i, j)]) continue;
      const double lead = lead_at(i, j);
      if (!(lead >= o.lead_min_s && lead <= o.lead_max_s)) continue;
      if (GreatCircleDistanceM(m.start_lon_deg, m.start_lat_deg, g.lon_deg(i), g.lat_deg(j)) <
          2 * radius_m) {
        continue;
      }
      candidates.push_back(g.index(i, j));
      cos_max = std::max(cos_max, g.cos_lat(j));
    }
  }
  if (candidates.empty()) return std::nullopt;
  const size_t q = DrawNodeByArea(g, candidates, cos_max, rng);
  const int i = static_cast<int>(q % g.nlon), j = static_cast<int>(q / g.nlon);
  ForwardTarget t;
  t.lon_deg =
      std::clamp(g.lon_deg(i) + rng.Uniform(-0.5, 0.5) * g.dlon_deg, g.lon0_deg, g.lon_max_deg());
  t.lat_deg =
      std::clamp(g.lat_deg(j) + rng.Uniform(-0.5, 0.5) * g.dlat_deg, g.lat0_deg, g.lat_max_deg());
  t.lead_s = lead_at(i, j);
  return t;
}
constexpr char kInfeasiblePayload[] = "type.hitchhike/eval.InfeasibleMission";

bool StartKeepsLandDistance(const FlowField& truth, double lon_deg, double lat_deg,
                            const MissionGenOptions& o) {
  if (!(o.min_land_distance_km > 0)) return true;
  return DistanceToObstacleKm(truth.grid(), truth.land_mask(), lon_deg, lat_deg) >=
         o.min_land_distance_km;
}

}  // namespace

size_t DrawNodeByArea(const LonLatGrid& g, const std::vector<size_t>& nodes, double cos_max,
                      synth::Rng& rng) {
  size_t q;
  do {
    q = nodes[std::min(nodes.size() - 1, static_cast<size_t>(rng.Uniform() * nodes.size()))];
  } while (rng.Uniform() * cos_max > g.cos_lat(static_cast<int>(q / g.nlon)));
  return q;
}

std::string MissionDrawName(MissionDraw d) {
  return d == MissionDraw::kForwardReach ? "forward" : "paths";
}

absl::StatusOr<MissionDraw> ParseMissionDraw(const std::string& name) {
  if (name == "forward") return MissionDraw::kForwardReach;
  if (name == "paths") return MissionDraw::kConstantControl;
  return absl::InvalidArgumentError(
      absl::StrCat("mission draw '", name, "' is not forward or paths"));
}

bool IsInfeasibleMission(const absl::Status& s) {
  return absl::IsResourceExhausted(s) && s.GetPayload(kInfeasiblePayload).has_value();
}

absl::Status CheckStartRegion(const LonLatGrid& g, const MissionGenOptions& o) {
  constexpr double kEps = 1e-9;
  if (!(o.lon0_deg < o.lon1_deg) || !(o.lat0_deg < o.lat1_deg)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "the start region lon %g..%g lat %g..%g is empty: it needs LON0 < LON1 and LAT0 < LAT1",
        o.lon0_deg, o.lon1_deg, o.lat0_deg, o.lat1_deg));
  }
  if (o.lon0_deg < g.lon_deg(0) - kEps || o.lon1_deg > g.lon_max_deg() + kEps ||
      o.lat0_deg < g.lat_deg(0) - kEps || o.lat1_deg > g.lat_max_deg() + kEps) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "the start region lon %g..%g lat %g..%g is not inside the truth's grid (lon %.3f..%.3f "
        "lat %.3f..%.3f)",
        o.lon0_deg, o.lon1_deg, o.lat0_deg, o.lat1_deg, g.lon_deg(0), g.lon_max_deg(), g.lat_deg(0),
        g.lat_max_deg()));
  }
  return absl::OkStatus();
}

absl::Status CheckMissionGenOptions(const FlowField& truth, const MissionGenOptions& o) {
  if (!(o.window_end_unix_s >= o.window_start_unix_s) || !(o.lead_max_s >= o.lead_min_s) ||
      !(o.lead_min_s > 0) || !(o.lead_max_s <= o.t_max_s) || !(o.target_radius_deg > 0) ||
      !(o.u_max_mps > 0) || o.max_attempts < 1 || !(o.min_land_distance_km >= 0)) {
    return absl::InvalidArgumentError(
        "mission generation needs window_end >= window_start, 0 < lead_min <= lead_max <= "
        "t_max, a positive radius and u_max, a land distance >= 0 and max_attempts >= 1");
  }
  if (!truth.CoversTime(o.window_start_unix_s) ||
      !truth.CoversTime(o.window_end_unix_s + o.t_max_s)) {
    return absl::OutOfRangeError(
        "the truth must cover the start window plus t_max (every mission's whole span)");
  }
  return CheckStartRegion(truth.grid(), o);
}

sim::Control FixedValueController::Decide(const sim::VesselState& s, const sim::Mission& m) {
  return sim::GradientControl(vf_.get(), s, m);
}

absl::StatusOr<std::vector<size_t>> StartNodes(const FlowField& truth, const MissionGenOptions& o) {
  const LonLatGrid& g = truth.grid();
  if (absl::Status s = CheckStartRegion(g, o); !s.ok()) return s;
  const std::vector<float> dist_km = DistanceToObstacleKm(g, truth.land_mask());
  std::vector<size_t> nodes;
  for (int j = 0; j < g.nlat; ++j) {
    const double lat = g.lat_deg(j);
    if (lat < o.lat0_deg || lat > o.lat1_deg) continue;
    for (int i = 0; i < g.nlon; ++i) {
      const double lon = g.lon_deg(i);
      if (lon < o.lon0_deg || lon > o.lon1_deg) continue;
      // Keep a cell's width from the grid edge too, so a start never begins out of domain.
      if (i == 0 || j == 0 || i == g.nlon - 1 || j == g.nlat - 1) continue;
      const size_t q = g.index(i, j);
      if (truth.land_mask()[q] || dist_km[q] < o.min_land_distance_km) continue;
      nodes.push_back(q);
    }
  }
  if (nodes.empty()) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "no water node of the truth's grid in the region lon %.3f..%.3f lat %.3f..%.3f is at "
        "least %.1f km from land",
        o.lon0_deg, o.lon1_deg, o.lat0_deg, o.lat1_deg, o.min_land_distance_km));
  }
  return nodes;
}

sim::Mission DrawStart(const FlowField& truth, const std::vector<size_t>& start_nodes,
                       const MissionGenOptions& o, synth::Rng& rng) {
  sim::Mission m;
  if (start_nodes.empty()) return m;
  const LonLatGrid& g = truth.grid();
  double cos_max = 0;
  for (size_t q : start_nodes) cos_max = std::max(cos_max, g.cos_lat(static_cast<int>(q / g.nlon)));
  // A node drawn by area (rejection on cos(lat)), jittered within its cell; the jittered point
  // itself must keep min_land_distance_km (its node does, but half a cell towards the coast may
  // not), else the whole draw is repeated.
  for (int draw = 0;; ++draw) {
    const size_t q = DrawNodeByArea(g, start_nodes, cos_max, rng);
    const int i = static_cast<int>(q % g.nlon), j = static_cast<int>(q / g.nlon);
    m.start_lon_deg = g.lon_deg(i) + rng.Uniform(-0.5, 0.5) * g.dlon_deg;
    m.start_lat_deg = g.lat_deg(j) + rng.Uniform(-0.5, 0.5) * g.dlat_deg;
    if (StartKeepsLandDistance(truth, m.start_lon_deg, m.start_lat_deg, o)) break;
    if (draw == kMaxStartDraws) {  // practically never: the node itself is far enough
      m.start_lon_deg = g.lon_deg(i);
      m.start_lat_deg = g.lat_deg(j);
      break;
    }
  }
  m.start_unix_s = DrawStartTime(o, rng);
  return m;
}

double DrawStartTime(const MissionGenOptions& o, synth::Rng& rng) {
  const double t = std::floor(rng.Uniform(o.window_start_unix_s, o.window_end_unix_s + 1e-9));
  return std::min(t, o.window_end_unix_s);
}

absl::StatusOr<GeneratedMission> GenerateMission(const FlowField& truth,
                                                 const std::vector<size_t>& start_nodes,
                                                 const MissionGenOptions& o, int index) {
  if (start_nodes.empty()) return absl::InvalidArgumentError("no start nodes");
  if (absl::Status s = CheckMissionGenOptions(truth, o); !s.ok()) return s;
  synth::Rng rng(synth::MixSeed(o.seed, static_cast<uint64_t>(index)));
  const double radius_m = o.target_radius_deg * kDegToRad * kEarthRadiusM;
  NoForecasts no_forecasts;
  for (int attempt = 1; attempt <= o.max_attempts; ++attempt) {
    // 1. Start point and time.
    sim::Mission m = DrawStart(truth, start_nodes, o, rng);
    m.u_max_mps = o.u_max_mps;
    m.t_max_s = o.t_max_s;
    if (truth.IsLandAt(m.start_lon_deg, m.start_lat_deg)) continue;
    // 2. The target: from the forward reachable set, or the end of an admissible path.
    double lead_s = 0;
    sim::Control path_control{std::nan(""), 0};
    if (o.draw == MissionDraw::kForwardReach) {
      auto target = DrawForwardTarget(truth, m, radius_m, o, rng);
      if (!target.ok()) return target.status();
      if (!*target) continue;  // nothing reachable in the lead range from this start
      m.target = TargetDisk{(*target)->lon_deg, (*target)->lat_deg, radius_m};
      lead_s = (*target)->lead_s;
    } else {
      lead_s = rng.Uniform(o.lead_min_s, o.lead_max_s);
      path_control = sim::Control{rng.Uniform(0, 360), std::sqrt(rng.Uniform())};
      sim::Mission path = m;
      path.t_max_s = lead_s;
      // A target that can never be hit (the start's antipode, 1 m): the path runs for the lead.
      path.target = TargetDisk{m.start_lon_deg + 180, -m.start_lat_deg, 1.0};
      sim::ConstantController walker(path_control);
      auto walked = sim::Simulate(path, truth, no_forecasts, walker, o.sim);
      if (!walked.ok()) return walked.status();
      if (walked->status != sim::Status::kTimeout) continue;  // stranded or left the domain
      const sim::TrackSample& end = walked->track.back();
      m.target = TargetDisk{end.lon_deg, end.lat_deg, radius_m};
      if (GreatCircleDistanceM(m.start_lon_deg, m.start_lat_deg, end.lon_deg, end.lat_deg) <
          2 * radius_m) {
        continue;
      }
    }
    // 3. The truth solve (best in hindsight) and its closed loop must reach the target.
    auto value = SolveTruth(truth, m, o);
    if (!value.ok()) return value.status();
    if (!*value) continue;  // the target centre on a land node of the grid: a redraw
    auto checked = CheckHindsight(truth, m, *value, o);
    if (!checked.ok()) return checked.status();
    if (!*checked) continue;
    GeneratedMission out = **std::move(checked);
    out.index = index;
    out.lead_s = lead_s;
    out.path_control = path_control;
    out.attempts = attempt;
    return out;
  }
  return InfeasibleMissionError(index, o.max_attempts);
}

absl::Status InfeasibleMissionError(int index, int attempts) {
  absl::Status infeasible = absl::ResourceExhaustedError(
      absl::StrFormat("mission %d: no feasible mission in %d draws (region too close to land or "
                      "the domain edge for these leads?)",
                      index, attempts));
  infeasible.SetPayload(kInfeasiblePayload, absl::Cord(absl::StrCat(index)));
  return infeasible;
}

absl::StatusOr<std::shared_ptr<const ValueFunction>> SolveTruth(const FlowField& truth,
                                                                const sim::Mission& m,
                                                                const MissionGenOptions& o) {
  SolverOptions so = o.solver;
  so.forecast_id = "truth";
  // On the finer truth grid the nested TTR caps change best in hindsight's consistency by
  // nothing measurable and cost 3.6x (docs/results.md), so the reference goes without them.
  so.nested_ttr_caps = false;
  auto vf = SolveReach(truth, m.target, m.u_max_mps, m.start_unix_s, m.t_max_s, so, o.truth_grid);
  // The target centre on a land node of the grid is a redraw; a runaway solve is an error.
  if (vf.status().code() == absl::StatusCode::kInvalidArgument) return nullptr;
  if (!vf.ok()) return vf.status();
  return std::make_shared<const ValueFunction>(*std::move(vf));
}

absl::StatusOr<std::optional<GeneratedMission>> CheckHindsight(
    const FlowField& truth, const sim::Mission& m, std::shared_ptr<const ValueFunction> value,
    const MissionGenOptions& o) {
  auto at_start = QueryPoint(*value, m.start_lon_deg, m.start_lat_deg, m.start_unix_s);
  if (!at_start.ok() || !at_start->reachable || !at_start->ttr_s) return std::nullopt;
  NoForecasts no_forecasts;
  FixedValueController hindsight(value);
  auto run = sim::Simulate(m, truth, no_forecasts, hindsight, o.sim);
  if (!run.ok()) return run.status();
  if (run->status != sim::Status::kSuccess) return std::nullopt;
  GeneratedMission out;
  out.mission = m;
  out.hindsight_ttr_s = *at_start->ttr_s;
  out.hindsight = *std::move(run);
  out.truth_value = std::move(value);
  return out;
}

}  // namespace hh::eval
