#include "server/sim/eval/safety_report.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/sim/eval/report.h"

namespace hh::eval {
namespace {

namespace evalpb = ::hitchhike::eval::v1;

std::string Interval(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return "–";
  return absl::StrFormat("%.1f–%.1f %%", 100 * lo, 100 * hi);
}

std::string Num(double x, int decimals = 3) {
  return std::isfinite(x) ? absl::StrFormat("%.*f", decimals, x) : "–";
}

}  // namespace

std::string SafetyMarkdownTable(const evalpb::Results& r) {
  const evalpb::RunOptions& o = r.options();
  std::string out = absl::StrFormat(
      "Stranding benchmark. Truth `%s`%s, forecast `%s`; obstacles: land and water shallower "
      "than %g m (`%s`). %d missions, seed %d, starts %s to %s; targets %g-%g deg from obstacles "
      "and starts in lon %.2f..%.2f lat %.2f..%.2f, starts %.0f-%.0f h out on the true backward "
      "reachable tube; u_max %.2f m/s, target radius %.2f deg, T_max %.0f h; escape below %g "
      "km.\n\n",
      o.truth(), r.truth_steady() ? " (one time step, held steady)" : "", o.forecast(),
      o.obstacles_min_depth_m(), o.bathymetry(), r.missions(), o.seed(), o.window_start(),
      o.window_end(), o.target_obstacle_min_deg(), o.target_obstacle_max_deg(), o.lon0_deg(),
      o.lon1_deg(), o.lat0_deg(), o.lat1_deg(), o.lead_min_hours(), o.lead_max_hours(),
      o.u_max_mps(), o.target_radius_deg(), o.t_max_hours(), o.escape_distance_km());
  if (r.skipped_infeasible() > 0) {
    absl::StrAppend(&out, absl::StrFormat("Missions: %d evaluated, skipped %d infeasible (no "
                                          "feasible mission in their draws).\n\n",
                                          r.missions(), r.skipped_infeasible()));
  }
  absl::StrAppend(&out, absl::StrFormat("Mean forecast RMSE over the missions: %.3f m/s.\n\n",
                                        r.mean_forecast_rmse_mps()));
  std::string baseline;
  for (const auto& c : r.controllers()) {
    if (!c.baseline().empty()) baseline = c.baseline();
  }
  absl::StrAppend(
      &out, absl::StrFormat("| Controller | Stranded | 95 %% interval | Success | 95 %% interval "
                            "| Timeout | Out of domain | rho median (p90), n | p stranding < %s "
                            "| p success > %s |\n|---|---|---|---|---|---|---|---|---|---|\n",
                            baseline, baseline));
  for (const auto& c : r.controllers()) {
    const std::string rho = c.rho_count() > 0 ? absl::StrFormat("%.3f (%.3f), %d", c.rho_median(),
                                                                c.rho_p90(), c.rho_count())
                                              : "–";
    absl::StrAppend(
        &out, absl::StrFormat("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n",
                              c.controller(), Pct(c.stranding_rate()),
                              Interval(c.stranding_ci95_lo(), c.stranding_ci95_hi()),
                              Pct(c.success_rate()), SuccessInterval(c), Pct(c.timeout_rate()),
                              Pct(c.out_of_domain_rate()), rho, PValue(c.p_stranding_vs_baseline()),
                              PValue(c.p_success_vs_baseline())));
  }
  absl::StrAppend(
      &out,
      absl::StrFormat(
          "\nStranding-risk query at each start (%d members, %g h, Fourier-mode errors at %g m/s): "
          "predicted probability against the truth run stranding within %g h, every (mission, "
          "controller) pair.\n\n| p bin | Count | Mean predicted | Stranded | Observed | 95 %% "
          "interval |\n|---|---|---|---|---|---|\n",
          o.risk_members(), o.risk_horizon_hours(), o.risk_error_rmse_mps(),
          o.risk_horizon_hours()));
  for (const auto& b : r.reliability()) {
    absl::StrAppend(
        &out, absl::StrFormat("| %.1f–%.1f | %d | %s | %d | %s | %s |\n", b.lo(), b.hi(), b.count(),
                              Num(b.mean_predicted()), b.stranded(), Num(b.observed_frequency()),
                              Interval(b.observed_ci95_lo(), b.observed_ci95_hi())));
  }
  absl::StrAppend(
      &out,
      "\n| Controller | Pairs | Mean predicted | Observed | Brier |\n|---|---|---|---|---|\n");
  for (const auto& p : r.reliability_by_controller()) {
    absl::StrAppend(&out, absl::StrFormat("| %s | %d | %s | %s | %s |\n", p.controller(), p.count(),
                                          Num(p.mean_predicted()), Num(p.observed_frequency()),
                                          Num(p.brier_score(), 4)));
  }
  const evalpb::LeadDistribution& l = r.leads();
  if (l.missions() > 0) {
    absl::StrAppend(&out, absl::StrFormat("\nLeads (best in hindsight's TTR at the start): median "
                                          "%.1f h, p10 %.1f, p90 %.1f (min %.1f, max %.1f).\n",
                                          l.median_hours(), l.p10_hours(), l.p90_hours(),
                                          l.min_hours(), l.max_hours()));
  }
  absl::StrAppend(&out, absl::StrFormat("\n%.1f missions/min on %d threads (%.0f s).\n",
                                        r.missions_per_minute(), r.threads(), r.wall_s()));
  return out;
}

}  // namespace hh::eval
