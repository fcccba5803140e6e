#include "server/io/netcdf_currents.h"

#include <netcdf.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <exception>
#include <filesystem>
#include <limits>
#include <netcdf>
#include <new>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "server/common/time_util.h"
#include "server/io/netcdf_util.h"

namespace hh {
namespace {

using netcdf_util::NcCloser;
using netcdf_util::NumAtt;
using netcdf_util::OpenForRead;
using netcdf_util::PutCoordVars;
using netcdf_util::TextAtt;
using netcdf_util::WriteViaTempFile;

constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
// Decoded velocities beyond this magnitude are fill values that were not declared as such.
constexpr double kMaxPlausibleMps = 1e10;

std::string Basename(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

std::string DimName(int ncid, int dimid) {
  char name[NC_MAX_NAME + 1] = {0};
  if (nc_inq_dimname(ncid, dimid, name) != NC_NOERR) return "?";
  return name;
}

std::string VarName(int ncid, int varid) {
  char name[NC_MAX_NAME + 1] = {0};
  if (nc_inq_varname(ncid, varid, name) != NC_NOERR) return "?";
  return name;
}

std::string Normalized(absl::string_view s) {
  std::string out;
  for (char c : absl::StripAsciiWhitespace(s)) {
    if (absl::ascii_isspace(static_cast<unsigned char>(c))) {
      if (!out.empty() && out.back() != ' ') out.push_back(' ');
    } else {
      out.push_back(absl::ascii_tolower(static_cast<unsigned char>(c)));
    }
  }
  return out;
}

bool IsNumericType(nc_type t) { return t >= NC_BYTE && t <= NC_UINT64 && t != NC_CHAR; }

bool IsMetresPerSecond(absl::string_view units) {
  static const char* const kAccepted[] = {
      "m s-1",          "m/s",
      "m s^-1",         "meter second-1",
      "m.s-1",          "meters second-1",
      "metre second-1", "metres second-1",
      "m s**-1",        "meter/second",
      "meters/second",  "metres/second",
      "metre/second",   "m sec-1",
      "m/sec",
  };
  const std::string u = Normalized(units);
  for (const char* a : kAccepted) {
    if (u == a) return true;
  }
  return false;
}

enum class AxisKind { kTime, kLat, kLon, kOther };

// Classifies a dimension by its name, or by its coordinate variable's standard_name / axis.
AxisKind ClassifyDim(int ncid, int dimid) {
  const std::string name = DimName(ncid, dimid);
  const std::string lower = absl::AsciiStrToLower(name);
  if (lower == "time") return AxisKind::kTime;
  if (lower == "lat" || lower == "latitude") return AxisKind::kLat;
  if (lower == "lon" || lower == "longitude") return AxisKind::kLon;
  int varid = -1;
  if (nc_inq_varid(ncid, name.c_str(), &varid) != NC_NOERR) return AxisKind::kOther;
  const std::string sn = Normalized(TextAtt(ncid, varid, "standard_name").value_or(""));
  const std::string axis = Normalized(TextAtt(ncid, varid, "axis").value_or(""));
  if (sn == "time" || axis == "t") return AxisKind::kTime;
  if (sn == "latitude" || axis == "y") return AxisKind::kLat;
  if (sn == "longitude" || axis == "x") return AxisKind::kLon;
  return AxisKind::kOther;
}

// The 1-D coordinate variable of a dimension, read as doubles.
struct Coord {
  std::vector<double> values;
  int varid = -1;
  nc_type type = NC_NAT;
};

absl::StatusOr<Coord> ReadCoord(int ncid, int dimid, const std::string& path) {
  const std::string name = DimName(ncid, dimid);
  Coord c;
  int ndims = 0;
  int vdim = -1;
  if (nc_inq_varid(ncid, name.c_str(), &c.varid) != NC_NOERR ||
      nc_inq_varndims(ncid, c.varid, &ndims) != NC_NOERR || ndims != 1 ||
      nc_inq_vardimid(ncid, c.varid, &vdim) != NC_NOERR || vdim != dimid) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": dimension '", name, "' has no 1-D coordinate variable"));
  }
  size_t len = 0;
  nc_inq_dimlen(ncid, dimid, &len);
  nc_inq_vartype(ncid, c.varid, &c.type);
  if (!IsNumericType(c.type)) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": coordinate variable '", name, "' is not numeric"));
  }
  c.values.resize(len);
  if (len > 0) {
    const int rc = nc_get_var_double(ncid, c.varid, c.values.data());
    if (rc != NC_NOERR) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": cannot read coordinate '", name, "': ", nc_strerror(rc)));
    }
  }
  return c;
}

// A regular axis: node k is at x0 + k*dx (dx > 0) after an optional reversal of the file order.
struct RegularAxis {
  double x0 = 0;
  double dx = 0;
  int n = 0;
  bool reversed = false;
};

absl::StatusOr<RegularAxis> FitRegularAxis(std::vector<double> x, bool is_lon, nc_type type,
                                           const std::string& path, const char* what) {
  const int n = static_cast<int>(x.size());
  if (n < 2) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: need at least 2 %s nodes, got %d", path, what, n));
  }
  double max_abs = 0;
  for (int k = 0; k < n; ++k) {
    if (!std::isfinite(x[k])) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: %s coordinate %d is not finite", path, what, k));
    }
    // Longitudes that cross the antimeridian (..., 179, -179, ...) are unwrapped.
    if (is_lon && k > 0) {
      while (x[k] - x[k - 1] < -180) x[k] += 360;
      while (x[k] - x[k - 1] > 180) x[k] -= 360;
    }
    max_abs = std::max(max_abs, std::abs(x[k]));
  }
  const double dx = (x[n - 1] - x[0]) / (n - 1);
  if (!(dx != 0)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: %s coordinate is not strictly monotonic", path, what));
  }
  // 1e-4 of a cell, plus the rounding of coordinates stored as float32.
  const double tol = 1e-4 * std::abs(dx) + (type == NC_FLOAT ? 2 * FLT_EPSILON * max_abs : 0.0);
  for (int k = 0; k < n; ++k) {
    const double expected = x[0] + k * dx;
    if (std::abs(x[k] - expected) > tol) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: %s is not regularly spaced (node %d at %.8g, expected %.8g)", path,
                          what, k, x[k], expected));
    }
  }
  RegularAxis a;
  a.n = n;
  a.reversed = dx < 0;
  a.x0 = a.reversed ? x[n - 1] : x[0];
  a.dx = std::abs(dx);
  return a;
}

absl::StatusOr<std::vector<double>> ReadTimes(int ncid, int dimid, const std::string& path) {
  absl::StatusOr<Coord> c = ReadCoord(ncid, dimid, path);
  if (!c.ok()) return c.status();
  const std::optional<std::string> units = TextAtt(ncid, c->varid, "units");
  if (!units) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": time variable has no units"));
  }
  absl::StatusOr<CfTimeUnits> tu = ParseCfTimeUnits(*units);
  if (!tu.ok()) return absl::InvalidArgumentError(absl::StrCat(path, ": ", tu.status().message()));
  const std::string calendar = Normalized(TextAtt(ncid, c->varid, "calendar").value_or(""));
  if (!calendar.empty() && calendar != "standard" && calendar != "gregorian" &&
      calendar != "proleptic_gregorian") {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": unsupported time calendar '", calendar, "' (need standard)"));
  }
  std::vector<double> t = std::move(c->values);
  if (t.empty()) return absl::InvalidArgumentError(absl::StrCat(path, ": no time steps"));
  for (size_t k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k])) {
      return absl::InvalidArgumentError(absl::StrFormat("%s: time %d is not finite", path, k));
    }
    t[k] = tu->reference_unix_s + t[k] * tu->seconds_per_unit;
    if (k > 0 && !(t[k] > t[k - 1])) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: times are not strictly increasing (step %d: %s after %s)", path, k,
                          FormatRfc3339(t[k]), FormatRfc3339(t[k - 1])));
    }
  }
  return t;
}

// Finds a velocity component: the explicit name, else `default_name`, else by standard_name.
absl::StatusOr<int> FindVelocityVar(int ncid, const std::string& path,
                                    const std::string& explicit_name, const char* default_name,
                                    const char* standard_name, const char* direction) {
  int varid = -1;
  if (!explicit_name.empty()) {
    if (nc_inq_varid(ncid, explicit_name.c_str(), &varid) == NC_NOERR) return varid;
    return absl::InvalidArgumentError(absl::StrCat(path, ": no variable '", explicit_name,
                                                   "' (requested as the ", direction, " current)"));
  }
  if (nc_inq_varid(ncid, default_name, &varid) == NC_NOERR) return varid;
  int nvars = 0;
  nc_inq_nvars(ncid, &nvars);
  const std::string wanted[] = {standard_name, absl::StrCat("surface_", standard_name)};
  for (const std::string& w : wanted) {
    for (int id = 0; id < nvars; ++id) {
      if (Normalized(TextAtt(ncid, id, "standard_name").value_or("")) == w) return id;
    }
  }
  return absl::InvalidArgumentError(absl::StrCat(path, ": no ", direction,
                                                 " current variable (looked for ", default_name,
                                                 ", standard_name ", standard_name, ")"));
}

// How raw stored numbers become m/s: raw*scale + offset, with `missing` raw values dropped.
struct Packing {
  double scale = 1;
  double offset = 0;
  std::vector<double> missing;
};

double DefaultFill(nc_type t) {
  switch (t) {
    case NC_SHORT:
      return NC_FILL_SHORT;
    case NC_INT:
      return NC_FILL_INT;
    case NC_FLOAT:
      return NC_FILL_FLOAT;
    case NC_DOUBLE:
      return NC_FILL_DOUBLE;
    case NC_USHORT:
      return NC_FILL_USHORT;
    case NC_UINT:
      return NC_FILL_UINT;
    case NC_INT64:
      return static_cast<double>(NC_FILL_INT64);
    case NC_UINT64:
      return static_cast<double>(NC_FILL_UINT64);
    default:  // bytes have no default fill by convention
      return std::numeric_limits<double>::quiet_NaN();
  }
}

Packing ReadPacking(int ncid, int varid, nc_type type) {
  Packing p;
  if (const std::vector<double> s = NumAtt(ncid, varid, "scale_factor"); !s.empty()) {
    p.scale = s[0];
  }
  if (const std::vector<double> o = NumAtt(ncid, varid, "add_offset"); !o.empty()) {
    p.offset = o[0];
  }
  std::vector<double> fill = NumAtt(ncid, varid, "_FillValue");
  if (fill.empty()) fill.push_back(DefaultFill(type));
  p.missing.push_back(fill[0]);
  for (double m : NumAtt(ncid, varid, "missing_value")) p.missing.push_back(m);
  // Raw float32 data compare against the float32 rounding of a (possibly double) attribute.
  if (type == NC_FLOAT) {
    for (double& m : p.missing) m = static_cast<double>(static_cast<float>(m));
  }
  return p;
}

float Decode(double raw, const Packing& p) {
  if (std::isnan(raw)) return kNanF;
  for (double m : p.missing) {
    if (raw == m) return kNanF;
  }
  const double v = raw * p.scale + p.offset;
  if (!std::isfinite(v) || std::abs(v) > kMaxPlausibleMps) return kNanF;
  return static_cast<float>(v);
}

absl::Status CheckVelocityVar(int ncid, int varid, const std::string& path) {
  const std::string name = VarName(ncid, varid);
  nc_type type = NC_NAT;
  nc_inq_vartype(ncid, varid, &type);
  if (!IsNumericType(type)) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": velocity variable '", name, "' is not numeric"));
  }
  // Missing (or empty) units are taken as m/s.
  const std::optional<std::string> units = TextAtt(ncid, varid, "units");
  if (units && !Normalized(*units).empty() && !IsMetresPerSecond(*units)) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": variable '", name,
                                                   "' has unsupported velocity units '", *units,
                                                   "' (need m s-1)"));
  }
  return absl::OkStatus();
}

// One file's slab, already flipped to south-to-north rows.
struct FilePart {
  LonLatGrid grid;
  std::vector<double> times;
  std::vector<float> u, v;
};

std::string DimList(int ncid, const std::vector<int>& dims) {
  std::vector<std::string> names;
  for (int d : dims) names.push_back(DimName(ncid, d));
  return absl::StrCat("(", absl::StrJoin(names, ", "), ")");
}

absl::StatusOr<FilePart> ReadOneFile(const std::string& path, const CurrentsReadOptions& options) {
  absl::StatusOr<int> opened = OpenForRead(path);
  if (!opened.ok()) return opened.status();
  const int ncid = *opened;
  NcCloser closer(ncid);

  absl::StatusOr<int> uid =
      FindVelocityVar(ncid, path, options.u_var, "u", "eastward_sea_water_velocity", "eastward");
  if (!uid.ok()) return uid.status();
  absl::StatusOr<int> vid =
      FindVelocityVar(ncid, path, options.v_var, "v", "northward_sea_water_velocity", "northward");
  if (!vid.ok()) return vid.status();
  if (absl::Status s = CheckVelocityVar(ncid, *uid, path); !s.ok()) return s;
  if (absl::Status s = CheckVelocityVar(ncid, *vid, path); !s.ok()) return s;
  const std::string uname = VarName(ncid, *uid), vname = VarName(ncid, *vid);

  int ndims = 0;
  nc_inq_varndims(ncid, *uid, &ndims);
  std::vector<int> dims(ndims);
  nc_inq_vardimid(ncid, *uid, dims.data());
  {
    int vndims = 0;
    nc_inq_varndims(ncid, *vid, &vndims);
    std::vector<int> vdims(vndims);
    nc_inq_vardimid(ncid, *vid, vdims.data());
    if (vdims != dims) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": '", uname, "' ", DimList(ncid, dims),
                                                     " and '", vname, "' ", DimList(ncid, vdims),
                                                     " have different dimensions"));
    }
  }
  int pos_time = -1, pos_lat = -1, pos_lon = -1, pos_other = -1;
  bool bad_dims = ndims < 3 || ndims > 4;
  for (int d = 0; d < ndims && !bad_dims; ++d) {
    int* slot = nullptr;
    switch (ClassifyDim(ncid, dims[d])) {
      case AxisKind::kTime:
        slot = &pos_time;
        break;
      case AxisKind::kLat:
        slot = &pos_lat;
        break;
      case AxisKind::kLon:
        slot = &pos_lon;
        break;
      case AxisKind::kOther:
        slot = &pos_other;
        break;
    }
    if (*slot >= 0) bad_dims = true;
    *slot = d;
  }
  if (bad_dims || pos_time < 0 || pos_lat < 0 || pos_lon < 0) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": '", uname, "' has dimensions ",
                                                   DimList(ncid, dims),
                                                   ", expected (time, [depth,] lat, lon)"));
  }

  if (pos_other >= 0) {
    size_t len = 0;
    nc_inq_dimlen(ncid, dims[pos_other], &len);
    if (len == 0) {
      return absl::InvalidArgumentError(absl::StrCat(
          path, ": dimension '", DimName(ncid, dims[pos_other]), "' of '", uname, "' is empty"));
    }
  }

  FilePart part;
  absl::StatusOr<std::vector<double>> times = ReadTimes(ncid, dims[pos_time], path);
  if (!times.ok()) return times.status();
  part.times = std::move(*times);
  absl::StatusOr<Coord> lat = ReadCoord(ncid, dims[pos_lat], path);
  if (!lat.ok()) return lat.status();
  absl::StatusOr<Coord> lon = ReadCoord(ncid, dims[pos_lon], path);
  if (!lon.ok()) return lon.status();
  absl::StatusOr<RegularAxis> ax_lat =
      FitRegularAxis(std::move(lat->values), false, lat->type, path, "latitude");
  if (!ax_lat.ok()) return ax_lat.status();
  absl::StatusOr<RegularAxis> ax_lon =
      FitRegularAxis(std::move(lon->values), true, lon->type, path, "longitude");
  if (!ax_lon.ok()) return ax_lon.status();
  absl::StatusOr<LonLatGrid> grid =
      LonLatGrid::Create(ax_lon->x0, ax_lat->x0, ax_lon->dx, ax_lat->dx, ax_lon->n, ax_lat->n);
  if (!grid.ok())
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", grid.status().message()));
  part.grid = *grid;

  // Read one time slice (depth level 0) at a time, in the variable's own dimension order.
  const int nlat = ax_lat->n, nlon = ax_lon->n;
  const size_t n = part.grid.size();
  const size_t nt = part.times.size();
  std::vector<size_t> start(ndims, 0), count(ndims, 1);
  count[pos_lat] = nlat;
  count[pos_lon] = nlon;
  std::vector<size_t> stride(ndims, 1);
  for (int d = ndims - 2; d >= 0; --d) stride[d] = stride[d + 1] * count[d + 1];
  const size_t s_lat = stride[pos_lat], s_lon = stride[pos_lon];
  std::vector<double> buf(n);
  part.u.resize(nt * n);
  part.v.resize(nt * n);
  for (int c = 0; c < 2; ++c) {
    const int varid = c == 0 ? *uid : *vid;
    nc_type type = NC_NAT;
    nc_inq_vartype(ncid, varid, &type);
    const Packing packing = ReadPacking(ncid, varid, type);
    float* out = c == 0 ? part.u.data() : part.v.data();
    for (size_t k = 0; k < nt; ++k) {
      start[pos_time] = k;
      const int rc = nc_get_vara_double(ncid, varid, start.data(), count.data(), buf.data());
      if (rc != NC_NOERR) {
        return absl::InvalidArgumentError(
            absl::StrFormat("%s: cannot read '%s' at time step %d: %s", path, VarName(ncid, varid),
                            k, nc_strerror(rc)));
      }
      float* slice = out + k * n;
      for (int j = 0; j < nlat; ++j) {
        const size_t jj = ax_lat->reversed ? nlat - 1 - j : j;
        for (int i = 0; i < nlon; ++i) {
          const size_t ii = ax_lon->reversed ? nlon - 1 - i : i;
          slice[part.grid.index(i, j)] = Decode(buf[jj * s_lat + ii * s_lon], packing);
        }
      }
    }
  }
  return part;
}

std::string GridText(const LonLatGrid& g) {
  return absl::StrFormat("%d x %d nodes, lon %g..%g, lat %g..%g", g.nlon, g.nlat, g.lon0_deg,
                         g.lon_max_deg(), g.lat0_deg, g.lat_max_deg());
}

absl::StatusOr<FlowField> ReadCfCurrentsImpl(const std::vector<std::string>& paths,
                                             const CurrentsReadOptions& options) {
  if (paths.empty()) return absl::InvalidArgumentError("no currents files given");
  FilePart all;
  std::vector<std::string> names;
  for (size_t f = 0; f < paths.size(); ++f) {
    absl::StatusOr<FilePart> part = ReadOneFile(paths[f], options);
    if (!part.ok()) return part.status();
    names.push_back(Basename(paths[f]));
    if (f == 0) {
      all = std::move(*part);
      continue;
    }
    const double tol_deg = 1e-4 * std::min(all.grid.dlon_deg, all.grid.dlat_deg);
    if (!part->grid.SameNodes(all.grid, tol_deg)) {
      return absl::InvalidArgumentError(absl::StrCat(paths[f], ": grid (", GridText(part->grid),
                                                     ") differs from ", paths[0], " (",
                                                     GridText(all.grid), ")"));
    }
    if (!(part->times.front() > all.times.back())) {
      return absl::InvalidArgumentError(
          absl::StrCat(paths[f], ": first time ", FormatRfc3339(part->times.front()),
                       " is not after the last time ", FormatRfc3339(all.times.back()), " of ",
                       paths[f - 1], " (give files in time order, without overlap)"));
    }
    all.times.insert(all.times.end(), part->times.begin(), part->times.end());
    all.u.insert(all.u.end(), part->u.begin(), part->u.end());
    all.v.insert(all.v.end(), part->v.begin(), part->v.end());
  }
  absl::StatusOr<FlowField> flow =
      FlowField::Create(all.grid, std::move(all.times), std::move(all.u), std::move(all.v),
                        absl::StrJoin(names, ","));
  if (!flow.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat(absl::StrJoin(paths, ", "), ": ", flow.status().message()));
  }
  return flow;
}

// The whole file, written to `file` (WriteCfCurrents renames it into place).
void WriteFile(const FlowField& flow, const std::map<std::string, std::string>& global_attrs,
               const std::string& file) {
  using netCDF::NcDim;
  using netCDF::NcFile;
  using netCDF::NcVar;
  const LonLatGrid& g = flow.grid();
  const size_t n = g.size();
  const size_t nt = flow.times_unix_s().size();
  NcFile f(file, NcFile::replace, NcFile::nc4classic);
  const NcDim td = f.addDim("time");  // unlimited
  const NcDim yd = f.addDim("lat", g.nlat);
  const NcDim xd = f.addDim("lon", g.nlon);
  NcVar tv, yv, xv;
  PutCoordVars(f, td, yd, xd, &tv, &yv, &xv);
  std::vector<size_t> chunks = {1, static_cast<size_t>(g.nlat), static_cast<size_t>(g.nlon)};
  NcVar comp[2];
  const char* names[2] = {"u", "v"};
  const char* std_names[2] = {"eastward_sea_water_velocity", "northward_sea_water_velocity"};
  const char* long_names[2] = {"eastward current", "northward current"};
  for (int c = 0; c < 2; ++c) {
    comp[c] = f.addVar(names[c], netCDF::ncFloat, std::vector<NcDim>{td, yd, xd});
    comp[c].setChunking(NcVar::nc_CHUNKED, chunks);
    comp[c].setFill(true, kNanF);  // writes _FillValue = NaNf
    comp[c].putAtt("standard_name", std_names[c]);
    comp[c].putAtt("long_name", long_names[c]);
    comp[c].putAtt("units", "m s-1");
  }
  f.putAtt("Conventions", "CF-1.8");
  for (const auto& [key, value] : global_attrs) f.putAtt(key, value);

  tv.putVar(std::vector<size_t>{0}, std::vector<size_t>{nt}, flow.times_unix_s().data());
  std::vector<double> coord(g.nlat);
  for (int j = 0; j < g.nlat; ++j) coord[j] = g.lat_deg(j);
  yv.putVar(coord.data());
  coord.resize(g.nlon);
  for (int i = 0; i < g.nlon; ++i) coord[i] = g.lon_deg(i);
  xv.putVar(coord.data());
  const std::vector<uint8_t>& land = flow.land_mask();
  std::vector<float> slice(n);
  for (int c = 0; c < 2; ++c) {
    for (size_t k = 0; k < nt; ++k) {
      const float* src = c == 0 ? flow.u_slice(k) : flow.v_slice(k);
      for (size_t q = 0; q < n; ++q) slice[q] = land[q] ? kNanF : src[q];
      comp[c].putVar({k, 0, 0}, {1, static_cast<size_t>(g.nlat), static_cast<size_t>(g.nlon)},
                     slice.data());
    }
  }
  f.close();
}

}  // namespace

absl::StatusOr<FlowField> ReadCfCurrents(const std::vector<std::string>& paths,
                                         const CurrentsReadOptions& options) {
  try {
    return ReadCfCurrentsImpl(paths, options);
  } catch (const std::bad_alloc&) {
    return absl::ResourceExhaustedError(
        absl::StrCat(absl::StrJoin(paths, ", "), ": out of memory reading currents"));
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat(absl::StrJoin(paths, ", "), ": ", e.what()));
  } catch (...) {
    return absl::InternalError(absl::StrCat(absl::StrJoin(paths, ", "), ": unknown error"));
  }
}

absl::Status WriteCfCurrents(const FlowField& flow, const std::string& path,
                             const std::map<std::string, std::string>& global_attrs) {
  const LonLatGrid& g = flow.grid();
  const size_t n = g.size();
  const size_t nt = flow.times_unix_s().size();
  if (nt == 0 || n == 0 || flow.land_mask().size() != n) {
    return absl::InvalidArgumentError(absl::StrCat("cannot write ", path, ": empty flow field"));
  }
  return WriteViaTempFile(
      path, [&flow, &global_attrs](const std::string& tmp) { WriteFile(flow, global_attrs, tmp); });
}

}  // namespace hh
