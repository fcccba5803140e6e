#include "server/ingest/nc_dims.h"

#include <netcdf.h>

#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "server/ingest/errors.h"
#include "server/ingest/nc_decode.h"
#include "server/ingest/netcdf/netcdf_util.h"

namespace hh::ingest {

using netcdf_util::TextAtt;

// The coordinate variable named like the dimension, or -1.
int CoordVar(int ncid, int dimid) {
  int varid = -1;
  if (nc_inq_varid(ncid, DimName(ncid, dimid).c_str(), &varid) != NC_NOERR) return -1;
  return varid;
}

AxisKind ClassifyDim(int ncid, int dimid) {
  const std::string lower = absl::AsciiStrToLower(DimName(ncid, dimid));
  if (lower == "time" || lower == "t") return AxisKind::kTime;
  if (lower == "lat" || lower == "latitude") return AxisKind::kLat;
  if (lower == "lon" || lower == "longitude") return AxisKind::kLon;
  const int varid = CoordVar(ncid, dimid);
  if (varid < 0) return AxisKind::kOther;
  const std::string sn = Normalized(TextAtt(ncid, varid, "standard_name").value_or(""));
  const std::string axis = Normalized(TextAtt(ncid, varid, "axis").value_or(""));
  const std::string units = Normalized(UnitsAtt(ncid, varid).value_or(""));
  if (sn == "time" || axis == "t" || units.find(" since ") != std::string::npos) {
    return AxisKind::kTime;
  }
  // Projected X/Y (metres or km, e.g. polar stereographic) are never longitudes or latitudes.
  static const char* const kLengthUnits[] = {"m",         "km",         "meter",     "meters",
                                             "metre",     "metres",     "kilometer", "kilometers",
                                             "kilometre", "kilometres", "100 km",    "1000 m"};
  for (const char* u : kLengthUnits) {
    if (units == u) return AxisKind::kOther;
  }
  if (sn.starts_with("projection_") || sn.starts_with("grid_")) return AxisKind::kOther;
  if (sn == "latitude" || axis == "y" || units == "degrees_north") return AxisKind::kLat;
  if (sn == "longitude" || axis == "x" || units == "degrees_east") return AxisKind::kLon;
  return AxisKind::kOther;
}

std::vector<int> VarDims(int ncid, int varid) {
  int ndims = 0;
  nc_inq_varndims(ncid, varid, &ndims);
  std::vector<int> dims(ndims);
  if (ndims > 0) nc_inq_vardimid(ncid, varid, dims.data());
  return dims;
}

std::string DimList(int ncid, const std::vector<int>& dims) {
  std::vector<std::string> names;
  for (int d : dims) names.push_back(DimName(ncid, d));
  return absl::StrCat("(", absl::StrJoin(names, ", "), ")");
}

size_t DimLen(int ncid, int dimid) {
  size_t len = 0;
  nc_inq_dimlen(ncid, dimid, &len);
  return len;
}

// Names that may hold u's 2-D coordinates: its `coordinates` attribute, then the usual names.
std::vector<std::string> CoordCandidates(int ncid, int uid) {
  std::vector<std::string> names =
      absl::StrSplit(TextAtt(ncid, uid, "coordinates").value_or(""), ' ', absl::SkipEmpty());
  for (const char* n : {"lat", "lon", "latitude", "longitude", "nav_lat", "nav_lon"}) {
    names.push_back(n);
  }
  return names;
}

// True if a variable named in u's `coordinates` attribute (or lat/lon/latitude/longitude) is 2-D.
bool HasCurvilinearCoords(int ncid, int uid) {
  for (const std::string& n : CoordCandidates(ncid, uid)) {
    int varid = -1;
    if (nc_inq_varid(ncid, n.c_str(), &varid) != NC_NOERR) continue;
    if (VarDims(ncid, varid).size() == 2) return true;
  }
  return false;
}

absl::StatusOr<std::vector<double>> ReadCoordValues(int ncid, int dimid, const std::string& path,
                                                    bool* is_float) {
  const int varid = CoordVar(ncid, dimid);
  const std::string name = DimName(ncid, dimid);
  if (varid < 0) {
    return IngestError(IngestReason::kMissingVariable,
                       absl::StrCat(path, ": no coordinate variable for dimension '", name, "'"));
  }
  nc_type type = NC_NAT;
  nc_inq_vartype(ncid, varid, &type);
  *is_float = type == NC_FLOAT;
  std::vector<double> x(DimLen(ncid, dimid));
  if (!x.empty()) {
    if (const int rc = nc_get_var_double(ncid, varid, x.data()); rc != NC_NOERR) {
      return IngestError(IngestReason::kTruncated, absl::StrCat(path, ": cannot read coordinate '",
                                                                name, "': ", nc_strerror(rc)));
    }
  }
  return x;
}

// Index of the level nearest the surface along an extra dimension.
size_t SurfaceLevel(int ncid, int dimid) {
  const int varid = CoordVar(ncid, dimid);
  const size_t len = DimLen(ncid, dimid);
  if (varid < 0 || len == 0) return 0;
  std::vector<double> z(len);
  if (nc_get_var_double(ncid, varid, z.data()) != NC_NOERR) return 0;
  size_t best = 0;
  for (size_t k = 1; k < len; ++k) {
    if (std::isfinite(z[k]) && !(std::abs(z[k]) >= std::abs(z[best]))) best = k;
  }
  return best;
}

int Find2dCoord(int ncid, int uid, bool want_lat) {
  for (const std::string& n : CoordCandidates(ncid, uid)) {
    int varid = -1;
    if (nc_inq_varid(ncid, n.c_str(), &varid) != NC_NOERR) continue;
    if (VarDims(ncid, varid).size() != 2) continue;
    const std::string sn = Normalized(TextAtt(ncid, varid, "standard_name").value_or(""));
    const std::string units = Normalized(UnitsAtt(ncid, varid).value_or(""));
    const std::string lower = absl::AsciiStrToLower(n);
    const bool is_lat = sn == "latitude" || units == "degrees_north" ||
                        (sn.empty() && lower.find("lat") != std::string::npos);
    const bool is_lon = sn == "longitude" || units == "degrees_east" ||
                        (sn.empty() && lower.find("lon") != std::string::npos);
    if (want_lat ? is_lat : is_lon) return varid;
  }
  return -1;
}

}  // namespace hh::ingest
