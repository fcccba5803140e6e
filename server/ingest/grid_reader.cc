#include "server/ingest/grid_reader.h"

#include <netcdf.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "server/ingest/cgrid.h"
#include "server/ingest/curvilinear.h"
#include "server/ingest/errors.h"
#include "server/ingest/limits.h"
#include "server/ingest/nc_decode.h"
#include "server/ingest/nc_dims.h"
#include "server/ingest/netcdf/netcdf_util.h"
#include "server/planning/common/time_util.h"

namespace hh::ingest {
namespace {

using netcdf_util::TextAtt;

std::optional<double> ParseDateText(const std::string& text) {
  if (absl::StatusOr<double> t = ParseRfc3339(text); t.ok()) return *t;
  // "YYYY-MM-DD[ HH:MM:SS]" as CF reference dates.
  if (absl::StatusOr<CfTimeUnits> u = ParseCfTimeUnits(absl::StrCat("seconds since ", text));
      u.ok()) {
    return u->reference_unix_s;
  }
  return std::nullopt;
}

// The longitude (want_lat false) or latitude variable named in a variable's `coordinates`
// attribute, or -1.
int NamedCoord(int ncid, int varid, bool want_lat) {
  for (absl::string_view n :
       absl::StrSplit(TextAtt(ncid, varid, "coordinates").value_or(""), ' ', absl::SkipEmpty())) {
    int id = -1;
    if (nc_inq_varid(ncid, std::string(n).c_str(), &id) != NC_NOERR) continue;
    const std::string sn = Normalized(TextAtt(ncid, id, "standard_name").value_or(""));
    const std::string units = Normalized(UnitsAtt(ncid, id).value_or(""));
    const std::string lower = absl::AsciiStrToLower(n);
    const bool lat = sn == "latitude" || units == "degrees_north" ||
                     (sn.empty() && lower.find("lat") != std::string::npos);
    const bool lon = sn == "longitude" || units == "degrees_east" ||
                     (sn.empty() && lower.find("lon") != std::string::npos);
    if (want_lat ? lat : lon) return id;
  }
  return -1;
}

// STAGGERED_GRID when u and v name different lon/lat variables (`coordinates`) whose values
// differ: a C-grid with u and v on their own points, whatever the dimensions are called.
absl::Status CheckCollocated(int ncid, const std::string& path, int uid, int vid) {
  std::string where[2];
  double max_diff = 0;
  bool differ = false;
  for (bool want_lat : {false, true}) {
    const int cu = NamedCoord(ncid, uid, want_lat), cv = NamedCoord(ncid, vid, want_lat);
    if (cu < 0 || cv < 0) return absl::OkStatus();
    absl::StrAppend(&where[0], want_lat ? "/" : "", VarName(ncid, cu));
    absl::StrAppend(&where[1], want_lat ? "/" : "", VarName(ncid, cv));
    if (cu == cv) continue;
    size_t nu = 1, nv = 1;
    for (int d : VarDims(ncid, cu)) nu *= DimLen(ncid, d);
    for (int d : VarDims(ncid, cv)) nv *= DimLen(ncid, d);
    if (nu != nv) {
      differ = true;
      continue;
    }
    std::vector<double> a(nu), b(nv);
    if (nc_get_var_double(ncid, cu, a.data()) != NC_NOERR ||
        nc_get_var_double(ncid, cv, b.data()) != NC_NOERR) {
      return IngestError(IngestReason::kTruncated,
                         absl::StrCat(path, ": cannot read the coordinates of '",
                                      VarName(ncid, uid), "' and '", VarName(ncid, vid), "'"));
    }
    for (size_t q = 0; q < nu; ++q) {
      double d = std::abs(a[q] - b[q]);
      if (!want_lat) d = std::abs(std::remainder(a[q] - b[q], 360.0));
      if (std::isfinite(d)) max_diff = std::max(max_diff, d);
    }
  }
  if (!differ && max_diff <= 1e-5) return absl::OkStatus();
  return IngestError(
      IngestReason::kStaggeredGrid,
      absl::StrFormat(
          "%s: unsupported: staggered C-grid ('%s' on %s, '%s' on %s, %s): u and v "
          "are not on the same points (NEMO U/V points, ROMS/CROCO u/v points), and no "
          "T-point coordinates to average them onto were found (2-D nav_lon/nav_lat, "
          "glamt/gphit or lon_rho/lat_rho halfway between them); add those, interpolate "
          "both onto one set of points first, or name collocated variables with "
          "--u-var/--v-var",
          path, VarName(ncid, uid), where[0], VarName(ncid, vid), where[1],
          differ ? "of different sizes" : absl::StrFormat("up to %.3g deg apart", max_diff)));
}

// A variable by name: the exact name, else the first one equal to it ignoring
// case (`U`, `UVEL`); -1 if none.
int FindVarNoCase(int ncid, const std::string& name) {
  int varid = -1;
  if (nc_inq_varid(ncid, name.c_str(), &varid) == NC_NOERR) return varid;
  const std::string lower = absl::AsciiStrToLower(name);
  int nvars = 0;
  nc_inq_nvars(ncid, &nvars);
  for (int id = 0; id < nvars; ++id) {
    if (absl::AsciiStrToLower(VarName(ncid, id)) == lower) return id;
  }
  return -1;
}

// UNSUPPORTED for an unstructured mesh: a UGRID mesh_topology variable, a `mesh`/`location`
// attribute on u, or u with one spatial dimension along which both a lon and a lat variable run.
absl::Status CheckNotUnstructured(int ncid, const std::string& path, int uid) {
  bool mesh = TextAtt(ncid, uid, "mesh").has_value() || TextAtt(ncid, uid, "location").has_value();
  int nvars = 0;
  nc_inq_nvars(ncid, &nvars);
  for (int id = 0; id < nvars && !mesh; ++id) {
    mesh = Normalized(TextAtt(ncid, id, "cf_role").value_or("")) == "mesh_topology";
  }
  std::vector<int> spatial;
  for (int d : VarDims(ncid, uid)) {
    if (ClassifyDim(ncid, d) != AxisKind::kTime && DimLen(ncid, d) > 1) spatial.push_back(d);
  }
  if (!mesh && spatial.size() == 1) {  // lon and lat both along u's one spatial dimension
    bool lon = false, lat = false;
    for (int id = 0; id < nvars; ++id) {
      if (id == uid || VarDims(ncid, id) != spatial) continue;
      const std::string lower = absl::AsciiStrToLower(VarName(ncid, id));
      lon = lon || lower.find("lon") != std::string::npos || lower == "x";
      lat = lat || lower.find("lat") != std::string::npos || lower == "y";
    }
    mesh = lon && lat;
  }
  if (!mesh) return absl::OkStatus();
  return IngestError(IngestReason::kUnsupported,
                     absl::StrCat(path, ": '", VarName(ncid, uid),
                                  "' is on an unstructured mesh: unsupported: unstructured mesh "
                                  "(FESOM, ADCIRC, FVCOM, SCHISM, …); interpolate it onto a "
                                  "regular or curvilinear lon/lat grid first (e.g. cdo remapbil)"));
}

}  // namespace

bool HasVar(int ncid, const char* name) { return FindVarNoCase(ncid, name) >= 0; }

absl::StatusOr<int> FindVelocity(int ncid, const std::string& path,
                                 const std::string& explicit_name, const VelocityLookup& lookup) {
  int varid = -1;
  if (!explicit_name.empty()) {
    if ((varid = FindVarNoCase(ncid, explicit_name)) >= 0) return varid;
    return IngestError(IngestReason::kMissingVariable,
                       absl::StrCat(path, ": no variable '", explicit_name, "' (requested as the ",
                                    lookup.direction, " current)"));
  }
  int nvars = 0;
  nc_inq_nvars(ncid, &nvars);
  for (const std::string& want : lookup.standard_names) {
    for (int id = 0; id < nvars; ++id) {
      if (Normalized(TextAtt(ncid, id, "standard_name").value_or("")) == want) return id;
    }
  }
  for (const std::vector<std::string>& words : lookup.standard_name_words) {
    for (int id = 0; id < nvars; ++id) {
      const std::string sn = Normalized(TextAtt(ncid, id, "standard_name").value_or(""));
      const bool all = std::all_of(words.begin(), words.end(), [&sn](const std::string& w) {
        return sn.find(w) != std::string::npos;
      });
      if (all && !sn.empty()) return id;
    }
  }
  for (const std::string& name : lookup.names) {
    if (nc_inq_varid(ncid, name.c_str(), &varid) == NC_NOERR) return varid;
  }
  for (const std::string& name : lookup.names) {  // `U`, `UVEL`: known names in another case
    if ((varid = FindVarNoCase(ncid, name)) >= 0) return varid;
  }
  const std::string by_standard_name =
      lookup.standard_names.empty()
          ? ""
          : absl::StrCat(" and standard_name ", absl::StrJoin(lookup.standard_names, ", "));
  return IngestError(
      IngestReason::kMissingVariable,
      absl::StrCat(path, ": no ", lookup.direction, " current variable (looked for ",
                   absl::StrJoin(lookup.names, ", "), by_standard_name, "; use --u-var/--v-var)"));
}

std::string ProductName(int ncid, const std::string& fallback) {
  for (const char* att : {"product_id", "product", "source", "title"}) {
    const std::string v(absl::StripAsciiWhitespace(TextAtt(ncid, NC_GLOBAL, att).value_or("")));
    if (!v.empty()) return v;
  }
  return fallback;
}

std::optional<double> ReferenceTime(int ncid) {
  for (const char* name : {"forecast_reference_time", "time_run", "reftime"}) {
    int varid = -1;
    if (nc_inq_varid(ncid, name, &varid) != NC_NOERR) continue;
    absl::StatusOr<std::vector<double>> t = ReadTimes(ncid, varid, "");
    if (t.ok() && !t->empty()) return t->front();
  }
  for (const char* att : {"forecast_reference_time", "time_origin", "field_date"}) {
    if (std::optional<std::string> text = TextAtt(ncid, NC_GLOBAL, att)) {
      if (std::optional<double> t = ParseDateText(std::string(absl::StripAsciiWhitespace(*text)))) {
        return t;
      }
    }
  }
  return std::nullopt;
}

absl::Status SpeedError(const std::string& path, int ncid, int varid, double value, size_t k) {
  return IngestError(IngestReason::kSpeedOutOfRange,
                     absl::StrFormat("%s: '%s' is %g m/s at time step %d (limit %g m/s; wrong "
                                     "units or undeclared fill value?)",
                                     path, VarName(ncid, varid), value, k, kMaxCurrentMps));
}

SliceReader::SliceReader(int ncid, int varid, const std::vector<int>& dims, int pos_y, size_t ny,
                         int pos_x, size_t nx, int pos_time, int pos_other, double unit_scale,
                         std::string path, const ReadOptions& options)
    : ncid_(ncid),
      varid_(varid),
      pos_time_(pos_time),
      pos_other_(pos_other),
      pos_outer_(std::min(pos_y, pos_x)),
      ny_(ny),
      nx_(nx),
      start_(dims.size(), 0),
      count_(dims.size(), 1),
      buf_(ny * nx),
      packing_(ReadPacking(ncid, varid, unit_scale)),
      path_(std::move(path)),
      options_(options) {
  count_[pos_y] = ny;
  count_[pos_x] = nx;
  if (pos_other >= 0) start_[pos_other] = SurfaceLevel(ncid, dims[pos_other]);
  std::vector<size_t> stride(dims.size(), 1);
  for (int d = static_cast<int>(dims.size()) - 2; d >= 0; --d) {
    stride[d] = stride[d + 1] * count_[d + 1];
  }
  stride_y_ = stride[pos_y];
  stride_x_ = stride[pos_x];
}

absl::Status SliceReader::CheckChunks() {
  chunks_checked_ = true;
  int storage = NC_CONTIGUOUS;
  std::vector<size_t> chunks(start_.size(), 0);
  nc_type type = NC_NAT;
  size_t element_bytes = 0;
  if (nc_inq_var_chunking(ncid_, varid_, &storage, chunks.data()) != NC_NOERR ||
      storage != NC_CHUNKED || nc_inq_vartype(ncid_, varid_, &type) != NC_NOERR ||
      nc_inq_type(ncid_, type, nullptr, &element_bytes) != NC_NOERR) {
    return absl::OkStatus();  // Contiguous (or netCDF-3): a read decodes only what it asks for.
  }
  chunk_outer_ = chunks[pos_outer_];
  return CheckChunkSize(path_, VarName(ncid_, varid_), chunks, element_bytes,
                        options_.max_decoded_bytes);
}

absl::Status SliceReader::Read(size_t k, std::vector<double>* out) {
  if (!chunks_checked_) {
    if (absl::Status s = CheckChunks(); !s.ok()) return s;
  }
  if (pos_time_ >= 0) start_[pos_time_] = k;
  // Bands along the outer spatial dimension: contiguous in buf_ (the other dimensions of a
  // slice have length 1), whole chunks each, at most max_cells_per_read values unless one chunk
  // row is more.
  const size_t outer_len = count_[pos_outer_];
  const size_t inner_len = outer_len == 0 ? 0 : ny_ * nx_ / outer_len;
  size_t rows = outer_len;
  if (options_.max_cells_per_read > 0 && inner_len > 0) {
    rows = std::max<size_t>(1, options_.max_cells_per_read / inner_len);
    if (chunk_outer_ > 1 && rows < outer_len) {
      rows = std::max(chunk_outer_, rows / chunk_outer_ * chunk_outer_);
    }
  }
  std::vector<size_t> start = start_, count = count_;
  for (size_t r0 = 0; r0 < outer_len; r0 += rows) {
    if (absl::Status s = CheckDeadline(options_.deadline, path_, options_.now); !s.ok()) return s;
    start[pos_outer_] = r0;
    count[pos_outer_] = std::min(rows, outer_len - r0);
    const int rc =
        nc_get_vara_double(ncid_, varid_, start.data(), count.data(), buf_.data() + r0 * inner_len);
    if (rc != NC_NOERR) {
      return IngestError(IngestReason::kTruncated,
                         absl::StrFormat("%s: cannot read '%s' at time step %d: %s", path_,
                                         VarName(ncid_, varid_), k, nc_strerror(rc)));
    }
  }
  out->resize(ny_ * nx_);
  for (size_t j = 0; j < ny_; ++j) {
    for (size_t i = 0; i < nx_; ++i) {
      (*out)[j * nx_ + i] = Decode(buf_[j * stride_y_ + i * stride_x_], packing_);
    }
  }
  return absl::OkStatus();
}

absl::Status SliceReader::SpeedError(double value, size_t k) const {
  return ::hh::ingest::SpeedError(path_, ncid_, varid_, value, k);
}

VectorFrame FrameFromStandardName(const std::string& standard_name) {
  const std::string sn = Normalized(standard_name);
  if (sn.starts_with("grid_eastward") || sn.starts_with("grid_northward"))
    return VectorFrame::kGrid;
  for (absl::string_view w : absl::StrSplit(sn, '_')) {
    if (w == "x" || w == "y") return VectorFrame::kGrid;
  }
  if (sn.find("eastward") != std::string::npos || sn.find("northward") != std::string::npos) {
    return VectorFrame::kEastNorth;
  }
  return VectorFrame::kUnknown;
}

bool DeclaresFillLand(int ncid) {
  return Normalized(TextAtt(ncid, NC_GLOBAL, "land_encoding").value_or("")) == "fill";
}

void NoteZeroLand(size_t count, std::vector<std::pair<std::string, std::string>>* meta) {
  if (count == 0) return;
  size_t total = count;
  for (auto& [k, val] : *meta) {
    if (k == "ingest.zero_land_nodes") {
      total += std::strtoull(val.c_str(), nullptr, 10);
      val = absl::StrCat(total);
      return;
    }
  }
  meta->emplace_back("ingest.zero_land_nodes", absl::StrCat(total));
  meta->emplace_back("ingest.zero_land_rule",
                     "u = v = 0 at every time step taken as land (override: --zero-is-water)");
}

absl::StatusOr<Forecast> FinishForecast(int ncid, const std::string& path, const LonLatGrid& grid,
                                        std::vector<double> times, std::vector<float> u,
                                        std::vector<float> v, const std::string& source,
                                        const ReadOptions& options) {
  Forecast f;
  f.source = source;
  f.product = ProductName(ncid, source);
  const std::string base = std::filesystem::path(path).filename().string();
  absl::StatusOr<FlowField> flow =
      FlowField::Create(grid, std::move(times), std::move(u), std::move(v), base);
  if (!flow.ok()) {
    return IngestError(IngestReason::kUnsupported,
                       absl::StrCat(path, ": ", flow.status().message()));
  }
  if (flow->land_fraction() >= 1.0) {
    return IngestError(IngestReason::kAllLand,
                       absl::StrCat(path, ": no ocean node (every current value is fill or NaN)"));
  }
  f.flow = std::move(*flow);
  f.files = {path};
  if (options.issued_unix_s) {
    f.issue_unix_s = *options.issued_unix_s;
  } else if (std::optional<double> ref = ReferenceTime(ncid)) {
    f.issue_unix_s = *ref;
  } else {
    f.issue_unix_s = f.flow.times_unix_s().front();
  }
  return f;
}

absl::StatusOr<std::vector<double>> ReadValidTimes(int ncid, const std::vector<int>& dims,
                                                   int pos_time, const std::string& path,
                                                   const std::string& uname,
                                                   const ReadOptions& options) {
  int tvar = -1;
  if (pos_time >= 0) {
    tvar = CoordVar(ncid, dims[pos_time]);
  } else if (nc_inq_varid(ncid, "time", &tvar) != NC_NOERR || !VarDims(ncid, tvar).empty()) {
    tvar = -1;
  }
  if (tvar < 0) {
    if (options.valid_time_unix_s) return std::vector<double>{*options.valid_time_unix_s};
    return IngestError(IngestReason::kBadTime,
                       absl::StrCat(path, ": no time coordinate for '", uname,
                                    "' (a mean field: give its time with --valid-time)"));
  }
  absl::StatusOr<std::vector<double>> times =
      ReadTimes(ncid, tvar, path, options.time_units, options.time_origin_unix_s);
  if (!times.ok()) return times.status();
  if (absl::Status s = CheckTimeOrder(*times, path); !s.ok()) return s;
  return times;
}

namespace {

// The declared shape of u (time steps, then the two spatial dimensions: lat and lon when
// classified, else the last two others; a depth-like extra dimension is read at one level)
// against options.max_decoded_bytes, before anything is allocated or read.
absl::Status CheckDeclaredSize(int ncid, const std::string& path, const std::string& uname,
                               const std::vector<int>& dims, const ReadOptions& options) {
  if (options.max_decoded_bytes <= 0 || dims.size() < 2) return absl::OkStatus();
  uint64_t nt = 1;
  std::vector<uint64_t> lat, lon, other;
  for (int d : dims) {
    const uint64_t len = DimLen(ncid, d);
    switch (ClassifyDim(ncid, d)) {
      case AxisKind::kTime:
        nt *= std::max<uint64_t>(len, 1);
        break;
      case AxisKind::kLat:
        lat.push_back(len);
        break;
      case AxisKind::kLon:
        lon.push_back(len);
        break;
      case AxisKind::kOther:
        other.push_back(len);
        break;
    }
  }
  std::vector<uint64_t> spatial;
  if (lat.size() == 1 && lon.size() == 1) {
    spatial = {lat[0], lon[0]};
  } else {
    for (uint64_t len : lat) spatial.push_back(len);
    for (uint64_t len : lon) spatial.push_back(len);
    for (uint64_t len : other) spatial.push_back(len);
    if (spatial.size() > 2) spatial.erase(spatial.begin(), spatial.end() - 2);
  }
  if (spatial.size() < 2) return absl::OkStatus();  // refused later as bad dimensions
  return CheckDecodedSize(path, uname, nt, spatial[0], spatial[1], options.max_decoded_bytes);
}

}  // namespace

VectorFrame FrameFromVariableNames(const std::string& u_name, const std::string& v_name) {
  const auto tokens = [](const std::string& name) {
    std::vector<std::string> out;
    for (absl::string_view t : absl::StrSplit(absl::AsciiStrToLower(name), '_')) {
      out.emplace_back(t);
    }
    return out;
  };
  const auto has = [](const std::vector<std::string>& ts, std::initializer_list<const char*> any) {
    for (const std::string& t : ts) {
      for (const char* a : any) {
        if (t == a) return true;
      }
    }
    return false;
  };
  const std::vector<std::string> u = tokens(u_name), v = tokens(v_name);
  if (has(u, {"eastward", "east", "e"}) && has(v, {"northward", "north", "n"})) {
    return VectorFrame::kEastNorth;
  }
  if ((has(u, {"x"}) && has(v, {"y"})) || (has(u, {"xi"}) && has(v, {"eta"})) ||
      (has(u, {"grid"}) && has(v, {"grid"}))) {
    return VectorFrame::kGrid;
  }
  return VectorFrame::kUnknown;
}

absl::StatusOr<Forecast> ReadWithLookups(int ncid, const std::string& path, const VelocityLookup& u,
                                         const VelocityLookup& v, const std::string& source,
                                         const ReadOptions& options) {
  absl::StatusOr<int> uid = FindVelocity(ncid, path, options.u_var, u);
  if (!uid.ok()) return uid.status();
  absl::StatusOr<int> vid = FindVelocity(ncid, path, options.v_var, v);
  if (!vid.ok()) {
    if (IngestReasonName(vid.status()) != "MISSING_VARIABLE") return vid.status();
    return IngestError(IngestReason::kMissingVariable,  // NEMO grid_U: v is in grid_V
                       absl::StrCat(vid.status().message(), "; if '", VarName(ncid, *uid),
                                    "' has its v in another file (NEMO grid_U and grid_V), pass "
                                    "--v-file FILE and the mesh with --mesh FILE"));
  }
  return ReadGridded(ncid, path, *uid, *vid, source, options);
}

absl::StatusOr<Forecast> ReadGridded(int ncid, const std::string& path, int uid, int vid,
                                     const std::string& source, const ReadOptions& options) {
  const std::string uname = VarName(ncid, uid), vname = VarName(ncid, vid);
  const std::vector<int> dims = VarDims(ncid, uid);
  if (VarDims(ncid, vid) != dims && IsRomsCGrid(ncid, uid, vid)) {
    return ReadRomsCGrid(ncid, path, uid, vid, source, options);
  }
  if (VarDims(ncid, vid) != dims) {
    return IngestError(
        IngestReason::kStaggeredGrid,
        absl::StrCat(path, ": unsupported: staggered grid ('", uname, "' ", DimList(ncid, dims),
                     ", '", vname, "' ", DimList(ncid, VarDims(ncid, vid)),
                     "): a C-grid is destaggered when the file has 2-D lon_rho/lat_rho "
                     "(ROMS/CROCO, u on Ny x (Nx-1) and v on (Ny-1) x Nx of them) or, for NEMO, "
                     "with --mesh FILE (T points); otherwise interpolate u and v onto one set "
                     "of points (rho or T points) first, or name collocated variables with "
                     "--u-var/--v-var (e.g. ROMS u_eastward/v_northward)"));
  }
  if (absl::Status s = CheckDeclaredSize(ncid, path, uname, dims, options); !s.ok()) return s;
  if (absl::Status s = CheckNotUnstructured(ncid, path, uid); !s.ok()) return s;
  std::optional<CGrid> cgrid;  // u and v on their own points, with T points to average onto
  absl::Status collocated = CheckCollocated(ncid, path, uid, vid);
  if (!collocated.ok()) {
    if (IngestReasonName(collocated) == "STAGGERED_GRID") {
      cgrid = FindCGrid(ncid, NamedCoord(ncid, uid, false), NamedCoord(ncid, uid, true),
                        NamedCoord(ncid, vid, false), NamedCoord(ncid, vid, true));
    }
    if (!cgrid) return collocated;
  }
  VectorFrame frame = VectorFrame::kUnknown;
  if (options.vector_frame == "east-north") {
    frame = VectorFrame::kEastNorth;
  } else if (options.vector_frame == "grid") {
    frame = VectorFrame::kGrid;
  } else if (options.vector_frame == "auto" || options.vector_frame.empty()) {
    const VectorFrame fu = FrameFromStandardName(TextAtt(ncid, uid, "standard_name").value_or(""));
    const VectorFrame fv = FrameFromStandardName(TextAtt(ncid, vid, "standard_name").value_or(""));
    if (fu != fv && fu != VectorFrame::kUnknown && fv != VectorFrame::kUnknown) {
      return IngestError(IngestReason::kUnsupported,
                         absl::StrCat(path, ": '", uname, "' and '", vname,
                                      "' disagree on their frame (one east/north, one "
                                      "grid-relative by standard_name); fix the standard_name "
                                      "or pass --vector-frame east-north|grid"));
    }
    frame = fu != VectorFrame::kUnknown ? fu : fv;
  } else {
    return IngestError(IngestReason::kUnsupported,
                       absl::StrCat(path, ": unknown vector frame '", options.vector_frame,
                                    "' (need --vector-frame auto, east-north or grid)"));
  }
  absl::StatusOr<double> uscale = VelocityScale(ncid, uid, path);
  if (!uscale.ok()) return uscale.status();
  absl::StatusOr<double> vscale = VelocityScale(ncid, vid, path);
  if (!vscale.ok()) return vscale.status();

  const int ndims = static_cast<int>(dims.size());
  int pos_time = -1, pos_lat = -1, pos_lon = -1, pos_other = -1;
  bool bad_dims = ndims < 2 || ndims > 4;
  for (int d = 0; d < ndims && !bad_dims; ++d) {
    int* slot = &pos_other;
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
        break;
    }
    if (*slot >= 0) bad_dims = true;
    *slot = d;
  }
  if (pos_lat < 0 || pos_lon < 0) {
    if (!cgrid) {  // lon/lat from a grid_mapping, or POP's ULONG/ULAT (mapped_grid.h)
      absl::StatusOr<std::optional<Coords2d>> computed = ComputedCoords(ncid, path, uid);
      if (!computed.ok()) return computed.status();
      if (*computed) {
        if (frame == VectorFrame::kUnknown && !(*computed)->mapping.empty()) {
          // No standard_name on a grid_mapping grid: the names may say; else refuse.
          frame = FrameFromVariableNames(uname, vname);
          if (frame == VectorFrame::kUnknown) {
            return IngestError(
                IngestReason::kUnsupported,
                absl::StrCat(path, ": '", uname, "' and '", vname, "' on the ",
                             (*computed)->mapping,
                             " grid_mapping have no standard_name, and their names do not say "
                             "whether they are along the projection's x/y axes or east/north: "
                             "pass --vector-frame grid (along x/y, usual for model output on a "
                             "projection) or --vector-frame east-north, or set their "
                             "standard_name (sea_water_x_/y_velocity or "
                             "eastward_/northward_sea_water_velocity)"));
          }
          (*computed)->meta.emplace_back(
              "ingest.vector_frame_rule",
              absl::StrCat(frame == VectorFrame::kGrid ? "grid-relative" : "east/north",
                           ", from the names '", uname, "'/'", vname,
                           "' (no standard_name; override: --vector-frame)"));
        }
        return ReadCurvilinear(ncid, path, uid, vid, dims, *uscale, *vscale, frame, source, options,
                               nullptr, &**computed);
      }
    }
    if (cgrid || HasCurvilinearCoords(ncid, uid)) {
      return ReadCurvilinear(ncid, path, uid, vid, dims, *uscale, *vscale, frame, source, options,
                             cgrid ? &*cgrid : nullptr);
    }
    bad_dims = true;
  }
  if (cgrid) return collocated;  // never read a C-grid as collocated
  if (bad_dims) {
    return IngestError(IngestReason::kUnsupported,
                       absl::StrCat(path, ": '", uname, "' has dimensions ", DimList(ncid, dims),
                                    ", expected (time, [depth,] lat, lon)"));
  }
  if (pos_other >= 0 && DimLen(ncid, dims[pos_other]) == 0) {
    return IngestError(IngestReason::kUnsupported,
                       absl::StrCat(path, ": dimension '", DimName(ncid, dims[pos_other]), "' of '",
                                    uname, "' is empty"));
  }

  absl::StatusOr<std::vector<double>> times =
      ReadValidTimes(ncid, dims, pos_time, path, uname, options);
  if (!times.ok()) return times.status();

  bool lat_float = false, lon_float = false;
  absl::StatusOr<std::vector<double>> lat = ReadCoordValues(ncid, dims[pos_lat], path, &lat_float);
  if (!lat.ok()) return lat.status();
  absl::StatusOr<std::vector<double>> lon = ReadCoordValues(ncid, dims[pos_lon], path, &lon_float);
  if (!lon.ok()) return lon.status();
  absl::StatusOr<RegularAxis> ax_lat =
      FitRegularAxis(std::move(*lat), false, lat_float, path, "latitude");
  if (!ax_lat.ok()) return ax_lat.status();
  absl::StatusOr<RegularAxis> ax_lon =
      FitRegularAxis(std::move(*lon), true, lon_float, path, "longitude");
  if (!ax_lon.ok()) return ax_lon.status();
  absl::StatusOr<LonLatGrid> grid =
      LonLatGrid::Create(ax_lon->x0, ax_lat->x0, ax_lon->dx, ax_lat->dx, ax_lon->n, ax_lat->n);
  if (!grid.ok()) {
    return IngestError(IngestReason::kUnsupported,
                       absl::StrCat(path, ": ", grid.status().message()));
  }

  // Read one time slice (surface level) at a time, in the variable's own dimension order.
  const size_t n = grid->size();
  const size_t nt = times->size();
  const size_t file_nlon = DimLen(ncid, dims[pos_lon]);
  std::vector<double> file_slice;
  std::vector<float> uv[2];
  // On a lon/lat grid, grid-relative components are east/north: CF's x_/y_ components are
  // positive towards increasing coordinate values (east, north), whatever the storage order.
  for (int c = 0; c < 2; ++c) {
    SliceReader reader(ncid, c == 0 ? uid : vid, dims, pos_lat, DimLen(ncid, dims[pos_lat]),
                       pos_lon, file_nlon, pos_time, pos_other, c == 0 ? *uscale : *vscale, path,
                       options);
    uv[c].resize(nt * n);
    for (size_t k = 0; k < nt; ++k) {
      if (absl::Status s = reader.Read(k, &file_slice); !s.ok()) return s;
      float* slice = uv[c].data() + k * n;
      for (int j = 0; j < ax_lat->n; ++j) {
        const size_t jj = ax_lat->file_index[j];
        for (int i = 0; i < ax_lon->n; ++i) {
          const double value = file_slice[jj * file_nlon + ax_lon->file_index[i]];
          if (std::abs(value) > kMaxCurrentMps) return reader.SpeedError(value, k);
          slice[grid->index(i, j)] = static_cast<float>(value);
        }
      }
    }
  }

  return FinishForecast(ncid, path, *grid, std::move(*times), std::move(uv[0]), std::move(uv[1]),
                        source, options);
}

}  // namespace hh::ingest
