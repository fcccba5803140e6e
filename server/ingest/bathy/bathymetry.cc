#include "server/ingest/bathy/bathymetry.h"

#include <netcdf.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/ingest/netcdf/netcdf_util.h"

namespace hh {
namespace {

using netcdf_util::FirstNumAtt;
using netcdf_util::NcCloser;
using netcdf_util::OpenForRead;
using netcdf_util::TextAtt;

constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
// Relative tolerance on each coordinate step versus the mean step.
constexpr double kStepTol = 1e-3;
// Decoded magnitudes at or beyond this are undeclared fill values (ETOPO5 uses -1e34).
constexpr double kHugeFill = 1e30;

enum class Sign { kUnknown, kUp, kDown };

std::string Lower(const std::string& s) {
  return absl::AsciiStrToLower(absl::StripAsciiWhitespace(s));
}

using netcdf_util::DimName;
using netcdf_util::VarName;

bool IsNumericType(nc_type t) { return t >= NC_BYTE && t <= NC_UINT64 && t != NC_CHAR; }

Sign StandardNameSign(const std::string& sn) {
  if (sn == "sea_floor_depth_below_sea_level" || sn == "sea_floor_depth_below_geoid" ||
      sn == "depth") {
    return Sign::kDown;
  }
  if (sn == "height_above_reference_ellipsoid" || sn == "height_above_mean_sea_level" ||
      sn == "altitude" || sn == "elevation" || sn == "z" || sn == "surface_altitude" ||
      sn == "height_above_geoid") {
    return Sign::kUp;
  }
  return Sign::kUnknown;
}

bool IsUpName(const std::string& lower) {
  return lower == "rose" || lower == "elevation" || lower == "z" || lower == "altitude" ||
         lower == "height" || lower == "topo";
}

enum class AxisKind { kLat, kLon, kOther };

AxisKind ClassifyDim(int ncid, int dimid) {
  const std::string name = Lower(DimName(ncid, dimid));
  if (name == "lat" || name == "latitude" || name == "etopo05_y") return AxisKind::kLat;
  if (name == "lon" || name == "longitude" || name == "etopo05_x") return AxisKind::kLon;
  int varid = -1;
  if (nc_inq_varid(ncid, DimName(ncid, dimid).c_str(), &varid) != NC_NOERR) {
    return AxisKind::kOther;
  }
  const std::string sn = Lower(TextAtt(ncid, varid, "standard_name").value_or(""));
  const std::string axis = Lower(TextAtt(ncid, varid, "axis").value_or(""));
  const std::string units = Lower(TextAtt(ncid, varid, "units").value_or(""));
  if (sn == "latitude" || axis == "y" || units.starts_with("degree_n") ||
      units.starts_with("degrees_n")) {
    return AxisKind::kLat;
  }
  if (sn == "longitude" || axis == "x" || units.starts_with("degree_e") ||
      units.starts_with("degrees_e")) {
    return AxisKind::kLon;
  }
  return AxisKind::kOther;
}

// Finds the elevation/depth variable (see the header for the order).
absl::StatusOr<int> FindVariable(int ncid, const std::string& path) {
  int nvars = 0;
  nc_inq_nvars(ncid, &nvars);
  auto usable = [&](int v) {
    int ndims = 0;
    nc_type t = NC_NAT;
    return nc_inq_varndims(ncid, v, &ndims) == NC_NOERR && ndims == 2 &&
           nc_inq_vartype(ncid, v, &t) == NC_NOERR && IsNumericType(t);
  };
  for (int v = 0; v < nvars; ++v) {
    const std::string sn = Lower(TextAtt(ncid, v, "standard_name").value_or(""));
    if (usable(v) && StandardNameSign(sn) != Sign::kUnknown) return v;
  }
  for (const char* name :
       {"rose", "elevation", "z", "altitude", "height", "topo", "depth", "bathymetry", "deptho"}) {
    for (int v = 0; v < nvars; ++v) {
      if (Lower(VarName(ncid, v)) == name && usable(v)) return v;
    }
  }
  return absl::NotFoundError(absl::StrCat(
      path,
      ": no 2-D elevation or depth variable (by standard_name, or named ROSE, elevation, "
      "z, altitude, height, topo, depth, bathymetry, deptho)"));
}

struct RegularAxis {
  double x0 = 0;
  double dx = 0;
  int n = 0;
  bool reversed = false;
};

absl::StatusOr<RegularAxis> ReadAxis(int ncid, int dimid, bool is_lon, const std::string& path) {
  const std::string name = DimName(ncid, dimid);
  int varid = -1;
  int ndims = 0;
  int vdim = -1;
  nc_type type = NC_NAT;
  if (nc_inq_varid(ncid, name.c_str(), &varid) != NC_NOERR ||
      nc_inq_varndims(ncid, varid, &ndims) != NC_NOERR || ndims != 1 ||
      nc_inq_vardimid(ncid, varid, &vdim) != NC_NOERR || vdim != dimid ||
      nc_inq_vartype(ncid, varid, &type) != NC_NOERR || !IsNumericType(type)) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": dimension '", name, "' has no numeric 1-D coordinate variable"));
  }
  size_t len = 0;
  nc_inq_dimlen(ncid, dimid, &len);
  if (len < 2) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": coordinate '", name, "' needs at least 2 values"));
  }
  std::vector<double> x(len);
  const int rc = nc_get_var_double(ncid, varid, x.data());
  if (rc != NC_NOERR) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": cannot read coordinate '", name, "': ", nc_strerror(rc)));
  }
  for (double v : x) {
    if (!std::isfinite(v)) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": coordinate '", name, "' has non-finite values"));
    }
  }
  RegularAxis a;
  a.n = static_cast<int>(len);
  if (is_lon) {
    // Direction from the first step modulo 360, then unwrap a dateline crossing (..., 179, -179,
    // ...) so that every step has that direction.
    a.reversed = std::remainder(x[1] - x[0], 360.0) < 0;
    for (size_t k = 1; k < len; ++k) {
      if (a.reversed) {
        while (x[k] > x[k - 1] + 180.0) x[k] -= 360.0;
      } else {
        while (x[k] < x[k - 1] - 180.0) x[k] += 360.0;
      }
    }
  } else {
    a.reversed = x.back() < x.front();
  }
  if (a.reversed) std::reverse(x.begin(), x.end());
  a.x0 = x.front();
  a.dx = (x.back() - x.front()) / static_cast<double>(len - 1);
  double max_abs = 0;
  for (double v : x) max_abs = std::max(max_abs, std::abs(v));
  const double float_eps = (type == NC_FLOAT) ? 4.0 * FLT_EPSILON * max_abs : 0.0;
  const double tol = kStepTol * a.dx + float_eps;
  for (size_t k = 1; k < len; ++k) {
    const double step = x[k] - x[k - 1];
    if (!(a.dx > 0) || std::abs(step - a.dx) > tol) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: coordinate '%s' is not regularly spaced (step %.9g at index %d, mean %.9g)", path,
          name, step, static_cast<int>(k), a.dx));
    }
  }
  return a;
}

// Decides the sign convention; returns the note text through *note.
Sign DecideSign(int ncid, int varid, const std::vector<float>& values, std::string* note) {
  const std::string name = VarName(ncid, varid);
  const std::string lower = Lower(name);
  const std::string positive = Lower(TextAtt(ncid, varid, "positive").value_or(""));
  if (positive == "up" || positive == "down") {
    *note = absl::StrCat("positive ", positive, " (attribute positive=\"", positive, "\" on '",
                         name, "')");
    return positive == "up" ? Sign::kUp : Sign::kDown;
  }
  const std::string sn = Lower(TextAtt(ncid, varid, "standard_name").value_or(""));
  if (const Sign s = StandardNameSign(sn); s != Sign::kUnknown) {
    *note = absl::StrCat(s == Sign::kUp ? "positive up" : "positive down", " (standard_name ", sn,
                         " on '", name, "')");
    return s;
  }
  if (IsUpName(lower)) {
    *note = absl::StrCat("positive up (variable name '", name, "')");
    return Sign::kUp;
  }
  // Rule 4: by FindVariable's choice, the variable now has a depth-like name.
  size_t n_pos = 0;
  size_t n_finite = 0;
  for (float v : values) {
    if (std::isnan(v)) continue;
    ++n_finite;
    if (v > 0) ++n_pos;
  }
  const bool down = n_finite > 0 && 2 * n_pos >= n_finite;
  *note = absl::StrFormat(
      "%s (no positive attribute or known standard_name; depth-like name '%s' with %d of %d "
      "finite values > 0: %s)",
      down ? "positive down" : "positive up", name, static_cast<int>(n_pos),
      static_cast<int>(n_finite), down ? "at least half, read as depths" : "fewer than half");
  return down ? Sign::kDown : Sign::kUp;
}

}  // namespace

absl::StatusOr<Bathymetry> ReadBathymetry(const std::string& path) {
  absl::StatusOr<int> ncid_or = OpenForRead(path);
  if (!ncid_or.ok()) return ncid_or.status();
  const int ncid = *ncid_or;
  NcCloser closer(ncid);
  const std::string base = std::filesystem::path(path).filename().string();

  absl::StatusOr<int> varid_or = FindVariable(ncid, path);
  if (!varid_or.ok()) return varid_or.status();
  const int varid = *varid_or;
  const std::string var_name = VarName(ncid, varid);

  int dims[2] = {-1, -1};
  nc_inq_vardimid(ncid, varid, dims);
  const AxisKind k0 = ClassifyDim(ncid, dims[0]);
  const AxisKind k1 = ClassifyDim(ncid, dims[1]);
  bool lat_first = true;
  if (k0 == AxisKind::kLat && k1 == AxisKind::kLon) {
    lat_first = true;
  } else if (k0 == AxisKind::kLon && k1 == AxisKind::kLat) {
    lat_first = false;
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": variable '", var_name, "' dimensions (", DimName(ncid, dims[0]), ", ",
                     DimName(ncid, dims[1]), ") are not one latitude and one longitude"));
  }
  const int lat_dim = lat_first ? dims[0] : dims[1];
  const int lon_dim = lat_first ? dims[1] : dims[0];
  absl::StatusOr<RegularAxis> lat = ReadAxis(ncid, lat_dim, /*is_lon=*/false, path);
  if (!lat.ok()) return lat.status();
  absl::StatusOr<RegularAxis> lon = ReadAxis(ncid, lon_dim, /*is_lon=*/true, path);
  if (!lon.ok()) return lon.status();

  // Western edge into [-180, 180): a 0-360 cut east of 180E lines up with -180..180 grids.
  double lon0 = lon->x0;
  while (lon0 >= 180.0) lon0 -= 360.0;
  while (lon0 < -180.0) lon0 += 360.0;
  absl::StatusOr<LonLatGrid> grid =
      LonLatGrid::Create(lon0, lat->x0, lon->dx, lat->dx, lon->n, lat->n);
  if (!grid.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", grid.status().message()));
  }

  const size_t n = grid->size();
  std::vector<double> raw(n);  // doubles hold every stored type exactly, and the fill values
  const int rc = nc_get_var_double(ncid, varid, raw.data());
  if (rc != NC_NOERR) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": cannot read '", var_name, "': ", nc_strerror(rc)));
  }
  const std::optional<double> fill = FirstNumAtt(ncid, varid, "_FillValue");
  const std::optional<double> missing = FirstNumAtt(ncid, varid, "missing_value");
  const double scale = FirstNumAtt(ncid, varid, "scale_factor").value_or(1.0);
  const double offset = FirstNumAtt(ncid, varid, "add_offset").value_or(0.0);
  auto is_fill = [](double v, const std::optional<double>& f) {
    return f.has_value() && (v == *f || (std::isnan(*f) && std::isnan(v)));
  };

  // Reorder into (lat south-to-north, lon west-to-east) and decode.
  std::vector<float> decoded(n);
  const int nlat = lat->n;
  const int nlon = lon->n;
  for (int j = 0; j < nlat; ++j) {
    const int fj = lat->reversed ? nlat - 1 - j : j;
    for (int i = 0; i < nlon; ++i) {
      const int fi = lon->reversed ? nlon - 1 - i : i;
      const size_t src =
          lat_first ? static_cast<size_t>(fj) * nlon + fi : static_cast<size_t>(fi) * nlat + fj;
      const double v = raw[src];
      float out = kNanF;
      if (!is_fill(v, fill) && !is_fill(v, missing) && std::isfinite(v)) {
        const double d = v * scale + offset;
        if (std::abs(d) < kHugeFill) out = static_cast<float>(d);
      }
      decoded[grid->index(i, j)] = out;
    }
  }

  Bathymetry b;
  b.grid = *grid;
  b.source = absl::StrCat(base, ":", var_name);
  const Sign sign = DecideSign(ncid, varid, decoded, &b.sign_convention_note);
  if (sign == Sign::kDown) {
    for (float& v : decoded) v = -v;
    absl::StrAppend(&b.sign_convention_note, "; negated to elevation positive up");
  }
  b.elevation_m = std::move(decoded);
  return b;
}

}  // namespace hh
