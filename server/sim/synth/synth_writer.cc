#include "server/sim/synth/synth_writer.h"

#include <netcdf.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <system_error>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/time.h"
#include "server/planning/common/time_util.h"

namespace hh {
namespace {

constexpr float kHycomFill = 1.26765e30f;
constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
constexpr double kUnix2000 = 946684800.0;   // 2000-01-01T00:00:00Z
constexpr double kUnix1950 = -631152000.0;  // 1950-01-01T00:00:00Z

#define NC_TRY(expr)                                                                    \
  do {                                                                                  \
    const int nc_rc_ = (expr);                                                          \
    if (nc_rc_ != NC_NOERR) {                                                           \
      return absl::InternalError(                                                       \
          absl::StrCat("cannot write ", path, ": ", #expr, ": ", nc_strerror(nc_rc_))); \
    }                                                                                   \
  } while (0)

int PutText(int ncid, int varid, const char* name, const std::string& value) {
  return nc_put_att_text(ncid, varid, name, value.size(), value.c_str());
}

std::string Ymd(double unix_s, const char* fmt) {
  return absl::FormatTime(fmt, absl::FromUnixSeconds(static_cast<int64_t>(std::llround(unix_s))),
                          absl::UTCTimeZone());
}

// "00z01jan2024" as GrADS writes it.
std::string GradsTime(double unix_s) { return absl::AsciiStrToLower(Ymd(unix_s, "%Hz%d%b%Y")); }

struct Slab {
  std::vector<float> lat, lon;
  int nt = 0;
};

Slab Coords(const FlowField& flow, int k0, int k1) {
  const LonLatGrid& g = flow.grid();
  Slab s;
  for (int j = 0; j < g.nlat; ++j) s.lat.push_back(static_cast<float>(g.lat_deg(j)));
  for (int i = 0; i < g.nlon; ++i) s.lon.push_back(static_cast<float>(g.lon_deg(i)));
  s.nt = k1 - k0;
  return s;
}

// One time slice with land replaced by `fill`.
std::vector<float> FilledSlice(const FlowField& flow, int k, int comp, float fill) {
  const size_t n = flow.grid().size();
  const float* src = comp == 0 ? flow.u_slice(k) : flow.v_slice(k);
  std::vector<float> out(src, src + n);
  const std::vector<uint8_t>& land = flow.land_mask();
  for (size_t q = 0; q < n; ++q) {
    if (land[q]) out[q] = fill;
  }
  return out;
}

absl::Status WriteHycom(const FlowField& flow, int k0, int k1, const std::string& path,
                        const std::string& title) {
  const LonLatGrid& g = flow.grid();
  const Slab s = Coords(flow, k0, k1);
  int ncid = -1;
  NC_TRY(nc_create(path.c_str(), NC_CLOBBER | NC_64BIT_OFFSET, &ncid));
  struct Closer {
    int id;
    ~Closer() { nc_close(id); }
  } closer{ncid};
  int d_lon, d_lat, d_depth, d_time;
  NC_TRY(nc_def_dim(ncid, "lon", g.nlon, &d_lon));
  NC_TRY(nc_def_dim(ncid, "lat", g.nlat, &d_lat));
  NC_TRY(nc_def_dim(ncid, "depth", 1, &d_depth));
  NC_TRY(nc_def_dim(ncid, "time", NC_UNLIMITED, &d_time));
  int v_time, v_depth, v_lat, v_lon, v_u, v_v;
  NC_TRY(nc_def_var(ncid, "time", NC_DOUBLE, 1, &d_time, &v_time));
  const std::vector<double>& times = flow.times_unix_s();
  const double step_h = s.nt > 1 ? (times[k0 + 1] - times[k0]) / 3600.0 : 3.0;
  NC_TRY(PutText(ncid, v_time, "minimum", GradsTime(times[k0])));
  NC_TRY(PutText(ncid, v_time, "grads_dim", "t"));
  NC_TRY(PutText(ncid, v_time, "maximum", GradsTime(times[k1 - 1])));
  NC_TRY(PutText(ncid, v_time, "long_name", "time"));
  NC_TRY(PutText(ncid, v_time, "grads_step", absl::StrFormat("%dhr", std::lround(step_h))));
  NC_TRY(PutText(ncid, v_time, "grads_min", GradsTime(times[k0])));
  NC_TRY(PutText(ncid, v_time, "units", "hours since 2000-01-01 00:00:00"));
  NC_TRY(PutText(ncid, v_time, "grads_mapping", "linear"));
  NC_TRY(PutText(ncid, v_time, "grads_size", absl::StrCat(s.nt)));
  const float resolution_days = static_cast<float>(step_h / 24.0);
  NC_TRY(nc_put_att_float(ncid, v_time, "resolution", NC_FLOAT, 1, &resolution_days));
  NC_TRY(nc_def_var(ncid, "depth", NC_DOUBLE, 1, &d_depth, &v_depth));
  NC_TRY(PutText(ncid, v_depth, "units", "meters"));
  NC_TRY(PutText(ncid, v_depth, "long_name", "depth"));
  NC_TRY(PutText(ncid, v_depth, "positive", "down"));
  NC_TRY(nc_def_var(ncid, "lon", NC_FLOAT, 1, &d_lon, &v_lon));
  NC_TRY(nc_def_var(ncid, "lat", NC_FLOAT, 1, &d_lat, &v_lat));
  const int dims[4] = {d_time, d_depth, d_lat, d_lon};
  const char* names[2] = {"water_u", "water_v"};
  const char* long_names[2] = {"eastward_sea_water_velocity (m/s) ",
                               "northward_sea_water_velocity (m/s) "};
  const char* std_names[2] = {"eastward_sea_water_velocity", "northward_sea_water_velocity"};
  int* ids[2] = {&v_u, &v_v};
  for (int c = 0; c < 2; ++c) {
    NC_TRY(nc_def_var(ncid, names[c], NC_FLOAT, 4, dims, ids[c]));
    NC_TRY(nc_put_att_float(ncid, *ids[c], "_FillValue", NC_FLOAT, 1, &kHycomFill));
    NC_TRY(nc_put_att_float(ncid, *ids[c], "missing_value", NC_FLOAT, 1, &kHycomFill));
    NC_TRY(PutText(ncid, *ids[c], "long_name", long_names[c]));
    NC_TRY(PutText(ncid, *ids[c], "standard_name", std_names[c]));
  }
  NC_TRY(PutText(ncid, NC_GLOBAL, "grid_type", "regular"));
  NC_TRY(PutText(ncid, NC_GLOBAL, "title", title));
  NC_TRY(nc_enddef(ncid));

  const double depth0 = 0;
  NC_TRY(nc_put_var_double(ncid, v_depth, &depth0));
  NC_TRY(nc_put_var_float(ncid, v_lon, s.lon.data()));
  NC_TRY(nc_put_var_float(ncid, v_lat, s.lat.data()));
  for (int k = k0; k < k1; ++k) {
    const size_t kk = static_cast<size_t>(k - k0);
    const double hours = (times[k] - kUnix2000) / 3600.0;
    NC_TRY(nc_put_var1_double(ncid, v_time, &kk, &hours));
    const size_t start[4] = {kk, 0, 0, 0};
    const size_t count[4] = {1, 1, static_cast<size_t>(g.nlat), static_cast<size_t>(g.nlon)};
    for (int c = 0; c < 2; ++c) {
      const std::vector<float> slice = FilledSlice(flow, k, c, kHycomFill);
      NC_TRY(nc_put_vara_float(ncid, *ids[c], start, count, slice.data()));
    }
  }
  return absl::OkStatus();
}

absl::Status WriteCmems(const FlowField& flow, int k0, int k1, const std::string& path,
                        const std::string& title) {
  const LonLatGrid& g = flow.grid();
  const Slab s = Coords(flow, k0, k1);
  int ncid = -1;
  NC_TRY(nc_create(path.c_str(), NC_CLOBBER | NC_NETCDF4, &ncid));
  struct Closer {
    int id;
    ~Closer() { nc_close(id); }
  } closer{ncid};
  int d_lat, d_lon, d_time;
  NC_TRY(nc_def_dim(ncid, "latitude", g.nlat, &d_lat));
  NC_TRY(nc_def_dim(ncid, "longitude", g.nlon, &d_lon));
  NC_TRY(nc_def_dim(ncid, "time", s.nt, &d_time));
  int v_depth, v_lat, v_lon, v_time, v_u, v_v;
  NC_TRY(nc_def_var(ncid, "depth", NC_FLOAT, 0, nullptr, &v_depth));
  NC_TRY(nc_put_att_float(ncid, v_depth, "_FillValue", NC_FLOAT, 1, &kNanF));
  NC_TRY(PutText(ncid, v_depth, "standard_name", "depth"));
  NC_TRY(PutText(ncid, v_depth, "positive", "down"));
  NC_TRY(PutText(ncid, v_depth, "unit_long", "Meters"));
  NC_TRY(PutText(ncid, v_depth, "axis", "Z"));
  NC_TRY(PutText(ncid, v_depth, "long_name", "Depth"));
  NC_TRY(PutText(ncid, v_depth, "units", "m"));
  struct Axis {
    const char* name;
    int dim;
    int* var;
    const char* std_name;
    const char* unit_long;
    const char* axis;
    const char* long_name;
    const char* units;
  };
  const Axis axes[2] = {
      {"latitude", d_lat, &v_lat, "latitude", "Degrees North", "Y", "Latitude", "degrees_north"},
      {"longitude", d_lon, &v_lon, "longitude", "Degrees East", "X", "Longitude", "degrees_east"}};
  for (const Axis& a : axes) {
    NC_TRY(nc_def_var(ncid, a.name, NC_FLOAT, 1, &a.dim, a.var));
    NC_TRY(nc_put_att_float(ncid, *a.var, "_FillValue", NC_FLOAT, 1, &kNanF));
    NC_TRY(PutText(ncid, *a.var, "standard_name", a.std_name));
    NC_TRY(PutText(ncid, *a.var, "unit_long", a.unit_long));
    NC_TRY(PutText(ncid, *a.var, "axis", a.axis));
    NC_TRY(PutText(ncid, *a.var, "long_name", a.long_name));
    NC_TRY(PutText(ncid, *a.var, "units", a.units));
  }
  NC_TRY(nc_def_var(ncid, "time", NC_INT64, 1, &d_time, &v_time));
  NC_TRY(PutText(ncid, v_time, "unit_long", "Hours Since 1950-01-01"));
  NC_TRY(PutText(ncid, v_time, "long_name", "Time"));
  NC_TRY(PutText(ncid, v_time, "standard_name", "time"));
  NC_TRY(PutText(ncid, v_time, "axis", "T"));
  NC_TRY(PutText(ncid, v_time, "units", "hours since 1950-01-01 00:00:00"));
  NC_TRY(PutText(ncid, v_time, "calendar", "proleptic_gregorian"));
  const int dims[3] = {d_time, d_lat, d_lon};
  const size_t chunks[3] = {1, static_cast<size_t>(g.nlat), static_cast<size_t>(g.nlon)};
  const char* names[2] = {"uo", "vo"};
  const char* long_names[2] = {"Eastward velocity", "Northward velocity"};
  const char* std_names[2] = {"eastward_sea_water_velocity", "northward_sea_water_velocity"};
  const double valid_max = 5, valid_min = -5;
  int* ids[2] = {&v_u, &v_v};
  for (int c = 0; c < 2; ++c) {
    NC_TRY(nc_def_var(ncid, names[c], NC_FLOAT, 3, dims, ids[c]));
    NC_TRY(nc_def_var_chunking(ncid, *ids[c], NC_CHUNKED, chunks));
    NC_TRY(nc_def_var_deflate(ncid, *ids[c], 1, 1, 1));
    NC_TRY(nc_def_var_fill(ncid, *ids[c], 0, &kNanF));
    NC_TRY(PutText(ncid, *ids[c], "cell_methods", "area: mean"));
    NC_TRY(PutText(ncid, *ids[c], "long_name", long_names[c]));
    NC_TRY(PutText(ncid, *ids[c], "standard_name", std_names[c]));
    NC_TRY(PutText(ncid, *ids[c], "unit_long", "Meters per second"));
    NC_TRY(PutText(ncid, *ids[c], "units", "m s-1"));
    NC_TRY(nc_put_att_double(ncid, *ids[c], "valid_max", NC_DOUBLE, 1, &valid_max));
    NC_TRY(nc_put_att_double(ncid, *ids[c], "valid_min", NC_DOUBLE, 1, &valid_min));
    NC_TRY(PutText(ncid, *ids[c], "coordinates", "depth"));
  }
  NC_TRY(PutText(ncid, NC_GLOBAL, "Conventions", "CF-1.8"));
  NC_TRY(PutText(ncid, NC_GLOBAL, "title", title));
  NC_TRY(PutText(ncid, NC_GLOBAL, "source", "Hitchhike synthetic ocean (CMEMS-like layout)"));
  NC_TRY(nc_enddef(ncid));

  const float depth0 = 0.494025f;
  NC_TRY(nc_put_var_float(ncid, v_depth, &depth0));
  NC_TRY(nc_put_var_float(ncid, v_lat, s.lat.data()));
  NC_TRY(nc_put_var_float(ncid, v_lon, s.lon.data()));
  const std::vector<double>& times = flow.times_unix_s();
  std::vector<long long> hours;
  for (int k = k0; k < k1; ++k) hours.push_back(std::llround((times[k] - kUnix1950) / 3600.0));
  NC_TRY(nc_put_var_longlong(ncid, v_time, hours.data()));
  for (int k = k0; k < k1; ++k) {
    const size_t start[3] = {static_cast<size_t>(k - k0), 0, 0};
    const size_t count[3] = {1, static_cast<size_t>(g.nlat), static_cast<size_t>(g.nlon)};
    for (int c = 0; c < 2; ++c) {
      const std::vector<float> slice = FilledSlice(flow, k, c, kNanF);
      NC_TRY(nc_put_vara_float(ncid, *ids[c], start, count, slice.data()));
    }
  }
  return absl::OkStatus();
}

std::string JsonString(const std::string& s) { return absl::StrCat("\"", s, "\""); }

}  // namespace

absl::StatusOr<SynthFormat> ParseSynthFormat(std::string_view name) {
  const std::string lower = absl::AsciiStrToLower(std::string(name));
  if (lower == "hycom") return SynthFormat::kHycom;
  if (lower == "cmems") return SynthFormat::kCmems;
  return absl::InvalidArgumentError(absl::StrCat("unknown synthetic ocean format '",
                                                 std::string(name), "' (use hycom or cmems)"));
}

absl::Status WriteProviderFile(const FlowField& flow, int k0, int k1, SynthFormat format,
                               const std::string& path, const std::string& title) {
  if (k0 < 0 || k1 > flow.num_times() || k0 >= k1) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "cannot write %s: bad time range [%d, %d) of %d", path, k0, k1, flow.num_times()));
  }
  absl::Status s = format == SynthFormat::kHycom ? WriteHycom(flow, k0, k1, path, title)
                                                 : WriteCmems(flow, k0, k1, path, title);
  if (!s.ok()) std::remove(path.c_str());
  return s;
}

absl::StatusOr<SynthManifest> WriteSyntheticOcean(const SyntheticOceanOptions& options,
                                                  SynthFormat format, const std::string& out_dir) {
  namespace fs = std::filesystem;
  const std::string prefix = format == SynthFormat::kHycom ? "rtofs_synth" : "cmems_synth";
  const std::string fmt_name = format == SynthFormat::kHycom ? "hycom" : "cmems";
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "truth", ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot create ", out_dir, ": ", ec.message()));

  SynthManifest manifest;
  absl::StatusOr<FlowField> truth = SynthesizeTruth(options);
  if (!truth.ok()) return truth.status();
  const int per_day = 24 / options.output_step_hours;
  for (int d = 0; d < options.days; ++d) {
    const double day_s = options.start_unix_s + d * 86400.0;
    const std::string rel = absl::StrCat("truth/", prefix, "_truth_", Ymd(day_s, "%Y%m%d"), ".nc");
    const std::string title = absl::StrFormat("Hitchhike synthetic ocean truth, seed %d, %s",
                                              options.seed, FormatRfc3339(day_s));
    if (absl::Status s = WriteProviderFile(*truth, d * per_day, (d + 1) * per_day, format,
                                           (fs::path(out_dir) / rel).string(), title);
        !s.ok()) {
      return s;
    }
    manifest.truth_files.push_back(rel);
  }
  for (int d = 0; d < options.days; ++d) {
    absl::StatusOr<FlowField> fc = SynthesizeForecast(options, d);
    if (!fc.ok()) return fc.status();
    const double issue = fc->times_unix_s().front();
    const std::string ymd = Ymd(issue, "%Y%m%d");
    fs::create_directories(fs::path(out_dir) / "forecasts" / ymd, ec);
    if (ec) {
      return absl::InternalError(
          absl::StrCat("cannot create forecast directory in ", out_dir, ": ", ec.message()));
    }
    const std::string rel = absl::StrFormat("forecasts/%s/%s_fc_%s_000-%03dh.nc", ymd, prefix, ymd,
                                            options.forecast_horizon_days * 24);
    const std::string title =
        absl::StrFormat("Hitchhike synthetic ocean forecast, seed %d, issued %s", options.seed,
                        FormatRfc3339(issue));
    if (absl::Status s = WriteProviderFile(*fc, 0, fc->num_times(), format,
                                           (fs::path(out_dir) / rel).string(), title);
        !s.ok()) {
      return s;
    }
    manifest.forecasts.push_back({issue, {rel}});
  }

  absl::StatusOr<double> normalisation = ForecastErrorNormalisation(options);
  if (!normalisation.ok()) return normalisation.status();

  // manifest.json: deterministic, no wall-clock times.
  std::vector<std::string> truth_json, fc_json;
  for (const std::string& f : manifest.truth_files) truth_json.push_back(JsonString(f));
  for (const SynthForecastFiles& f : manifest.forecasts) {
    std::vector<std::string> files;
    for (const std::string& p : f.files) files.push_back(JsonString(p));
    fc_json.push_back(absl::StrCat("    {\"issue\": ", JsonString(FormatRfc3339(f.issue_unix_s)),
                                   ", \"files\": [", absl::StrJoin(files, ", "), "]}"));
  }
  const std::string text = absl::StrCat(
      "{\n  \"format\": ", JsonString(fmt_name), ",\n  \"seed\": ", options.seed,
      ",\n  \"region\": {\"lon0\": ", options.lon0_deg, ", \"lat0\": ", options.lat0_deg,
      ", \"lon1\": ", options.lon1_deg, ", \"lat1\": ", options.lat1_deg,
      "},\n  \"resolution_deg\": ", options.resolution_deg,
      ",\n  \"start\": ", JsonString(FormatRfc3339(options.start_unix_s)),
      ",\n  \"days\": ", options.days, ",\n  \"step_hours\": ", options.output_step_hours,
      ",\n  \"forecast_horizon_days\": ", options.forecast_horizon_days,
      ",\n  \"error_scale\": ", options.error_scale,
      ",\n  \"error_normalisation\": ", absl::StrFormat("%.6g", *normalisation),
      ",\n  \"error_free_hours\": ", options.error_free_hours, ",\n  \"truth\": [\n    ",
      absl::StrJoin(truth_json, ",\n    "), "\n  ],\n  \"forecasts\": [\n",
      absl::StrJoin(fc_json, ",\n"), "\n  ]\n}\n");
  manifest.manifest_path = (fs::path(out_dir) / "manifest.json").string();
  std::ofstream out(manifest.manifest_path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) return absl::InternalError(absl::StrCat("cannot write ", manifest.manifest_path));
  return manifest;
}

}  // namespace hh
