#include "server/ingest/cgrid.h"

#include <netcdf.h>

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "server/ingest/curvilinear.h"
#include "server/ingest/errors.h"
#include "server/ingest/file_check.h"
#include "server/ingest/grid_reader.h"
#include "server/ingest/limits.h"
#include "server/ingest/nc_decode.h"
#include "server/ingest/nc_dims.h"
#include "server/ingest/netcdf/netcdf_util.h"

namespace hh::ingest {
namespace {

using netcdf_util::TextAtt;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// A 2-D array read from a variable's last two dimensions (index 0 of the others).
struct Array2 {
  int varid = -1;
  size_t ny = 0, nx = 0;
  std::vector<double> values;
  bool empty() const { return varid < 0; }
};

// The variable `name` of ncid read as an Array2; empty when absent. TRUNCATED if unreadable.
absl::StatusOr<Array2> ReadLast2(int ncid, const char* name, const std::string& path) {
  Array2 a;
  if (nc_inq_varid(ncid, name, &a.varid) != NC_NOERR) return Array2{};
  const std::vector<int> dims = VarDims(ncid, a.varid);
  if (dims.size() < 2) return Array2{};
  const size_t nd = dims.size();
  a.ny = DimLen(ncid, dims[nd - 2]);
  a.nx = DimLen(ncid, dims[nd - 1]);
  std::vector<size_t> start(nd, 0), count(nd, 1);
  count[nd - 2] = a.ny;
  count[nd - 1] = a.nx;
  a.values.resize(a.ny * a.nx);
  if (!a.values.empty() &&
      nc_get_vara_double(ncid, a.varid, start.data(), count.data(), a.values.data()) != NC_NOERR) {
    return IngestError(IngestReason::kTruncated, absl::StrCat(path, ": cannot read '", name, "'"));
  }
  return a;
}

// The first of `names` present, read; empty if none.
absl::StatusOr<Array2> ReadFirst(int ncid, std::initializer_list<const char*> names,
                                 const std::string& path) {
  for (const char* n : names) {
    absl::StatusOr<Array2> a = ReadLast2(ncid, n, path);
    if (!a.ok() || !a->empty()) return a;
  }
  return Array2{};
}

// A face or centre mask: open / water where above 0.5 (fill or NaN: closed).
bool Open(const Array2& mask, size_t q) {
  return mask.empty() || (std::isfinite(mask.values[q]) && mask.values[q] > 0.5);
}

// A velocity variable's dimensions: the last two are (y, x); before them a time dimension and at
// most one other (a level).
struct FaceDims {
  std::vector<int> dims;
  int pos_y = -1, pos_x = -1, pos_time = -1, pos_other = -1;
  size_t ny = 0, nx = 0;
};

absl::StatusOr<FaceDims> SplitDims(int ncid, int varid, const std::string& path) {
  FaceDims f;
  f.dims = VarDims(ncid, varid);
  const int nd = static_cast<int>(f.dims.size());
  if (nd < 2 || nd > 4) {
    return IngestError(IngestReason::kUnsupported,
                       absl::StrCat(path, ": '", VarName(ncid, varid), "' has dimensions ",
                                    DimList(ncid, f.dims), ", expected (time, [level,] y, x)"));
  }
  f.pos_y = nd - 2;
  f.pos_x = nd - 1;
  f.ny = DimLen(ncid, f.dims[nd - 2]);
  f.nx = DimLen(ncid, f.dims[nd - 1]);
  for (int d = 0; d < nd - 2; ++d) {
    if (ClassifyDim(ncid, f.dims[d]) == AxisKind::kTime && f.pos_time < 0) {
      f.pos_time = d;
    } else if (f.pos_other < 0) {
      f.pos_other = d;
    } else {
      return IngestError(IngestReason::kUnsupported,
                         absl::StrCat(path, ": '", VarName(ncid, varid), "' has dimensions ",
                                      DimList(ncid, f.dims), ", expected (time, [level,] y, x)"));
    }
  }
  return f;
}

// All nt steps of one face component (nt * ny * nx, m/s): closed faces (mask 0) are 0, an open
// face above kMaxCurrentMps is SPEED_OUT_OF_RANGE. `last_level`: a level dimension is read at
// its last index (ROMS s_rho), else at its surface level (nc_dims.h). *level says which.
absl::Status ReadFaces(int ncid, int varid, const FaceDims& fd, size_t nt, const Array2& mask,
                       bool last_level, const std::string& path, const ReadOptions& options,
                       std::vector<double>* out, std::string* level) {
  absl::StatusOr<double> scale = VelocityScale(ncid, varid, path);
  if (!scale.ok()) return scale.status();
  SliceReader reader(ncid, varid, fd.dims, fd.pos_y, fd.ny, fd.pos_x, fd.nx, fd.pos_time,
                     fd.pos_other, *scale, path, options);
  if (fd.pos_other >= 0) {
    const int dim = fd.dims[fd.pos_other];
    const size_t len = DimLen(ncid, dim);
    const size_t k = last_level && len > 0 ? len - 1 : SurfaceLevel(ncid, dim);
    reader.SetLevel(k);
    *level = absl::StrFormat("level %d of %d along '%s' (%s)", k + 1, len, DimName(ncid, dim),
                             last_level ? "the last: the surface of s-levels" : "the surface");
  } else {
    *level = absl::StrCat("'", VarName(ncid, varid), "' has no level dimension (read as it is)");
  }
  const size_t ns = fd.ny * fd.nx;
  out->resize(nt * ns);
  std::vector<double> slice;
  for (size_t k = 0; k < nt; ++k) {
    if (absl::Status s = reader.Read(k, &slice); !s.ok()) return s;  // Checks the deadline.
    for (size_t q = 0; q < ns; ++q) {
      double x = slice[q];
      if (!Open(mask, q)) {
        x = 0;
      } else if (std::abs(x) > kMaxCurrentMps) {
        return reader.SpeedError(x, k);
      }
      (*out)[k * ns + q] = x;
    }
  }
  return absl::OkStatus();
}

// The faces' frame (cgrid.h): grid-relative unless the standard_names or options say east/north.
absl::StatusOr<VectorFrame> FaceFrame(int ncu, int uid, int ncv, int vid, const std::string& path,
                                      const ReadOptions& options) {
  if (options.vector_frame == "east-north") return VectorFrame::kEastNorth;
  if (options.vector_frame == "grid") return VectorFrame::kGrid;
  if (options.vector_frame != "auto" && !options.vector_frame.empty()) {
    return IngestError(IngestReason::kUnsupported,
                       absl::StrCat(path, ": unknown vector frame '", options.vector_frame,
                                    "' (need --vector-frame auto, east-north or grid)"));
  }
  const VectorFrame fu = FrameFromStandardName(TextAtt(ncu, uid, "standard_name").value_or(""));
  const VectorFrame fv = FrameFromStandardName(TextAtt(ncv, vid, "standard_name").value_or(""));
  if (fu != fv && fu != VectorFrame::kUnknown && fv != VectorFrame::kUnknown) {
    return IngestError(IngestReason::kUnsupported,
                       absl::StrCat(path, ": '", VarName(ncu, uid), "' and '", VarName(ncv, vid),
                                    "' disagree on their frame (one east/north, one grid-relative "
                                    "by standard_name); fix the standard_name or pass "
                                    "--vector-frame east-north|grid"));
  }
  const VectorFrame f = fu != VectorFrame::kUnknown ? fu : fv;
  return f == VectorFrame::kUnknown ? VectorFrame::kGrid : f;  // faces are along the grid axes
}

// u and v faces onto the ny x nx centres, step by step; centres with mask 0 are land.
void Destagger(const std::vector<double>& uf, const FaceDims& fu, int u_di,
               const std::vector<double>& vf, const FaceDims& fv, int v_dj, int ny, int nx,
               size_t nt, const Array2& centre_mask, SourceField* field) {
  const size_t ns = static_cast<size_t>(ny) * nx;
  const size_t nsu = fu.ny * fu.nx, nsv = fv.ny * fv.nx;
  field->u.resize(nt * ns);
  field->v.resize(nt * ns);
  for (size_t k = 0; k < nt; ++k) {
    AverageFaces(uf.data() + k * nsu, static_cast<int>(fu.ny), static_cast<int>(fu.nx), 0, u_di, ny,
                 nx, field->u.data() + k * ns);
    AverageFaces(vf.data() + k * nsv, static_cast<int>(fv.ny), static_cast<int>(fv.nx), v_dj, 0, ny,
                 nx, field->v.data() + k * ns);
    for (size_t q = 0; q < ns; ++q) {
      if (!Open(centre_mask, q)) field->u[k * ns + q] = field->v[k * ns + q] = kNan;
    }
  }
}

std::string MaskNames(std::initializer_list<const Array2*> masks, int ncid) {
  std::string out;
  for (const Array2* m : masks) {
    if (!m->empty()) absl::StrAppend(&out, out.empty() ? "" : ", ", VarName(ncid, m->varid));
  }
  return out.empty() ? "none" : out;
}

absl::Status ShapeError(const std::string& what, const Array2& a, size_t ny, size_t nx,
                        const std::string& fix) {
  return IngestError(IngestReason::kGridMismatch,
                     absl::StrFormat("%s is %d x %d, the centre points are %d x %d: %s", what, a.ny,
                                     a.nx, ny, nx, fix));
}

// The side of the T points that faces lie on (FaceSide), from face coordinates `flon`/`flat`
// when given: NEMO's own (+1) when they are missing or are the T points themselves.
absl::StatusOr<int> Side(const Array2& flon, const Array2& flat, const Array2& tlon,
                         const Array2& tlat, int dj, int di, const std::string& what) {
  if (flon.empty() || flat.empty() || flon.ny != tlon.ny || flon.nx != tlon.nx ||
      flat.ny != tlon.ny || flat.nx != tlon.nx) {
    return 1;
  }
  const int ny = static_cast<int>(tlon.ny), nx = static_cast<int>(tlon.nx);
  const int side = FaceSide(flon.values, flat.values, tlon.values, tlat.values, ny, nx, dj, di);
  if (side != 0) return side;
  double diff = 0;
  for (size_t q = 0; q < tlon.values.size(); ++q) {
    const double d = std::abs(std::remainder(flon.values[q] - tlon.values[q], 360.0)) +
                     std::abs(flat.values[q] - tlat.values[q]);
    if (std::isfinite(d)) diff = std::max(diff, d);
  }
  if (diff <= 1e-5) return 1;  // the file carries the T coordinates: NEMO's faces
  return IngestError(IngestReason::kGridMismatch,
                     absl::StrCat(what,
                                  " are not halfway between the T points of the mesh: is --mesh "
                                  "the mesh_mask or coordinates file of this configuration?"));
}

// ROMS/CROCO face coordinates (lon_u/lat_u or lon_v/lat_v, when the file has them) must follow
// the C-grid convention the reader assumes: face (j, i) halfway between rho(j, i) and
// rho(j + dj, i + di). Refused (GRID_MISMATCH) when their shape is not the face array's or when
// more than 10 % of the faces between two valid rho points are off the midpoint by more than a
// quarter of the distance between those rho points.
absl::Status CheckRomsFaces(int ncid, const std::string& path, const Array2& rlon,
                            const Array2& rlat, const char* lon_name, const char* lat_name, int dj,
                            int di) {
  absl::StatusOr<Array2> flon = ReadLast2(ncid, lon_name, path);
  if (!flon.ok()) return flon.status();
  absl::StatusOr<Array2> flat = ReadLast2(ncid, lat_name, path);
  if (!flat.ok()) return flat.status();
  if (flon->empty() || flat->empty()) return absl::OkStatus();
  const size_t fny = rlon.ny - dj, fnx = rlon.nx - di;
  for (const Array2* a : {&*flon, &*flat}) {
    if (a->ny != fny || a->nx != fnx) {
      return ShapeError(absl::StrCat(path, ": '", VarName(ncid, a->varid), "'"), *a, fny, fnx,
                        "ROMS/CROCO face coordinates must be on their own points (u: Ny x "
                        "(Nx - 1), v: (Ny - 1) x Nx of lon_rho)");
    }
  }
  size_t checked = 0, off = 0, first = 0;
  double want_lon = 0, want_lat = 0;
  for (size_t j = 0; j < fny; ++j) {
    for (size_t i = 0; i < fnx; ++i) {
      const size_t a = j * rlon.nx + i, b = (j + dj) * rlon.nx + (i + di), q = j * fnx + i;
      const double lo0 = rlon.values[a], la0 = rlat.values[a];
      const double dlon = std::remainder(rlon.values[b] - lo0, 360.0);
      const double dlat = rlat.values[b] - la0;
      const double c = std::cos((la0 + 0.5 * dlat) * kDegToRad);
      const double cell = std::hypot(dlon * c, dlat);
      if (!std::isfinite(cell) || cell <= 0 || !std::isfinite(flon->values[q]) ||
          !std::isfinite(flat->values[q])) {
        continue;
      }
      const double mlon = lo0 + 0.5 * dlon, mlat = la0 + 0.5 * dlat;
      const double e =
          std::hypot(std::remainder(flon->values[q] - mlon, 360.0) * c, flat->values[q] - mlat);
      ++checked;
      if (e > 0.25 * cell) {
        if (off++ == 0) {
          first = q;
          want_lon = mlon;
          want_lat = mlat;
        }
      }
    }
  }
  if (checked == 0 || off * 10 <= checked) return absl::OkStatus();
  const char* face = di == 1 ? "u" : "v";
  return IngestError(
      IngestReason::kGridMismatch,
      absl::StrFormat("%s: '%s'/'%s' do not follow the ROMS/CROCO C-grid (%s(j, i) halfway "
                      "between rho(j, i) and rho(%s)): %d of %d %s points are off, the first "
                      "%s(%d, %d) at (%.5f, %.5f) instead of (%.5f, %.5f); the file's %s points "
                      "do not fit lon_rho/lat_rho: interpolate u and v onto the rho points "
                      "first, or fix %s/%s",
                      path, lon_name, lat_name, face, di == 1 ? "j, i + 1" : "j + 1, i", off,
                      checked, face, face, first / fnx, first % fnx, flon->values[first],
                      flat->values[first], want_lon, want_lat, face, lon_name, lat_name));
}

absl::StatusOr<int> OpenOrSame(const std::string& path, const std::string& same_as, int same_id,
                               std::vector<std::unique_ptr<netcdf_util::NcCloser>>* closers) {
  if (path == same_as) return same_id;
  absl::StatusOr<int> ncid = OpenChecked(path);
  if (!ncid.ok()) return ncid.status();
  closers->push_back(std::make_unique<netcdf_util::NcCloser>(*ncid));
  return *ncid;
}

}  // namespace

void AverageFaces(const double* face, int fny, int fnx, int dj, int di, int ny, int nx, double* t) {
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int jj = j - dj, ii = i - di;
      const bool in = j < fny && i < fnx && jj >= 0 && jj < fny && ii >= 0 && ii < fnx;
      t[static_cast<size_t>(j) * nx + i] = in ? 0.5 * (face[static_cast<size_t>(j) * fnx + i] +
                                                       face[static_cast<size_t>(jj) * fnx + ii])
                                              : kNan;
    }
  }
}

bool WantsNemoCGrid(const ReadOptions& options) {
  return !options.v_file.empty() || !options.mesh_file.empty();
}

bool IsRomsCGrid(int ncid, int uid, int vid) {
  int lon = -1, lat = -1;
  if (nc_inq_varid(ncid, "lon_rho", &lon) != NC_NOERR ||
      nc_inq_varid(ncid, "lat_rho", &lat) != NC_NOERR) {
    return false;
  }
  const std::vector<int> rho = VarDims(ncid, lon), ud = VarDims(ncid, uid), vd = VarDims(ncid, vid);
  if (rho.size() != 2 || VarDims(ncid, lat) != rho || ud.size() < 2 || vd.size() < 2) return false;
  const size_t ny = DimLen(ncid, rho[0]), nx = DimLen(ncid, rho[1]);
  return DimLen(ncid, ud[ud.size() - 2]) == ny && DimLen(ncid, ud.back()) + 1 == nx &&
         DimLen(ncid, vd[vd.size() - 2]) + 1 == ny && DimLen(ncid, vd.back()) == nx;
}

absl::StatusOr<Forecast> ReadRomsCGrid(int ncid, const std::string& path, int uid, int vid,
                                       const std::string& source, const ReadOptions& options) {
  absl::StatusOr<FaceDims> fu = SplitDims(ncid, uid, path);
  if (!fu.ok()) return fu.status();
  absl::StatusOr<FaceDims> fv = SplitDims(ncid, vid, path);
  if (!fv.ok()) return fv.status();
  absl::StatusOr<Array2> lon = ReadLast2(ncid, "lon_rho", path);
  if (!lon.ok()) return lon.status();
  absl::StatusOr<Array2> lat = ReadLast2(ncid, "lat_rho", path);
  if (!lat.ok()) return lat.status();
  const size_t ny = lon->ny, nx = lon->nx;
  if (absl::Status s = CheckRomsFaces(ncid, path, *lon, *lat, "lon_u", "lat_u", 0, 1); !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckRomsFaces(ncid, path, *lon, *lat, "lon_v", "lat_v", 1, 0); !s.ok()) {
    return s;
  }
  Array2 masks[3];
  const char* const kMasks[3] = {"mask_rho", "mask_u", "mask_v"};
  const size_t shape[3][2] = {{ny, nx}, {fu->ny, fu->nx}, {fv->ny, fv->nx}};
  for (int m = 0; m < 3; ++m) {
    absl::StatusOr<Array2> a = ReadLast2(ncid, kMasks[m], path);
    if (!a.ok()) return a.status();
    if (!a->empty() && (a->ny != shape[m][0] || a->nx != shape[m][1])) {
      return ShapeError(absl::StrCat(path, ": '", kMasks[m], "'"), *a, shape[m][0], shape[m][1],
                        "a ROMS/CROCO mask must be on its own points (rho, u or v)");
    }
    masks[m] = std::move(*a);
  }
  const std::string uname = VarName(ncid, uid);
  absl::StatusOr<std::vector<double>> times =
      ReadValidTimes(ncid, fu->dims, fu->pos_time, path, uname, options);
  if (!times.ok()) return times.status();
  if (absl::Status s =
          CheckDecodedSize(path, uname, times->size(), ny, nx, options.max_decoded_bytes);
      !s.ok()) {
    return s;
  }
  absl::StatusOr<VectorFrame> frame = FaceFrame(ncid, uid, ncid, vid, path, options);
  if (!frame.ok()) return frame.status();
  SourceField field;
  field.ny = static_cast<int>(ny);
  field.nx = static_cast<int>(nx);
  if (*frame == VectorFrame::kGrid) {
    int aid = -1;
    if (nc_inq_varid(ncid, "angle", &aid) == NC_NOERR &&
        VarDims(ncid, aid) == VarDims(ncid, lon->varid)) {
      absl::StatusOr<std::vector<double>> a = ReadAngle(ncid, aid, path);
      if (!a.ok()) return a.status();
      field.angle_rad = std::move(*a);
    }
  }
  const size_t nt = times->size();
  std::vector<double> uf, vf;
  std::string level, vlevel;
  if (absl::Status s = ReadFaces(ncid, uid, *fu, nt, masks[1], true, path, options, &uf, &level);
      !s.ok()) {
    return s;
  }
  if (absl::Status s = ReadFaces(ncid, vid, *fv, nt, masks[2], true, path, options, &vf, &vlevel);
      !s.ok()) {
    return s;
  }
  // u(j, i) lies between rho(j, i) and rho(j, i + 1), v(j, i) between rho(j, i) and rho(j + 1, i).
  Destagger(uf, *fu, 1, vf, *fv, 1, field.ny, field.nx, nt, masks[0], &field);
  field.valid =
      ValidCoordinates(ncid, lon->varid, lat->varid, lon->values, lat->values, field.ny, field.nx);
  field.lon = std::move(lon->values);
  field.lat = std::move(lat->values);
  field.times = std::move(*times);
  field.meta.emplace_back("ingest.destaggered",
                          absl::StrCat("ROMS/CROCO C-grid: '", uname, "' and '", VarName(ncid, vid),
                                       "' averaged from the u and v points onto the interior "
                                       "points of lon_rho/lat_rho"));
  field.meta.emplace_back("ingest.level", level);
  field.meta.emplace_back("ingest.cgrid_masks", MaskNames({&masks[0], &masks[1], &masks[2]}, ncid));
  return FinishCurvilinear(ncid, path, std::move(field), *frame, source, options);
}

absl::StatusOr<Forecast> ReadNemoCGrid(const std::vector<std::string>& paths,
                                       const ReadOptions& options) {
  if (paths.size() != 1) {
    // Several U files per cycle: kept refused (pairing U and V files by time is the user's
    // knowledge), with the commands that join them.
    std::vector<std::string> shown;
    for (size_t k = 0; k < paths.size() && k < 6; ++k) shown.push_back(paths[k]);
    if (paths.size() > 6) shown.push_back("...");
    const std::string mesh = options.mesh_file.empty() ? "" : " --mesh " + options.mesh_file;
    return IngestError(
        IngestReason::kUnsupported,
        absl::StrFormat("--v-file/--mesh go with one U file, got %d files: join the U files along "
                        "time first, `ncrcat %s grid_U_joined.nc`, the V files the same way "
                        "(`ncrcat V_FILE... grid_V_joined.nc`, in the same order), then "
                        "`hitchhike ingest grid_U_joined.nc --v-file grid_V_joined.nc%s ...`",
                        paths.size(), absl::StrJoin(shown, " "), mesh));
  }
  const std::string& upath = paths[0];
  const std::string vpath = options.v_file.empty() ? upath : options.v_file;
  const std::string mpath = options.mesh_file.empty() ? upath : options.mesh_file;
  absl::StatusOr<int> ncu = OpenChecked(upath);
  if (!ncu.ok()) return ncu.status();
  netcdf_util::NcCloser ucloser(*ncu);
  std::vector<std::unique_ptr<netcdf_util::NcCloser>> closers;
  absl::StatusOr<int> ncv = OpenOrSame(vpath, upath, *ncu, &closers);
  if (!ncv.ok()) return ncv.status();
  absl::StatusOr<int> ncm = mpath == vpath ? ncv : OpenOrSame(mpath, upath, *ncu, &closers);
  if (!ncm.ok()) return ncm.status();

  const VelocityLookup ulook{
      .standard_names = {"sea_water_x_velocity", "surface_sea_water_x_velocity",
                         "x_sea_water_velocity", "eastward_sea_water_velocity",
                         "surface_eastward_sea_water_velocity"},
      .standard_name_words = {},
      .names = {"uo", "uos", "vozocrtx", "sozocrtx", "ssu", "u"},
      .direction = "eastward (or grid-x)"};
  const VelocityLookup vlook{
      .standard_names = {"sea_water_y_velocity", "surface_sea_water_y_velocity",
                         "y_sea_water_velocity", "northward_sea_water_velocity",
                         "surface_northward_sea_water_velocity"},
      .standard_name_words = {},
      .names = {"vo", "vos", "vomecrty", "somecrty", "ssv", "v"},
      .direction = "northward (or grid-y)"};
  absl::StatusOr<int> uid = FindVelocity(*ncu, upath, options.u_var, ulook);
  if (!uid.ok()) return uid.status();
  absl::StatusOr<int> vid = FindVelocity(*ncv, vpath, options.v_var, vlook);
  if (!vid.ok()) {
    if (!options.v_file.empty()) return vid.status();
    return IngestError(IngestReason::kMissingVariable,
                       absl::StrCat(vid.status().message(),
                                    "; if v is in its own file (NEMO grid_V), pass it with "
                                    "--v-file FILE"));
  }
  const std::string uname = VarName(*ncu, *uid), vname = VarName(*ncv, *vid);
  absl::StatusOr<FaceDims> fu = SplitDims(*ncu, *uid, upath);
  if (!fu.ok()) return fu.status();
  absl::StatusOr<FaceDims> fv = SplitDims(*ncv, *vid, vpath);
  if (!fv.ok()) return fv.status();

  // T points and masks from the mesh (or the U file).
  absl::StatusOr<Array2> tlon = ReadFirst(*ncm, {"glamt", "nav_lon_t"}, mpath);
  if (!tlon.ok()) return tlon.status();
  absl::StatusOr<Array2> tlat = ReadFirst(*ncm, {"gphit", "nav_lat_t"}, mpath);
  if (!tlat.ok()) return tlat.status();
  if ((tlon->empty() || tlat->empty()) && !options.mesh_file.empty()) {
    tlon = ReadLast2(*ncm, "nav_lon", mpath);
    if (!tlon.ok()) return tlon.status();
    tlat = ReadLast2(*ncm, "nav_lat", mpath);
    if (!tlat.ok()) return tlat.status();
  }
  if (tlon->empty() || tlat->empty()) {
    return IngestError(
        IngestReason::kMissingVariable,
        absl::StrCat(mpath, ": no T-point coordinates (glamt/gphit",
                     options.mesh_file.empty() ? "" : " or nav_lon/nav_lat",
                     ") for the NEMO C-grid; pass the configuration's mesh_mask or coordinates "
                     "file with --mesh FILE"));
  }
  const size_t ny = tlon->ny, nx = tlon->nx;
  const std::string fix = absl::StrCat(
      "pass the mesh_mask or coordinates file of the run that "
      "wrote '",
      uname, "' (--mesh), and its V file (--v-file)");
  if (tlat->ny != ny || tlat->nx != nx) {
    return ShapeError(absl::StrCat(mpath, ": gphit"), *tlat, ny, nx, fix);
  }
  for (const auto& [what, fd] : {std::make_pair(absl::StrCat(upath, ": '", uname, "'"), &*fu),
                                 std::make_pair(absl::StrCat(vpath, ": '", vname, "'"), &*fv)}) {
    if (fd->ny != ny || fd->nx != nx) {
      Array2 a;
      a.ny = fd->ny;
      a.nx = fd->nx;
      return ShapeError(what, a, ny, nx, fix);
    }
  }
  Array2 masks[3];
  const char* const kMasks[3][2] = {
      {"tmask", "tmaskutil"}, {"umask", "umaskutil"}, {"vmask", "vmaskutil"}};
  for (int m = 0; m < 3; ++m) {
    absl::StatusOr<Array2> a = ReadFirst(*ncm, {kMasks[m][0], kMasks[m][1]}, mpath);
    if (!a.ok()) return a.status();
    if (!a->empty() && (a->ny != ny || a->nx != nx)) {
      return ShapeError(absl::StrCat(mpath, ": '", kMasks[m][0], "'"), *a, ny, nx, fix);
    }
    masks[m] = std::move(*a);
  }
  // Which side of the T points the faces are on.
  absl::StatusOr<Array2> ulon = ReadLast2(*ncm, "glamu", mpath);
  absl::StatusOr<Array2> ulat = ReadLast2(*ncm, "gphiu", mpath);
  absl::StatusOr<Array2> vlon = ReadLast2(*ncm, "glamv", mpath);
  absl::StatusOr<Array2> vlat = ReadLast2(*ncm, "gphiv", mpath);
  for (const auto* a : {&ulon, &ulat, &vlon, &vlat}) {
    if (!a->ok()) return a->status();
  }
  auto own = [](int ncid, int varid, bool want_lat, const std::string& p) {
    const int id = Find2dCoord(ncid, varid, want_lat);
    return id < 0 ? absl::StatusOr<Array2>(Array2{})
                  : ReadLast2(ncid, VarName(ncid, id).c_str(), p);
  };
  if (ulon->empty() || ulat->empty()) {
    ulon = own(*ncu, *uid, false, upath);
    ulat = own(*ncu, *uid, true, upath);
  }
  if (vlon->empty() || vlat->empty()) {
    vlon = own(*ncv, *vid, false, vpath);
    vlat = own(*ncv, *vid, true, vpath);
  }
  for (const auto* a : {&ulon, &ulat, &vlon, &vlat}) {
    if (!a->ok()) return a->status();
  }
  absl::StatusOr<int> u_di =
      Side(*ulon, *ulat, *tlon, *tlat, 0, 1, absl::StrCat("the U points of '", uname, "'"));
  if (!u_di.ok()) return u_di.status();
  absl::StatusOr<int> v_dj =
      Side(*vlon, *vlat, *tlon, *tlat, 1, 0, absl::StrCat("the V points of '", vname, "'"));
  if (!v_dj.ok()) return v_dj.status();

  absl::StatusOr<std::vector<double>> times =
      ReadValidTimes(*ncu, fu->dims, fu->pos_time, upath, uname, options);
  if (!times.ok()) return times.status();
  absl::StatusOr<std::vector<double>> vtimes =
      ReadValidTimes(*ncv, fv->dims, fv->pos_time, vpath, vname, options);
  if (!vtimes.ok()) return vtimes.status();
  if (*vtimes != *times) {
    return IngestError(IngestReason::kGridMismatch,
                       absl::StrFormat("%s has %d time steps, %s %d, or at other times: pass the "
                                       "V file of the same run and period with --v-file",
                                       upath, times->size(), vpath, vtimes->size()));
  }
  if (absl::Status s =
          CheckDecodedSize(upath, uname, times->size(), ny, nx, options.max_decoded_bytes);
      !s.ok()) {
    return s;
  }
  absl::StatusOr<VectorFrame> frame = FaceFrame(*ncu, *uid, *ncv, *vid, upath, options);
  if (!frame.ok()) return frame.status();
  const size_t nt = times->size();
  std::vector<double> uf, vf;
  std::string level, vlevel;
  if (absl::Status s = ReadFaces(*ncu, *uid, *fu, nt, masks[1], false, upath, options, &uf, &level);
      !s.ok()) {
    return s;
  }
  if (absl::Status s =
          ReadFaces(*ncv, *vid, *fv, nt, masks[2], false, vpath, options, &vf, &vlevel);
      !s.ok()) {
    return s;
  }
  SourceField field;
  field.ny = static_cast<int>(ny);
  field.nx = static_cast<int>(nx);
  Destagger(uf, *fu, *u_di, vf, *fv, *v_dj, field.ny, field.nx, nt, masks[0], &field);
  field.valid = ValidCoordinates(*ncm, tlon->varid, tlat->varid, tlon->values, tlat->values,
                                 field.ny, field.nx);
  field.lon = std::move(tlon->values);
  field.lat = std::move(tlat->values);
  field.times = std::move(*times);
  field.meta.emplace_back(
      "ingest.destaggered",
      absl::StrFormat("NEMO C-grid: '%s' (%s) and '%s' (%s) averaged from their faces (%s, %s) "
                      "onto the T points of %s",
                      uname, upath, vname, vpath, *u_di > 0 ? "east" : "west",
                      *v_dj > 0 ? "north" : "south", mpath));
  field.meta.emplace_back("ingest.level", level);
  field.meta.emplace_back("ingest.cgrid_masks", MaskNames({&masks[0], &masks[1], &masks[2]}, *ncm));
  return FinishCurvilinear(*ncu, upath, std::move(field), *frame,
                           options.source == "auto" ? "cf" : options.source, options);
}

}  // namespace hh::ingest
