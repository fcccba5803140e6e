#include "server/sim/eval/fleet_report.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "server/planning/common/proto_json.h"
#include "server/planning/geo/geojson.h"
#include "server/sim/eval/report.h"
#include "storage/fs_util.h"

namespace hh::eval {
namespace {

namespace evalpb = ::hitchhike::eval::v1;
constexpr int kGeoJsonDecimals = 5;

std::string Interval(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return "–";
  return absl::StrFormat("%.1f–%.1f %%", 100 * lo, 100 * hi);
}

std::string MeanSd(double mean, double sd) {
  if (!std::isfinite(mean)) return "–";
  return std::isfinite(sd) ? absl::StrFormat("%.3f ± %.3f", mean, sd)
                           : absl::StrFormat("%.3f", mean);
}

}  // namespace

std::string FleetMarkdownTable(const evalpb::FleetResults& r) {
  const evalpb::FleetRunOptions& o = r.options();
  std::string out = absl::StrFormat(
      "Truth `%s`, forecast `%s`; %d missions of %d vessels, seed %d, first starts %s to %s in "
      "lon %.2f..%.2f lat %.2f..%.2f, >= %.0f km from land, the others %.1f-%.1f km from one "
      "placed before; a common target (radius %.2f deg) at %.0f-%.0f h lead, every start able to "
      "reach it in %.0f-%.0f h on the truth; u_max %.2f m/s, T_timeout %.0f h. R_com %.0f m, "
      "R_coll %.0f m, eps %.0f m, kappa %g, rho %s.\n\n",
      o.truth(), o.forecast(), r.missions(), o.vessels(), o.seed(), o.window_start(),
      o.window_end(), o.lon0_deg(), o.lon1_deg(), o.lat0_deg(), o.lat1_deg(),
      o.min_land_distance_km(), o.spacing_min_m() / 1000, o.spacing_max_m() / 1000,
      o.target_radius_deg(), o.lead_min_hours(), o.lead_max_hours(), o.lead_min_hours(),
      o.t_max_hours(), o.u_max_mps(), o.t_max_hours(), o.r_com_m(), o.r_coll_m(), o.epsilon_m(),
      o.kappa(), !o.has_rho() ? "|u_perf|" : absl::StrFormat("%g", o.rho()));
  if (r.skipped_infeasible() > 0) {
    absl::StrAppend(&out, absl::StrFormat("Missions: %d evaluated, skipped %d infeasible (no "
                                          "fleet could be placed: %s).\n\n",
                                          r.missions(), r.skipped_infeasible(),
                                          absl::StrJoin(r.skipped_missions(), ", ")));
  }
  if (std::isfinite(r.mean_forecast_rmse_mps())) {
    absl::StrAppend(&out, absl::StrFormat("Mean forecast RMSE over the missions (fc-hc): %.3f "
                                          "m/s.\n\n",
                                          r.mean_forecast_rmse_mps()));
  }
  absl::StrAppend(
      &out,
      "| Setting | Coordination | Collisions | 95 % interval | Disconnections | 95 % interval | "
      "Mean IPM | Mean λ2_min | Mean d_min | Vessels arrived | Mean c1 | p vs LISIC (coll., "
      "disc., IPM, λ2_min, d_min) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& s : r.summaries()) {
    const std::string p =
        s.coordination() == "lisic"
            ? "–"
            : absl::StrCat(PValue(s.p_collision_vs_lisic()), ", ",
                           PValue(s.p_disconnection_vs_lisic()), ", ", PValue(s.p_ipm_vs_lisic()),
                           ", ", PValue(s.p_lambda2_min_vs_lisic()), ", ",
                           PValue(s.p_d_min_vs_lisic()));
    const std::string dmin =
        std::isfinite(s.mean_d_min_m())
            ? absl::StrFormat("%.1f km%s", s.mean_d_min_m() / 1000,
                              std::isfinite(s.sd_d_min_m())
                                  ? absl::StrFormat(" ± %.1f", s.sd_d_min_m() / 1000)
                                  : "")
            : "–";
    absl::StrAppend(
        &out, absl::StrFormat("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %.2f | %s |\n",
                              s.setting(), s.coordination(), Pct(s.collision_rate()),
                              Interval(s.collision_ci95_lo(), s.collision_ci95_hi()),
                              Pct(s.disconnection_rate()),
                              Interval(s.disconnection_ci95_lo(), s.disconnection_ci95_hi()),
                              MeanSd(s.mean_ipm(), s.sd_ipm()),
                              MeanSd(s.mean_lambda2_min(), s.sd_lambda2_min()), dmin,
                              Pct(s.vessel_arrival_rate()), s.mean_c1(), p));
  }
  absl::StrAppend(&out,
                  "\nRates are over missions (a mission counts once however many pairs collide "
                  "or steps disconnect); means ± SD over missions. p: one-sided z-tests that the "
                  "rate is higher than LISIC's, two-sided Welch t-tests of the means.\n");
  absl::StrAppend(&out, absl::StrFormat("\n%.2f missions/min on %d threads (%.0f s).\n",
                                        r.missions_per_minute(), r.threads(), r.wall_s()));
  return out;
}

absl::Status WriteFleetReports(const std::string& dir, const evalpb::FleetResults& results,
                               const std::vector<evalpb::FleetMissionRecord>& records) {
  std::string json;
  if (absl::Status s = MessageToJson(results, &json, JsonLayout::kIndented); !s.ok()) return s;
  if (absl::Status s = storage::WriteFileAtomically(dir + "/results.json", json); !s.ok()) return s;
  std::string csv =
      "mission,setting,coordination,collision,disconnected,lambda2_min,ipm,d_min_m,min_pair_m,"
      "arrived,lost,vessels,end_hours,mean_c1,start_time,target_lon_deg,target_lat_deg,"
      "target_radius_m,lead_hours,forecast_rmse_mps\n";
  std::string features;
  for (const auto& rec : records) {
    for (const evalpb::FleetRun& run : rec.runs()) {
      absl::StrAppend(
          &csv,
          absl::StrFormat("%d,%s,%s,%d,%d,%.5f,%.5f,%.1f,%.1f,%d,%d,%d,%.3f,%.4f,%s,%.6f,%.6f,"
                          "%.1f,%.3f,%.5f\n",
                          rec.index(), run.setting(), run.coordination(), run.collision(),
                          run.disconnected(), run.lambda2_min(), run.ipm(), run.d_min_m(),
                          run.min_pair_m(), run.arrived(), run.lost(), run.vessels_size(),
                          run.end_hours(), run.mean_c1(), rec.start_time(), rec.target_lon_deg(),
                          rec.target_lat_deg(), rec.target_radius_m(), rec.lead_hours(),
                          rec.forecast_rmse_mps()));
      for (int k = 0; k < run.vessels_size(); ++k) {
        const evalpb::FleetVesselRun& v = run.vessels(k);
        if (v.lon_deg_size() == 0) continue;
        std::vector<double> lon(v.lon_deg().begin(), v.lon_deg().end());
        std::vector<double> lat(v.lat_deg().begin(), v.lat_deg().end());
        std::vector<std::string> hours;
        for (float h : v.hours()) hours.push_back(absl::StrFormat("%.2f", h));
        absl::StrAppend(
            &features, features.empty() ? "" : ",\n",
            LineStringFeature(
                lon, lat, kGeoJsonDecimals,
                absl::StrFormat("{\"mission\":%d,\"setting\":\"%s\",\"coordination\":\"%s\","
                                "\"vessel\":%d,\"status\":\"%s\",\"hours\":[%s]}",
                                rec.index(), run.setting(), run.coordination(), k, v.status(),
                                absl::StrJoin(hours, ","))));
      }
    }
    absl::StrAppend(&features, features.empty() ? "" : ",\n",
                    absl::StrFormat("{\"type\":\"Feature\",\"geometry\":{\"type\":\"Point\","
                                    "\"coordinates\":%s},\"properties\":{\"mission\":%d,"
                                    "\"target\":true,\"radius_m\":%.1f}}",
                                    GeoJsonPosition(rec.target_lon_deg(), rec.target_lat_deg(),
                                                    kGeoJsonDecimals),
                                    rec.index(), rec.target_radius_m()));
  }
  if (absl::Status s = storage::WriteFileAtomically(dir + "/missions.csv", csv); !s.ok()) return s;
  if (absl::Status s = storage::WriteFileAtomically(dir + "/table.md", FleetMarkdownTable(results));
      !s.ok()) {
    return s;
  }
  return storage::WriteFileAtomically(
      dir + "/tracks.geojson",
      absl::StrCat("{\"type\":\"FeatureCollection\",\"features\":[\n", features, "\n]}\n"));
}

}  // namespace hh::eval
