#include "server/tools/local/synth_commands.h"

#include <cmath>
#include <cstdio>

#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "server/ingest/bathy/bathymetry.h"
#include "server/ingest/bathy/coarsen.h"
#include "server/ingest/errors.h"
#include "server/ingest/reader.h"
#include "server/planning/common/time_util.h"
#include "server/sim/synth/forecast_error.h"
#include "server/sim/synth/synth_writer.h"
#include "server/sim/synth/synthetic_ocean.h"
#include "server/tools/common/cli_errors.h"

namespace hh::cli {
int RunSynthOcean(const SynthOceanArgs& a) {
  std::vector<std::string> parts = absl::StrSplit(a.region, ',');
  double r[4];
  if (parts.size() != 4 || !absl::SimpleAtod(parts[0], &r[0]) ||
      !absl::SimpleAtod(parts[1], &r[1]) || !absl::SimpleAtod(parts[2], &r[2]) ||
      !absl::SimpleAtod(parts[3], &r[3])) {
    return Fail(
        absl::InvalidArgumentError("--region expects LON0,LAT0,LON1,LAT1, got '" + a.region + "'"));
  }
  auto start = ParseRfc3339(a.start);
  if (!start.ok()) return Fail(start.status());
  auto format = ParseSynthFormat(a.format);
  if (!format.ok()) return Fail(format.status());
  if (a.out_dir.empty()) return Fail(absl::InvalidArgumentError("--out-dir is required"));
  if (!(a.error_scale >= 0) || !std::isfinite(a.error_scale)) {
    return Fail(absl::InvalidArgumentError(
        absl::StrFormat("--error-scale must be a number >= 0, got %g", a.error_scale)));
  }
  if (!(a.error_free_hours >= 0) || !std::isfinite(a.error_free_hours)) {
    return Fail(absl::InvalidArgumentError(
        absl::StrFormat("--error-free-hours must be a number >= 0, got %g", a.error_free_hours)));
  }
  SyntheticOceanOptions o;
  o.lon0_deg = r[0];
  o.lat0_deg = r[1];
  o.lon1_deg = r[2];
  o.lat1_deg = r[3];
  o.start_unix_s = *start;
  o.days = a.days;
  o.resolution_deg = a.resolution_deg;
  o.seed = a.seed;
  o.error_scale = a.error_scale;
  o.error_free_hours = a.error_free_hours;
  if (!a.bathymetry.empty()) {
    auto grid = SyntheticOceanGrid(o);
    if (!grid.ok()) return Fail(grid.status());
    auto bathy = ReadBathymetry(a.bathymetry);
    if (!bathy.ok()) return Fail(bathy.status());
    auto elevation = CoarsenShallowest(*bathy, *grid);
    if (!elevation.ok()) return Fail(elevation.status());
    o.land_mask = ObstacleMask(*elevation, 0.0);
  }
  auto manifest = WriteSyntheticOcean(o, *format, a.out_dir);
  if (!manifest.ok()) return Fail(manifest.status());
  std::printf("wrote %zu truth files and %zu forecasts (%s layout) to %s; manifest %s\n",
              manifest->truth_files.size(), manifest->forecasts.size(), a.format.c_str(),
              a.out_dir.c_str(), manifest->manifest_path.c_str());
  return 0;
}

int RunForecastError(const ForecastErrorArgs& a) {
  auto truth = ReadForecast(a.truth, ReadOptions{});
  if (!truth.ok()) return Fail(truth.status());
  std::vector<std::vector<LeadStats>> per_forecast;
  for (const std::string& path : a.forecast) {
    auto fc = ReadForecast({path}, ReadOptions{});
    if (!fc.ok()) return Fail(fc.status());
    auto stats = ForecastErrorByLead(truth->flow, fc->flow, fc->issue_unix_s);
    if (!stats.ok()) return Fail(stats.status());
    per_forecast.push_back(*std::move(stats));
  }
  const std::vector<LeadStats> avg = AverageByLead(per_forecast);
  if (a.json) {
    std::vector<std::string> rows;
    for (const LeadStats& s : avg) {
      rows.push_back(absl::StrFormat(
          "{\"lead_h\": %.2f, \"rmse_mps\": %.4f, \"vector_correlation\": %s, \"samples\": %d}",
          s.lead_h, s.rmse_mps,
          std::isfinite(s.vector_correlation) ? absl::StrFormat("%.4f", s.vector_correlation)
                                              : "null",
          s.samples));
    }
    std::printf("{\"forecasts\": %zu, \"by_lead\": [%s]}\n", per_forecast.size(),
                absl::StrJoin(rows, ", ").c_str());
    return 0;
  }
  std::printf("%zu forecasts against %s\n%8s %10s %10s %10s\n", per_forecast.size(),
              absl::StrJoin(a.truth, ",").c_str(), "lead_h", "rmse_mps", "vec_corr", "samples");
  for (const LeadStats& s : avg) {
    std::printf("%8.1f %10.4f %10.4f %10d\n", s.lead_h, s.rmse_mps, s.vector_correlation,
                s.samples);
  }
  return 0;
}

}  // namespace hh::cli
