#include "server/ingest/mapped_grid.h"

#include <netcdf.h>

#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "server/ingest/errors.h"
#include "server/ingest/nc_decode.h"
#include "server/ingest/nc_dims.h"
#include "server/ingest/netcdf/netcdf_util.h"
#include "server/ingest/projection.h"

namespace hh::ingest {
namespace {

using netcdf_util::FirstNumAtt;
using netcdf_util::NumAtt;
using netcdf_util::TextAtt;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

bool IsRadians(int ncid, int varid) {
  const std::string u = Normalized(UnitsAtt(ncid, varid).value_or(""));
  return u == "radian" || u == "radians" || u == "rad";
}

// A 2-D variable named like one of `names` (any case) on `dims`, or -1.
int Named2d(int ncid, const std::vector<int>& dims, std::initializer_list<const char*> names) {
  int nvars = 0;
  nc_inq_nvars(ncid, &nvars);
  for (const char* want : names) {
    for (int id = 0; id < nvars; ++id) {
      if (absl::AsciiStrToLower(VarName(ncid, id)) == want && VarDims(ncid, id) == dims) return id;
    }
  }
  return -1;
}

bool ReadAll(int ncid, int id, std::vector<double>* out) {
  size_t n = 1;
  for (int d : VarDims(ncid, id)) n *= DimLen(ncid, d);
  out->resize(n);
  return nc_get_var_double(ncid, id, out->data()) == NC_NOERR;
}

// POP (and any 2-D lon/lat in radians): ULONG/ULON and ULAT on u's last two dimensions, or u's
// own 2-D coordinates when their units are radians.
absl::StatusOr<std::optional<Coords2d>> PopCoords(int ncid, const std::string& path, int uid) {
  int lon_id = Find2dCoord(ncid, uid, false), lat_id = Find2dCoord(ncid, uid, true);
  if (lon_id >= 0 && lat_id >= 0 && !IsRadians(ncid, lon_id) && !IsRadians(ncid, lat_id)) {
    return std::nullopt;  // the curvilinear reader's own case
  }
  const std::vector<int> dims = VarDims(ncid, uid);
  if (dims.size() < 2) return std::nullopt;
  const std::vector<int> yx(dims.end() - 2, dims.end());
  if (lon_id < 0 || lat_id < 0 || VarDims(ncid, lon_id) != yx || VarDims(ncid, lat_id) != yx) {
    lon_id = Named2d(ncid, yx, {"ulong", "ulon"});
    lat_id = Named2d(ncid, yx, {"ulat"});
  }
  if (lon_id < 0 || lat_id < 0) return std::nullopt;
  Coords2d c;
  c.dims = yx;
  if (!ReadAll(ncid, lon_id, &c.lon) || !ReadAll(ncid, lat_id, &c.lat)) {
    return IngestError(IngestReason::kTruncated,
                       absl::StrCat(path, ": cannot read '", VarName(ncid, lon_id), "'/'",
                                    VarName(ncid, lat_id), "'"));
  }
  for (auto [id, values] : {std::pair{lon_id, &c.lon}, std::pair{lat_id, &c.lat}}) {
    std::vector<double> fill = NumAtt(ncid, id, "_FillValue");
    for (double f : NumAtt(ncid, id, "missing_value")) fill.push_back(f);
    const double scale = IsRadians(ncid, id) ? kRadToDeg : 1.0;
    for (double& x : *values) {
      for (double f : fill) {
        if (x == f || x == static_cast<double>(static_cast<float>(f))) x = NAN;
      }
      x *= scale;
    }
  }
  c.meta.emplace_back(
      "ingest.coordinates",
      absl::StrCat(VarName(ncid, lon_id), "/", VarName(ncid, lat_id),
                   IsRadians(ncid, lon_id) || IsRadians(ncid, lat_id) ? " (radians)" : "",
                   " as 2-D longitude/latitude"));
  return std::optional<Coords2d>(std::move(c));
}

// The grid_mapping variable named by u (CF: "crs", or the extended "crs: x y ..."), or -1.
int MappingVar(int ncid, int uid, std::string* name) {
  const std::string att = TextAtt(ncid, uid, "grid_mapping").value_or("");
  std::vector<std::string> words = absl::StrSplit(att, absl::ByAnyChar(" :"), absl::SkipEmpty());
  if (words.empty()) return -1;
  *name = words[0];
  int id = -1;
  if (nc_inq_varid(ncid, words[0].c_str(), &id) != NC_NOERR) return -2;
  return id;
}

double Att(int ncid, int id, const char* name, double fallback) {
  return FirstNumAtt(ncid, id, name).value_or(fallback);
}

MappingParams ReadParams(int ncid, int id) {
  MappingParams p;
  p.name = Normalized(TextAtt(ncid, id, "grid_mapping_name").value_or(""));
  p.earth_radius_m = Att(ncid, id, "earth_radius", 0);
  p.semi_major_m = Att(ncid, id, "semi_major_axis", 0);
  p.semi_minor_m = Att(ncid, id, "semi_minor_axis", 0);
  p.inverse_flattening = Att(ncid, id, "inverse_flattening", 0);
  p.false_easting_m = Att(ncid, id, "false_easting", 0);
  p.false_northing_m = Att(ncid, id, "false_northing", 0);
  p.standard_parallel_deg = NumAtt(ncid, id, "standard_parallel");
  p.origin_latitude_deg = Att(ncid, id, "latitude_of_projection_origin", 0);
  p.central_longitude_deg = p.name == "polar_stereographic"
                                ? Att(ncid, id, "straight_vertical_longitude_from_pole",
                                      Att(ncid, id, "longitude_of_projection_origin", 0))
                                : Att(ncid, id, "longitude_of_central_meridian", 0);
  p.scale_factor = Att(ncid, id, "scale_factor_at_projection_origin", 0);
  p.pole_latitude_deg = Att(ncid, id, "grid_north_pole_latitude", 90);
  p.pole_longitude_deg = Att(ncid, id, "grid_north_pole_longitude", 0);
  p.north_pole_grid_longitude_deg = Att(ncid, id, "north_pole_grid_longitude", 0);
  return p;
}

// 'x' or 'y' for a dimension whose coordinate is a projected or rotated axis, else 0.
char AxisOf(int ncid, int dimid) {
  const int id = CoordVar(ncid, dimid);
  const std::string dim = absl::AsciiStrToLower(DimName(ncid, dimid));
  if (id < 0) return 0;
  const std::string sn = Normalized(TextAtt(ncid, id, "standard_name").value_or(""));
  const std::string axis = Normalized(TextAtt(ncid, id, "axis").value_or(""));
  if (sn == "projection_x_coordinate" || sn == "grid_longitude" || axis == "x") return 'x';
  if (sn == "projection_y_coordinate" || sn == "grid_latitude" || axis == "y") return 'y';
  if (dim == "x" || dim == "rlon" || dim == "xc") return 'x';
  if (dim == "y" || dim == "rlat" || dim == "yc") return 'y';
  return 0;
}

// Metres per unit of a projected axis, or 0.
double LengthScale(const std::string& units) {
  if (units == "m" || units == "meter" || units == "meters" || units == "metre" ||
      units == "metres") {
    return 1;
  }
  if (units == "km" || units == "kilometer" || units == "kilometers" || units == "kilometre" ||
      units == "kilometres" || units == "1000 m") {
    return 1000;
  }
  if (units == "100 km" || units == "100km") return 1e5;
  return 0;
}

absl::Status Unsupported(const std::string& path, const std::string& what) {
  return IngestError(
      IngestReason::kUnsupported,
      absl::StrCat(path, ": ", what,
                   "; supported grid mappings without 2-D lon/lat: ", kSupportedMappings,
                   ". Add 2-D longitude/latitude variables (named in the velocities' "
                   "`coordinates` attribute) or regrid onto lon/lat first (e.g. cdo remapbil)"));
}

}  // namespace

bool DecreasingProjectedAxis(int ncid, int dimid) {
  const int id = CoordVar(ncid, dimid);
  if (id < 0 || AxisOf(ncid, dimid) == 0) return false;
  const size_t n = DimLen(ncid, dimid);
  if (n < 2) return false;
  std::vector<double> v(n);
  if (nc_get_var_double(ncid, id, v.data()) != NC_NOERR) return false;
  return v.back() < v.front();
}

absl::StatusOr<std::optional<Coords2d>> ComputedCoords(int ncid, const std::string& path, int uid) {
  std::string mapping_name;
  const int mid = MappingVar(ncid, uid, &mapping_name);
  if (mid == -1 || (Find2dCoord(ncid, uid, true) >= 0 && Find2dCoord(ncid, uid, false) >= 0)) {
    return PopCoords(ncid, path, uid);
  }
  const std::string uname = VarName(ncid, uid);
  if (mid == -2) {
    return IngestError(IngestReason::kMissingVariable,
                       absl::StrCat(path, ": '", uname, "' names grid_mapping '", mapping_name,
                                    "', which is not in the file; add it, or 2-D lon/lat"));
  }
  const MappingParams params = ReadParams(ncid, mid);
  absl::StatusOr<Projection> proj = MakeProjection(params);
  if (!proj.ok()) {
    return Unsupported(path, absl::StrCat("grid_mapping '", mapping_name, "' of '", uname,
                                          "': ", proj.status().message()));
  }
  int xdim = -1, ydim = -1;
  for (int d : VarDims(ncid, uid)) {
    const char a = AxisOf(ncid, d);
    if (a == 'x' && xdim < 0) xdim = d;
    if (a == 'y' && ydim < 0) ydim = d;
  }
  if (xdim < 0 || ydim < 0) {
    return Unsupported(path, absl::StrCat("'", uname, "' ", DimList(ncid, VarDims(ncid, uid)),
                                          " has a grid_mapping but no 1-D x and y coordinate "
                                          "variables (standard_name projection_x/y_coordinate "
                                          "or grid_longitude/grid_latitude)"));
  }
  const bool rotated = params.name == "rotated_latitude_longitude";
  std::vector<double> axis[2];  // x, y in the projection's units (m, or rotated degrees)
  for (int c = 0; c < 2; ++c) {
    const int dim = c == 0 ? xdim : ydim;
    bool is_float = false;
    absl::StatusOr<std::vector<double>> v = ReadCoordValues(ncid, dim, path, &is_float);
    if (!v.ok()) return v.status();
    const int id = CoordVar(ncid, dim);
    const std::string units = Normalized(UnitsAtt(ncid, id).value_or(""));
    double scale = 0;
    if (rotated) {
      scale = IsRadians(ncid, id)                           ? kRadToDeg
              : (units.empty() || units.starts_with("deg")) ? 1.0
                                                            : 0.0;
    } else {
      scale = LengthScale(units);
    }
    if (scale == 0) {
      return IngestError(
          IngestReason::kUnknownUnits,
          absl::StrFormat("%s: coordinate '%s' of the %s grid has units '%s' (need %s); fix its "
                          "units attribute (ncatted -a units,%s,o,c,m FILE)",
                          path, VarName(ncid, id), params.name, units,
                          rotated ? "degrees" : "m or km", VarName(ncid, id)));
    }
    for (double& x : *v) x *= scale;
    axis[c] = std::move(*v);
  }
  const size_t nx = axis[0].size(), ny = axis[1].size();
  if (nx < 2 || ny < 2) {
    return Unsupported(path, absl::StrCat("'", uname, "' has fewer than 2 x 2 projected nodes"));
  }
  Coords2d c;
  c.dims = {ydim, xdim};
  c.mapping = params.name;
  c.flip_x = axis[0].back() < axis[0].front();
  c.flip_y = axis[1].back() < axis[1].front();
  c.lon.resize(nx * ny);
  c.lat.resize(nx * ny);
  for (size_t j = 0; j < ny; ++j) {
    for (size_t i = 0; i < nx; ++i) {
      const auto [lon, lat] = proj->Inverse(axis[0][i], axis[1][j]);
      c.lon[j * nx + i] = lon;
      c.lat[j * nx + i] = lat;
    }
  }
  c.meta.emplace_back("ingest.grid_mapping",
                      absl::StrCat(proj->Describe(), ": 2-D lon/lat computed from '",
                                   VarName(ncid, CoordVar(ncid, xdim)), "'/'",
                                   VarName(ncid, CoordVar(ncid, ydim)), "'"));
  return std::optional<Coords2d>(std::move(c));
}

}  // namespace hh::ingest
