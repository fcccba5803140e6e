#include "server/sim/eval/report.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/planning/common/proto_json.h"
#include "server/planning/geo/geojson.h"
#include "server/sim/eval/safety_report.h"
#include "storage/fs_util.h"

namespace hh::eval {

std::string Pct(double f) { return std::isfinite(f) ? absl::StrFormat("%.1f %%", 100 * f) : "–"; }

std::string PValue(double p) {
  if (!std::isfinite(p)) return "–";
  return p < 1e-4 ? absl::StrFormat("%.1e", p) : absl::StrFormat("%.4f", p);
}

std::string SuccessInterval(const evalpb::ControllerSummary& c) {
  if (!std::isfinite(c.success_ci95_lo()) || !std::isfinite(c.success_ci95_hi())) return "–";
  return absl::StrFormat("%.1f–%.1f %%", 100 * c.success_ci95_lo(), 100 * c.success_ci95_hi());
}

namespace {

// GeoJSON numbers: plain decimal degrees, 5 decimals (about 1 m).
constexpr int kGeoJsonDecimals = 5;

std::string LineFeature(const evalpb::MissionRecord& rec, const evalpb::ControllerRun& run) {
  std::vector<double> lon, lat;
  std::string hours;
  for (int k = 0; k < run.track_size(); ++k) {
    lon.push_back(run.track(k).lon_deg());
    lat.push_back(run.track(k).lat_deg());
    if (k) hours += ",";
    hours += absl::StrFormat("%.3f", run.track(k).hours());
  }
  return LineStringFeature(
      lon, lat, kGeoJsonDecimals,
      absl::StrFormat("{\"mission\":%d,\"controller\":\"%s\",\"status\":\"%s\","
                      "\"travel_time_hours\":%.3f,\"start_time\":\"%s\",\"hours\":[%s]}",
                      rec.index(), run.controller(), run.status(), run.travel_time_hours(),
                      rec.start_time(), hours));
}

}  // namespace

std::string MarkdownTable(const evalpb::Results& r) {
  if (r.options().kind() == "safety") return SafetyMarkdownTable(r);
  const evalpb::RunOptions& o = r.options();
  std::string out = absl::StrFormat(
      "Truth `%s`%s, forecast `%s`; %d missions, seed %d, starts %s to %s in lon %.2f..%.2f lat "
      "%.2f..%.2f; u_max %.2f m/s, target radius %.2f deg, T_max %.0f h, targets at %.0f-%.0f h "
      "lead.\n\n",
      o.truth(), r.truth_steady() ? " (one time step, held steady)" : "", o.forecast(),
      r.missions(), o.seed(), o.window_start(), o.window_end(), o.lon0_deg(), o.lon1_deg(),
      o.lat0_deg(), o.lat1_deg(), o.u_max_mps(), o.target_radius_deg(), o.t_max_hours(),
      o.lead_min_hours(), o.lead_max_hours());
  if (r.skipped_infeasible() > 0) {
    std::string which;
    for (int i : r.skipped_missions()) absl::StrAppend(&which, which.empty() ? "" : ", ", i);
    absl::StrAppend(&out, absl::StrFormat("Missions: %d evaluated, skipped %d infeasible (no "
                                          "feasible mission in their draws: %s).\n\n",
                                          r.missions(), r.skipped_infeasible(), which));
  }
  absl::StrAppend(&out, absl::StrFormat("Mean forecast RMSE over the missions: %.3f m/s. ",
                                        r.mean_forecast_rmse_mps()));
  std::string leads;
  for (const auto& e : r.forecast_error_by_lead()) {
    const double h = e.lead_hours();
    if (std::fabs(h - std::round(h / 24) * 24) > 1e-6 || h > 120.5) continue;
    absl::StrAppend(
        &leads, leads.empty() ? "" : ", ",
        absl::StrFormat("%.0f h %.3f m/s (rho^2 %.2f)", h, e.rmse_mps(), e.vector_correlation()));
  }
  if (!leads.empty()) absl::StrAppend(&out, "Forecast error by lead: ", leads, ".");
  absl::StrAppend(
      &out,
      "\n\n| Controller | Success | 95 % interval | Stranded | Timeout | Out of domain | "
      "rho mean (median, p90) | Mean min distance | p vs naive |\n|---|---|---|---|---|"
      "---|---|---|---|\n");
  for (const auto& c : r.controllers()) {
    const std::string rho = c.rho_count() > 0
                                ? absl::StrFormat("%.3f (%.3f, %.3f), n=%d", c.rho_mean(),
                                                  c.rho_median(), c.rho_p90(), c.rho_count())
                                : "–";
    const std::string distance =
        std::isfinite(c.mean_min_distance_m())
            ? absl::StrFormat("%.1f km (%.3f deg)", c.mean_min_distance_m() / 1000,
                              c.mean_min_distance_deg())
            : "–";  // no mission evaluated
    absl::StrAppend(
        &out, absl::StrFormat("| %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", c.controller(),
                              Pct(c.success_rate()), SuccessInterval(c), Pct(c.stranding_rate()),
                              Pct(c.timeout_rate()), Pct(c.out_of_domain_rate()), rho, distance,
                              PValue(c.p_value_vs_naive())));
  }
  const evalpb::HindsightConsistency& h = r.hindsight_consistency();
  absl::StrAppend(
      &out, absl::StrFormat(
                "\nBest in hindsight (truth solve, target >= %g cells): TTR / arrival median %.3f, "
                "p90 %.3f (min %.3f, max %.3f); TTR / lead median %.3f, max %.3f",
                o.hindsight_min_target_cells(), h.ttr_over_arrival_median(),
                h.ttr_over_arrival_p90(), h.ttr_over_arrival_min(), h.ttr_over_arrival_max(),
                h.ttr_over_lead_median(), h.ttr_over_lead_max()));
  if (std::isfinite(h.naive_faster_fraction())) {
    absl::StrAppend(&out,
                    absl::StrFormat("; naive more than 2 %% faster in %d missions (%s)",
                                    h.naive_faster_missions(), Pct(h.naive_faster_fraction())));
  }
  absl::StrAppend(&out, ".\n");
  const evalpb::LeadDistribution& l = r.leads();
  if (l.missions() > 0) {
    absl::StrAppend(
        &out, absl::StrFormat("\nLeads (targets drawn %s): median %.1f h, p10 %.1f, p90 %.1f "
                              "(min %.1f, max %.1f).\n",
                              o.mission_draw() == "paths"
                                  ? "from constant-control paths"
                                  : "from the forward reachable set, at their earliest arrival",
                              l.median_hours(), l.p10_hours(), l.p90_hours(), l.min_hours(),
                              l.max_hours()));
  }
  absl::StrAppend(&out, absl::StrFormat("\n%.1f missions/min on %d threads (%.0f s).\n",
                                        r.missions_per_minute(), r.threads(), r.wall_s()));
  return out;
}

absl::Status WriteReports(const std::string& dir, const evalpb::Results& results,
                          const std::vector<evalpb::MissionRecord>& records) {
  std::string json;
  if (absl::Status s = MessageToJson(results, &json, JsonLayout::kIndented); !s.ok()) return s;
  if (absl::Status s = storage::WriteFileAtomically(dir + "/results.json", json); !s.ok()) return s;

  std::string csv =
      "mission,controller,status,travel_time_hours,rho,min_distance_m,min_distance_deg,"
      "forecasts_seen,forecast_rmse_mps,start_time,start_lon_deg,start_lat_deg,target_lon_deg,"
      "target_lat_deg,target_radius_m,hindsight_ttr_hours,lead_hours";
  const bool safety = results.options().kind() == "safety";
  absl::StrAppend(&csv, safety ? ",risk_probability,risk_ci95_lo,risk_ci95_hi,"
                                 "risk_stranded_within_horizon\n"
                               : "\n");
  std::string features;
  for (const auto& rec : records) {
    auto row = [&](const evalpb::ControllerRun& run) {
      const bool both = run.status() == "success" && rec.hindsight().status() == "success";
      const std::string rho = both
                                  ? absl::StrFormat("%.5f", run.travel_time_hours() /
                                                                rec.hindsight().travel_time_hours())
                                  : "";
      absl::StrAppend(
          &csv, absl::StrFormat(
                    "%d,%s,%s,%.4f,%s,%.1f,%.6f,%d,%.5f,%s,%.6f,%.6f,%.6f,%.6f,%.1f,"
                    "%.4f,%.4f\n",
                    rec.index(), run.controller(), run.status(), run.travel_time_hours(), rho,
                    run.min_distance_m(), run.min_distance_m() / 111194.93, run.forecasts_seen(),
                    rec.forecast_rmse_mps(), rec.start_time(), rec.start_lon_deg(),
                    rec.start_lat_deg(), rec.target_lon_deg(), rec.target_lat_deg(),
                    rec.target_radius_m(), rec.hindsight_ttr_hours(), rec.lead_hours()));
      if (safety) {
        csv.pop_back();  // the row's newline
        absl::StrAppend(
            &csv, run.has_risk() ? absl::StrFormat(",%.5f,%.5f,%.5f,%d\n", run.risk().probability(),
                                                   run.risk().probability_ci95_lo(),
                                                   run.risk().probability_ci95_hi(),
                                                   run.risk().stranded_within_horizon() ? 1 : 0)
                                 : std::string(",,,,\n"));
      }
      absl::StrAppend(&features, features.empty() ? "" : ",\n", LineFeature(rec, run));
    };
    row(rec.hindsight());
    for (const auto& run : rec.runs()) row(run);
    absl::StrAppend(&features, ",\n",
                    absl::StrFormat("{\"type\":\"Feature\",\"geometry\":{\"type\":\"Point\","
                                    "\"coordinates\":%s},\"properties\":{\"mission\":%d,"
                                    "\"target\":true,\"radius_m\":%.1f}}",
                                    GeoJsonPosition(rec.target_lon_deg(), rec.target_lat_deg(),
                                                    kGeoJsonDecimals),
                                    rec.index(), rec.target_radius_m()));
  }
  if (absl::Status s = storage::WriteFileAtomically(dir + "/missions.csv", csv); !s.ok()) return s;
  if (absl::Status s = storage::WriteFileAtomically(dir + "/table.md", MarkdownTable(results));
      !s.ok()) {
    return s;
  }
  return storage::WriteFileAtomically(
      dir + "/tracks.geojson",
      absl::StrCat("{\"type\":\"FeatureCollection\",\"features\":[\n", features, "\n]}\n"));
}

}  // namespace hh::eval
