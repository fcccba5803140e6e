#include "server/planning/hj/forward_reach.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_format.h"
#include "server/planning/flow/planning_grid.h"

namespace hh {

absl::StatusOr<FlowField> TimeReversedFlow(const FlowField& flow, double t0, double t1) {
  if (!(t1 > t0)) return absl::InvalidArgumentError("TimeReversedFlow needs t1 > t0");
  const std::vector<double>& times = flow.times_unix_s();
  const int n = flow.num_times();
  int k_lo = 0, k_hi = n - 1;
  if (n > 1) {
    if (!flow.CoversTime(t0) || !flow.CoversTime(t1)) {
      return absl::FailedPreconditionError(
          absl::StrFormat("the flow covers %.0f..%.0f (unix s), not the forward horizon %.0f..%.0f",
                          times.front(), times.back(), t0, t1));
    }
    while (k_lo + 1 < n && times[k_lo + 1] <= t0) ++k_lo;
    while (k_hi - 1 >= 0 && times[k_hi - 1] >= t1) --k_hi;
  }
  const size_t cells = flow.grid().size();
  const int m = n > 1 ? k_hi - k_lo + 1 : 1;
  std::vector<double> rtimes(m);
  std::vector<float> u(cells * m), v(cells * m);
  const std::vector<uint8_t>& land = flow.land_mask();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int q = 0; q < m; ++q) {
    const int k = n > 1 ? k_hi - q : 0;  // reversed order
    rtimes[q] = n > 1 ? t0 + t1 - times[k] : times[0];
    const float* su = flow.u_slice(k);
    const float* sv = flow.v_slice(k);
    float* du = u.data() + q * cells;
    float* dv = v.data() + q * cells;
    for (size_t c = 0; c < cells; ++c) {
      du[c] = land[c] ? nan : -su[c];
      dv[c] = land[c] ? nan : -sv[c];
    }
  }
  return FlowField::Create(flow.grid(), std::move(rtimes), std::move(u), std::move(v),
                           flow.source_id() + " (time-reversed)");
}

absl::StatusOr<ForwardArrival> ForwardReach(const FlowField& flow, const TargetDisk& start,
                                            double u_max_mps, double t0, double horizon_s,
                                            const SolverOptions& solver,
                                            const PlanningGridOptions& grid) {
  const double t_f = t0 + horizon_s;
  auto reversed = TimeReversedFlow(flow, t0, t_f);
  if (!reversed.ok()) return reversed.status();
  auto pf = PlanningFlowFor(*reversed, start.lon_deg, start.lat_deg, start.radius_m, u_max_mps,
                            horizon_s, grid);
  if (!pf.ok()) return pf.status();
  auto p = MakeFixedTimeReachProblem(pf->flow, start, u_max_mps, t0, horizon_s);
  if (!p.ok()) return p.status();
  auto vf = SolveBackward(*p, pf->flow, solver);
  if (!vf.ok()) return vf.status();
  ForwardArrival out;
  out.grid = vf->grid();
  out.obstacle.assign(vf->obstacle().begin(), vf->obstacle().end());
  const size_t cells = out.grid.size();
  out.arrival_s.assign(cells, std::numeric_limits<double>::quiet_NaN());
  const std::vector<double>& s = vf->times_unix_s();
  const int n = vf->num_slices();
  for (size_t c = 0; c < cells; ++c) {
    if (out.obstacle[c]) continue;
    // The latest output time s at which (y, s) is in the start disk at t_f, refined to J's zero
    // between it and the next slice: the earliest forward arrival is t_f - s.
    for (int k = n - 1; k >= 0; --k) {
      const double j = vf->slice(k)[c];
      if (!(j <= 0)) continue;
      double s_star = s[k];
      if (k + 1 < n) {
        const double j1 = vf->slice(k + 1)[c];  // > 0
        s_star = s[k] + (s[k + 1] - s[k]) * (0 - j) / (j1 - j);
      }
      out.arrival_s[c] = std::max(0.0, t_f - s_star);
      break;
    }
  }
  return out;
}

}  // namespace hh
