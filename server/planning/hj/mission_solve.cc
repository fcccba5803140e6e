#include "server/planning/hj/mission_solve.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "absl/strings/str_format.h"

namespace hh {
namespace {

// One backward solve over [t_start, t_start + horizon_s] on flow's grid, with the TTR capped at
// cap_s (0: none).
absl::StatusOr<ValueFunction> SolveOn(const FlowField& on, const TargetDisk& target,
                                      double u_max_mps, double t_start, double horizon_s,
                                      double cap_s, const SolverOptions& solver,
                                      SolveStats* stats) {
  auto problem = MakeReachProblem(on, target, u_max_mps, t_start, horizon_s);
  if (!problem.ok()) return problem.status();
  problem->ttr_cap_s = cap_s;
  SolveStats own;
  auto vf = SolveBackward(*problem, on, solver, &own);
  if (!vf.ok()) return vf.status();
  if (stats != nullptr) {
    stats->steps += own.steps;
    stats->cell_stage_updates += own.cell_stage_updates;
    stats->wall_s += own.wall_s;
  }
  return vf;
}

// A capped solve is trusted below kTrustLow * cap and faded out up to kTrustHigh * cap; caps stop
// when the cap's speed-bound radius spans fewer than kMinCapCells planning cells, or after
// kMaxCaps of them (where the forecast is smaller than the speed bound, each costs nearly a full
// solve).
constexpr double kTrustLow = 0.6, kTrustHigh = 0.8;
constexpr double kMinCapCells = 10;
constexpr int kMaxCaps = 3;

// Blends the capped solve `inner` into `values` (slices of `outer`'s grid): at a node and time
// where inner's TTR is below kTrustLow * cap its J replaces outer's, fading out linearly up to
// kTrustHigh * cap. False if the two grids do not share nodes or times (nothing is changed).
bool BlendCapped(const ValueFunction& inner, double cap_s, const ValueFunction& outer,
                 std::vector<float>* values) {
  const LonLatGrid &gi = inner.grid(), &go = outer.grid();
  if (inner.times_unix_s() != outer.times_unix_s()) return false;
  if (std::abs(gi.dlon_deg - go.dlon_deg) > 1e-9 * go.dlon_deg ||
      std::abs(gi.dlat_deg - go.dlat_deg) > 1e-9 * go.dlat_deg) {
    return false;
  }
  const double fi = (gi.lon0_deg - go.lon0_deg) / go.dlon_deg;
  const double fj = (gi.lat0_deg - go.lat0_deg) / go.dlat_deg;
  const long i_off = std::lround(fi), j_off = std::lround(fj);
  if (std::abs(fi - i_off) > 1e-6 || std::abs(fj - j_off) > 1e-6 || i_off < 0 || j_off < 0 ||
      i_off + gi.nlon > go.nlon || j_off + gi.nlat > go.nlat) {
    return false;
  }
  const double t_end = inner.t_end();
  for (int k = 0; k < inner.num_slices(); ++k) {
    const double t = inner.times_unix_s()[k];
    const float* src = inner.slice(k);
    float* dst = values->data() + static_cast<size_t>(k) * go.size();
    for (int j = 0; j < gi.nlat; ++j) {
      for (int i = 0; i < gi.nlon; ++i) {
        if (inner.IsObstacleNode(i, j)) continue;
        const double jv = src[gi.index(i, j)];
        const double ttr = t_end + jv - t;
        const double w =
            std::clamp((kTrustHigh * cap_s - ttr) / ((kTrustHigh - kTrustLow) * cap_s), 0.0, 1.0);
        if (w == 0) continue;
        float& d = dst[go.index(static_cast<int>(i + i_off), static_cast<int>(j + j_off))];
        d = static_cast<float>(w * jv + (1 - w) * d);
      }
    }
  }
  return true;
}

}  // namespace

absl::StatusOr<ValueFunction> SolveReach(const FlowField& forecast, const TargetDisk& target,
                                         double u_max_mps, double t_start, double horizon_s,
                                         const SolverOptions& solver,
                                         const PlanningGridOptions& grid, SolveStats* stats) {
  if (stats != nullptr) *stats = SolveStats{};
  // Nested TTR caps (docs/numerics.md, "TTR across jumps"): caps H/2, H/4, H/8 while the cap's
  // speed-bound radius spans kMinCapCells planning cells (a scale-free rule: scaling every speed
  // by k and the horizon by 1/k keeps the same caps), each on the box its cap allows, blended in
  // from the largest to the smallest.
  auto planned = PlanningFlowFor(forecast, target.lon_deg, target.lat_deg, target.radius_m,
                                 u_max_mps, horizon_s, grid);
  if (!planned.ok()) return planned.status();
  const PlanningGrid* plan = &planned->plan;
  const FlowField& flow = planned->flow;
  std::vector<double> caps;
  if (solver.nested_ttr_caps) {
    const LonLatGrid& g = plan->grid;
    const int jt =
        std::clamp(static_cast<int>(std::lround(g.FracLat(target.lat_deg))), 0, g.nlat - 1);
    const double cell_m =
        std::min(g.dlat_deg * LonLatGrid::north_m_per_deg(), g.dlon_deg * g.east_m_per_deg(jt));
    const double speed = u_max_mps + forecast.max_speed_mps();
    for (double cap = horizon_s / 2;
         speed * cap >= kMinCapCells * cell_m && static_cast<int>(caps.size()) < kMaxCaps;
         cap /= 2) {
      caps.push_back(cap);
    }
  }
  // One progress from 0 to 1 over all the solves (each as one share: a rough guide).
  const double shares = static_cast<double>(caps.size() + 1);
  auto share = [&](double first) {
    SolverOptions o = solver;
    if (solver.progress) {
      o.progress = [&solver, first, shares](double f) { solver.progress((first + f) / shares); };
    }
    return o;
  };
  auto full = SolveOn(flow, target, u_max_mps, t_start, horizon_s, 0, share(0), stats);
  if (!full.ok()) return full.status();
  ValueMeta meta = full->meta();
  meta.forecast_box = forecast.grid().Box();
  meta.steady_currents = forecast.steady();
  if (caps.empty()) {
    meta.planning_grid = plan->note;
    return full->WithMeta(std::move(meta));
  }
  std::vector<float> values(full->values().begin(), full->values().end());
  int blended = 0;
  for (size_t n = 0; n < caps.size(); ++n) {
    auto inner_plan = ChoosePlanningGrid(forecast, target.lon_deg, target.lat_deg, target.radius_m,
                                         u_max_mps, caps[n], grid);
    if (!inner_plan.ok()) return inner_plan.status();
    // The capped box is a sub-box of the planning grid (same nodes): cut it from the planning
    // flow rather than interpolating the forecast again.
    auto cut = RegridFlow(flow, inner_plan->grid);
    if (!cut.ok()) return cut.status();
    auto inner = SolveOn(*cut, target, u_max_mps, t_start, horizon_s, caps[n],
                         share(static_cast<double>(n + 1)), stats);
    if (!inner.ok()) return inner.status();
    if (BlendCapped(*inner, caps[n], *full, &values)) ++blended;
  }
  meta.planning_grid = absl::StrFormat("%s; TTR below %.0f h from %d nested capped solves",
                                       plan->note, kTrustHigh * caps.front() / 3600, blended);
  std::vector<uint8_t> obstacle(full->obstacle().begin(), full->obstacle().end());
  return ValueFunction(full->grid(), full->times_unix_s(), std::move(values), std::move(obstacle),
                       std::move(meta));
}

}  // namespace hh
