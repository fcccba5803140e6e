#include "server/ingest/netcdf/netcdf_value.h"

#include <netcdf.h>

#include <cmath>
#include <exception>
#include <limits>
#include <netcdf>
#include <new>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/ingest/netcdf/netcdf_util.h"
#include "server/planning/common/time_util.h"

namespace hh {
namespace {

using netcdf_util::FirstNumAtt;
using netcdf_util::NcCloser;
using netcdf_util::NumAtt;
using netcdf_util::OpenForRead;
using netcdf_util::PutCoordVars;
using netcdf_util::TextAtt;
using netcdf_util::WriteViaTempFile;

constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
constexpr float kInfF = std::numeric_limits<float>::infinity();

// Checks that `name` is a variable of exactly the dimensions `dims`.
absl::StatusOr<int> FindVar(int ncid, const std::string& path, const char* name,
                            const std::vector<int>& dims, const char* dims_text) {
  int varid = -1;
  if (nc_inq_varid(ncid, name, &varid) != NC_NOERR) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": not a value file (no '", name, "' variable)"));
  }
  int ndims = 0;
  nc_inq_varndims(ncid, varid, &ndims);
  std::vector<int> got(ndims);
  nc_inq_vardimid(ncid, varid, got.data());
  if (got != dims) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": variable '", name, "' must have dimensions ", dims_text));
  }
  return varid;
}

// Reads a 1-D double coordinate of `len` values.
absl::StatusOr<std::vector<double>> ReadCoord(int ncid, const std::string& path, const char* name,
                                              int dimid) {
  absl::StatusOr<int> varid =
      FindVar(ncid, path, name, {dimid}, absl::StrCat("(", name, ")").c_str());
  if (!varid.ok()) return varid.status();
  size_t len = 0;
  nc_inq_dimlen(ncid, dimid, &len);
  std::vector<double> x(len);
  if (len > 0) {
    const int rc = nc_get_var_double(ncid, *varid, x.data());
    if (rc != NC_NOERR) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": cannot read '", name, "': ", nc_strerror(rc)));
    }
  }
  return x;
}

// An ascending, regularly spaced axis (to 1e-4 of a cell): returns {x0, dx}.
absl::StatusOr<std::pair<double, double>> FitAxis(const std::vector<double>& x,
                                                  const std::string& path, const char* what) {
  const int n = static_cast<int>(x.size());
  if (n < 2) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: need at least 2 %s nodes, got %d", path, what, n));
  }
  const double dx = (x[n - 1] - x[0]) / (n - 1);
  if (!(dx > 0) || !std::isfinite(dx)) {
    return absl::InvalidArgumentError(absl::StrFormat("%s: %s is not ascending", path, what));
  }
  for (int k = 0; k < n; ++k) {
    if (!(std::abs(x[k] - (x[0] + k * dx)) <= 1e-4 * dx)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: %s is not regularly spaced (node %d)", path, what, k));
    }
  }
  return std::make_pair(x[0], dx);
}

const char* ObjectiveName(Objective o) {
  return o == Objective::kMaximize ? "maximize" : "minimize";
}

// ---- Writer ----

void WriteFile(const ValueFunction& vf, const std::string& file) {
  using netCDF::ncByte;
  using netCDF::NcDim;
  using netCDF::ncDouble;
  using netCDF::NcFile;
  using netCDF::ncFloat;
  using netCDF::NcVar;
  const LonLatGrid& g = vf.grid();
  const ValueMeta& m = vf.meta();
  const size_t n = g.size();
  const size_t nt = vf.times_unix_s().size();
  const size_t nlat = g.nlat, nlon = g.nlon;

  NcFile f(file, NcFile::replace, NcFile::nc4classic);
  const NcDim td = f.addDim("time");  // unlimited
  const NcDim yd = f.addDim("lat", nlat);
  const NcDim xd = f.addDim("lon", nlon);

  NcVar tv, yv, xv;
  PutCoordVars(f, td, yd, xd, &tv, &yv, &xv);

  const std::vector<NcDim> dims3 = {td, yd, xd};
  std::vector<size_t> chunks = {1, nlat, nlon};
  NcVar value = f.addVar("value", ncFloat, dims3);
  value.setChunking(NcVar::nc_CHUNKED, chunks);
  value.setFill(true, kNanF);
  const bool growth = m.kind == "running-cost" && m.objective == Objective::kMaximize;
  value.putAtt("long_name", m.kind == "reach"
                                ? "value function J (reachable where J <= 0; time to reach is "
                                  "t_end + J - t)"
                            : growth ? "growth value J, maximised (without discount the log of "
                                       "the expected mass ratio: final mass = mass * exp(J))"
                                     : "value function J");
  // Growth values are a log mass ratio (dimensionless); the others are seconds.
  value.putAtt("units", growth ? "1" : "s");
  NcVar ttr = f.addVar("ttr_s", ncFloat, dims3);
  ttr.setChunking(NcVar::nc_CHUNKED, chunks);
  ttr.setFill(true, kNanF);
  ttr.putAtt("long_name", "time to reach the target");
  ttr.putAtt("units", "s");
  NcVar obst = f.addVar("obstacle", ncByte, std::vector<NcDim>{yd, xd});
  obst.putAtt("long_name", "obstacle mask (land or excluded water)");
  const signed char flags[2] = {0, 1};
  obst.putAtt("flag_values", ncByte, 2, flags);
  obst.putAtt("flag_meanings", "water obstacle");

  f.putAtt("Conventions", "CF-1.8");
  f.putAtt("title", absl::StrCat("Hitchhike value function (", m.kind, ")"));
  f.putAtt("kind", m.kind);
  f.putAtt("objective", ObjectiveName(m.objective));
  f.putAtt("target_lon_deg", ncDouble, m.target.lon_deg);
  f.putAtt("target_lat_deg", ncDouble, m.target.lat_deg);
  f.putAtt("target_radius_m", ncDouble, m.target.radius_m);
  f.putAtt("u_max_mps", ncDouble, m.u_max_mps);
  f.putAtt("gap_speed_mps", ncDouble, m.gap_speed_mps);
  f.putAtt("scheme", m.spatial_scheme);
  f.putAtt("time_scheme", m.time_scheme);
  f.putAtt("cfl", ncDouble, m.cfl);
  f.putAtt("horizon_s", ncDouble, vf.t_end() - vf.t_start());
  f.putAtt("start_time", FormatRfc3339(vf.t_start()));
  f.putAtt("end_time", FormatRfc3339(vf.t_end()));
  f.putAtt("forecast_id", m.forecast_id);
  if (!m.planning_grid.empty()) f.putAtt("planning_grid", m.planning_grid);
  if (m.steady_currents) f.putAtt("steady_currents", "true");
  if (m.forecast_box) {
    const double box[4] = {m.forecast_box->lon_min_deg, m.forecast_box->lon_max_deg,
                           m.forecast_box->lat_min_deg, m.forecast_box->lat_max_deg};
    f.putAtt("forecast_box_deg", ncDouble, 4, box);
  }
  // No discount (0 or infinity) is written as an absent attribute: NetCDF tools show "Infinity"
  // oddly.
  if (std::isfinite(m.discount_tau_s) && m.discount_tau_s > 0) {
    f.putAtt("discount_tau_s", ncDouble, m.discount_tau_s);
  }
  f.putAtt("creation_time", FormatRfc3339(m.created_unix_s));
  f.putAtt("history", absl::StrCat(FormatRfc3339(m.created_unix_s), " hitchhike: value function"));
  // LonLatGrid::metric, needed to restore an equal ValueFunction.
  f.putAtt("grid_metric", g.metric == Metric::kPlanar ? "planar" : "sphere");

  tv.putVar(std::vector<size_t>{0}, std::vector<size_t>{nt}, vf.times_unix_s().data());
  std::vector<double> coord(nlat);
  for (size_t j = 0; j < nlat; ++j) coord[j] = g.lat_deg(static_cast<int>(j));
  yv.putVar(coord.data());
  coord.resize(nlon);
  for (size_t i = 0; i < nlon; ++i) coord[i] = g.lon_deg(static_cast<int>(i));
  xv.putVar(coord.data());
  const auto obstacle = vf.obstacle();
  std::vector<signed char> mask(n);
  for (size_t q = 0; q < n; ++q) mask[q] = obstacle[q] ? 1 : 0;
  obst.putVar(mask.data());

  // ttr_s follows the reachability reading of J: t_end + J - t where J <= 0 on water, NaN
  // elsewhere. For any other kind J has no time-to-reach meaning, so ttr_s is written (to keep
  // one layout) but holds NaN everywhere.
  const bool reach = m.kind == "reach";
  const double t_end = vf.t_end();
  std::vector<float> vslice(n), tslice(n);
  for (size_t k = 0; k < nt; ++k) {
    const float* s = vf.slice(static_cast<int>(k));
    const double t = vf.times_unix_s()[k];
    for (size_t q = 0; q < n; ++q) {
      vslice[q] = obstacle[q] ? kNanF : s[q];
      tslice[q] = reach && !obstacle[q] && s[q] <= 0
                      ? static_cast<float>(t_end + static_cast<double>(s[q]) - t)
                      : kNanF;
    }
    const std::vector<size_t> start = {k, 0, 0}, count = {1, nlat, nlon};
    value.putVar(start, count, vslice.data());
    ttr.putVar(start, count, tslice.data());
  }
  f.close();
}

// ---- Reader ----

absl::StatusOr<ValueFunction> ReadFile(const std::string& path) {
  absl::StatusOr<int> opened = OpenForRead(path);
  if (!opened.ok()) return opened.status();
  const int ncid = *opened;
  NcCloser closer(ncid);

  int td = -1, yd = -1, xd = -1;
  for (auto [name, id] : {std::pair<const char*, int*>{"time", &td}, {"lat", &yd}, {"lon", &xd}}) {
    if (nc_inq_dimid(ncid, name, id) != NC_NOERR) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": not a value file (no '", name, "' dimension)"));
    }
  }
  absl::StatusOr<std::vector<double>> times = ReadCoord(ncid, path, "time", td);
  if (!times.ok()) return times.status();
  absl::StatusOr<std::vector<double>> lat = ReadCoord(ncid, path, "lat", yd);
  if (!lat.ok()) return lat.status();
  absl::StatusOr<std::vector<double>> lon = ReadCoord(ncid, path, "lon", xd);
  if (!lon.ok()) return lon.status();

  // Times: normally seconds since 1970, but honour whatever units the file declares.
  int tvar = -1;
  nc_inq_varid(ncid, "time", &tvar);
  CfTimeUnits tu;
  if (const std::optional<std::string> units = TextAtt(ncid, tvar, "units")) {
    absl::StatusOr<CfTimeUnits> parsed = ParseCfTimeUnits(*units);
    if (!parsed.ok()) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": ", parsed.status().message()));
    }
    tu = *parsed;
  }
  if (times->empty()) return absl::InvalidArgumentError(absl::StrCat(path, ": no time slices"));
  for (size_t k = 0; k < times->size(); ++k) {
    double& t = (*times)[k];
    t = tu.reference_unix_s + t * tu.seconds_per_unit;
    if (!std::isfinite(t) || (k > 0 && !(t > (*times)[k - 1]))) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: times are not strictly increasing (step %d)", path, k));
    }
  }

  absl::StatusOr<std::pair<double, double>> ax_lat = FitAxis(*lat, path, "latitude");
  if (!ax_lat.ok()) return ax_lat.status();
  absl::StatusOr<std::pair<double, double>> ax_lon = FitAxis(*lon, path, "longitude");
  if (!ax_lon.ok()) return ax_lon.status();
  const Metric metric = TextAtt(ncid, NC_GLOBAL, "grid_metric").value_or("sphere") == "planar"
                            ? Metric::kPlanar
                            : Metric::kSphere;
  absl::StatusOr<LonLatGrid> grid =
      LonLatGrid::Create(ax_lon->first, ax_lat->first, ax_lon->second, ax_lat->second,
                         static_cast<int>(lon->size()), static_cast<int>(lat->size()), metric);
  if (!grid.ok())
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", grid.status().message()));
  const size_t n = grid->size();
  const size_t nt = times->size();

  absl::StatusOr<int> value_id = FindVar(ncid, path, "value", {td, yd, xd}, "(time, lat, lon)");
  if (!value_id.ok()) return value_id.status();
  absl::StatusOr<int> obst_id = FindVar(ncid, path, "obstacle", {yd, xd}, "(lat, lon)");
  if (!obst_id.ok()) return obst_id.status();
  std::vector<float> values(nt * n);
  int rc = nc_get_var_float(ncid, *value_id, values.data());
  if (rc != NC_NOERR) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": cannot read 'value': ", nc_strerror(rc)));
  }
  std::vector<int> mask_raw(n);
  rc = nc_get_var_int(ncid, *obst_id, mask_raw.data());
  if (rc != NC_NOERR) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": cannot read 'obstacle': ", nc_strerror(rc)));
  }
  std::vector<uint8_t> obstacle(n);
  for (size_t q = 0; q < n; ++q) obstacle[q] = mask_raw[q] != 0 ? 1 : 0;
  for (size_t k = 0; k < nt; ++k) {
    for (size_t q = 0; q < n; ++q) {
      if (obstacle[q]) values[k * n + q] = kInfF;
    }
  }

  ValueMeta meta;
  meta.kind = TextAtt(ncid, NC_GLOBAL, "kind").value_or(meta.kind);
  const std::string objective = TextAtt(ncid, NC_GLOBAL, "objective").value_or("minimize");
  if (objective == "minimize") {
    meta.objective = Objective::kMinimize;
  } else if (objective == "maximize") {
    meta.objective = Objective::kMaximize;
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": unknown objective '", objective, "' (need minimize or maximize)"));
  }
  meta.target.lon_deg = FirstNumAtt(ncid, NC_GLOBAL, "target_lon_deg").value_or(0);
  meta.target.lat_deg = FirstNumAtt(ncid, NC_GLOBAL, "target_lat_deg").value_or(0);
  meta.target.radius_m = FirstNumAtt(ncid, NC_GLOBAL, "target_radius_m").value_or(0);
  meta.u_max_mps = FirstNumAtt(ncid, NC_GLOBAL, "u_max_mps").value_or(0);
  meta.gap_speed_mps = FirstNumAtt(ncid, NC_GLOBAL, "gap_speed_mps").value_or(meta.u_max_mps);
  meta.spatial_scheme = TextAtt(ncid, NC_GLOBAL, "scheme").value_or("");
  meta.time_scheme = TextAtt(ncid, NC_GLOBAL, "time_scheme").value_or("");
  meta.cfl = FirstNumAtt(ncid, NC_GLOBAL, "cfl").value_or(0);
  meta.forecast_id = TextAtt(ncid, NC_GLOBAL, "forecast_id").value_or("");
  meta.planning_grid = TextAtt(ncid, NC_GLOBAL, "planning_grid").value_or("");
  meta.steady_currents = TextAtt(ncid, NC_GLOBAL, "steady_currents").value_or("") == "true";
  if (const std::vector<double> box = NumAtt(ncid, NC_GLOBAL, "forecast_box_deg");
      box.size() == 4) {
    meta.forecast_box = LonLatBox{box[0], box[1], box[2], box[3]};
  }
  meta.discount_tau_s = FirstNumAtt(ncid, NC_GLOBAL, "discount_tau_s")
                            .value_or(std::numeric_limits<double>::infinity());
  if (const std::optional<std::string> created = TextAtt(ncid, NC_GLOBAL, "creation_time")) {
    absl::StatusOr<double> t = ParseRfc3339(*created);
    if (!t.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": bad creation_time: ", t.status().message()));
    }
    meta.created_unix_s = *t;
  }
  return ValueFunction(*grid, std::move(*times), std::move(values), std::move(obstacle),
                       std::move(meta));
}

}  // namespace

absl::Status WriteValueNetcdf(const ValueFunction& vf, const std::string& path) {
  const size_t n = vf.grid().size();
  const size_t nt = vf.times_unix_s().size();
  if (nt == 0 || n == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot write ", path, ": empty value function"));
  }
  if (vf.values().size() != nt * n || vf.obstacle().size() != n) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "cannot write %s: value function has %d values and %d obstacle flags for %d x %d nodes",
        path, vf.values().size(), vf.obstacle().size(), nt, n));
  }
  return WriteViaTempFile(path, [&vf](const std::string& tmp) { WriteFile(vf, tmp); });
}

absl::StatusOr<ValueFunction> ReadValueNetcdf(const std::string& path) {
  try {
    return ReadFile(path);
  } catch (const std::bad_alloc&) {
    return absl::ResourceExhaustedError(absl::StrCat(path, ": out of memory reading value file"));
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat(path, ": ", e.what()));
  } catch (...) {
    return absl::InternalError(absl::StrCat(path, ": unknown error"));
  }
}

}  // namespace hh
