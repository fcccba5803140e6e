#include "server/ingest/curvilinear.h"

#include <netcdf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/ingest/cgrid.h"
#include "server/ingest/errors.h"
#include "server/ingest/grid_reader.h"
#include "server/ingest/land_mask.h"
#include "server/ingest/limits.h"
#include "server/ingest/nc_decode.h"
#include "server/ingest/nc_dims.h"
#include "server/ingest/netcdf/netcdf_util.h"
#include "server/ingest/regrid.h"

namespace hh::ingest {

// 1 where a node's coordinates can be used: finite, not the coordinate's _FillValue or
// missing_value, |lat| <= 90, |lon| <= 720, and not (0, 0) unless a neighbour lies within 2 deg
// of it (a real node at the origin has close neighbours; an eliminated land processor's block of
// (0, 0) points has none).
std::vector<uint8_t> ValidCoordinates(int ncid, int lon_id, int lat_id,
                                      const std::vector<double>& lon,
                                      const std::vector<double>& lat, int ny, int nx) {
  std::vector<double> fill;
  for (int id : {lon_id, lat_id}) {
    if (id < 0) continue;  // computed coordinates (mapped_grid.h), not NC_GLOBAL
    for (const char* att : {"_FillValue", "missing_value"}) {
      for (double f : netcdf_util::NumAtt(ncid, id, att)) fill.push_back(f);
    }
  }
  auto is_fill = [&fill](double x) {
    for (double f : fill) {
      if (x == f || x == static_cast<double>(static_cast<float>(f))) return true;
    }
    return false;
  };
  const size_t n = lon.size();
  std::vector<uint8_t> valid(n, 1);
  for (size_t q = 0; q < n; ++q) {
    valid[q] = std::isfinite(lon[q]) && std::isfinite(lat[q]) && !is_fill(lon[q]) &&
               !is_fill(lat[q]) && std::abs(lat[q]) <= 90 && std::abs(lon[q]) <= 720;
  }
  auto origin = [&](size_t q) { return lon[q] == 0 && lat[q] == 0; };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const size_t q = static_cast<size_t>(j) * nx + i;
      if (!valid[q] || !origin(q)) continue;
      bool near = false;
      const int nb[4][2] = {{j, i - 1}, {j, i + 1}, {j - 1, i}, {j + 1, i}};
      for (const auto& [jj, ii] : nb) {
        if (jj < 0 || jj >= ny || ii < 0 || ii >= nx) continue;
        const size_t p = static_cast<size_t>(jj) * nx + ii;
        near = near || (valid[p] && !origin(p) && std::hypot(lon[p], lat[p]) < 2.0);
      }
      valid[q] = near;
    }
  }
  return valid;
}

namespace {

// A unit vector on the sphere.
struct V3 {
  double x, y, z;
};
V3 Unit(double lon_deg, double lat_deg) {
  const double lo = lon_deg * kDegToRad, la = lat_deg * kDegToRad;
  return {std::cos(la) * std::cos(lo), std::cos(la) * std::sin(lo), std::sin(la)};
}

// The grid's i axis (di = 1) or j axis (dj = 1) at node (j, i) as a 3-D vector: central
// differences of the nodes' unit vectors `unit`, second-order one-sided at edges or next to
// invalid nodes. False where no neighbour along that axis is valid.
bool AxisVector(const std::vector<V3>& unit, const std::vector<uint8_t>& valid, int ny, int nx,
                int j, int i, int dj, int di, V3* d) {
  auto at = [&](int k) -> std::optional<V3> {
    const int jj = j + k * dj, ii = i + k * di;
    if (jj < 0 || jj >= ny || ii < 0 || ii >= nx) return std::nullopt;
    const size_t q = static_cast<size_t>(jj) * nx + ii;
    if (!valid[q]) return std::nullopt;
    return unit[q];
  };
  const std::optional<V3> p0 = at(0), pm = at(-1), pp = at(1);
  if (pm && pp) {
    *d = {pp->x - pm->x, pp->y - pm->y, pp->z - pm->z};
  } else if (pp) {
    if (const std::optional<V3> p2 = at(2)) {
      *d = {-3 * p0->x + 4 * pp->x - p2->x, -3 * p0->y + 4 * pp->y - p2->y,
            -3 * p0->z + 4 * pp->z - p2->z};
    } else {
      *d = {pp->x - p0->x, pp->y - p0->y, pp->z - p0->z};
    }
  } else if (pm) {
    if (const std::optional<V3> m2 = at(-2)) {
      *d = {3 * p0->x - 4 * pm->x + m2->x, 3 * p0->y - 4 * pm->y + m2->y,
            3 * p0->z - 4 * pm->z + m2->z};
    } else {
      *d = {p0->x - pm->x, p0->y - pm->y, p0->z - pm->z};
    }
  } else {
    return false;
  }
  return true;
}

// A 2-D variable named `angle` (any case) on the coordinates' dimensions, or -1.
int AngleVar(int ncid, const std::vector<int>& cdims) {
  int nvars = 0;
  nc_inq_nvars(ncid, &nvars);
  for (int id = 0; id < nvars; ++id) {
    if (absl::AsciiStrToLower(VarName(ncid, id)) == "angle" && VarDims(ncid, id) == cdims) {
      return id;
    }
  }
  return -1;
}

// Per source node: cos and sin of the i axis' angle from east, and +1 / -1 for a right- / left-
// handed grid (the j axis 90 deg counter-clockwise / clockwise of the i axis). NaN cos where the
// direction cannot be known.
struct Rotation {
  std::vector<double> cos, sin, hand;
};

Rotation GridRotation(const std::vector<double>& angle_rad, const std::vector<double>& lon,
                      const std::vector<double>& lat, const std::vector<uint8_t>& valid, int ny,
                      int nx) {
  const size_t n = lon.size();
  Rotation r;
  r.cos.resize(n);
  r.sin.resize(n);
  r.hand.assign(n, 1.0);
  if (angle_rad.size() == n) {
    for (size_t q = 0; q < n; ++q) {
      r.cos[q] = std::cos(angle_rad[q]);
      r.sin[q] = std::sin(angle_rad[q]);
    }
    return r;
  }
  // The i axis' direction from east, projected on each node's east/north plane; the grid is
  // left-handed where the j axis lies clockwise of it. The nodes' unit vectors are computed once
  // (the trigonometry was most of an ORCA-size ingest).
  std::vector<V3> unit(n);
  for (size_t q = 0; q < n; ++q) unit[q] = valid[q] ? Unit(lon[q], lat[q]) : V3{0, 0, 0};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const size_t q = static_cast<size_t>(j) * nx + i;
      r.cos[q] = r.sin[q] = nan;
      V3 di{0, 0, 0}, dj{0, 0, 0};
      if (!valid[q] || !AxisVector(unit, valid, ny, nx, j, i, 0, 1, &di)) continue;
      double sin_lo = 0, cos_lo = 0, sin_la = 0, cos_la = 0;
      sincos(lon[q] * kDegToRad, &sin_lo, &cos_lo);
      sincos(lat[q] * kDegToRad, &sin_la, &cos_la);
      const auto east = [&](const V3& d) { return -sin_lo * d.x + cos_lo * d.y; };
      const auto north = [&](const V3& d) {
        return -sin_la * cos_lo * d.x - sin_la * sin_lo * d.y + cos_la * d.z;
      };
      const double ie = east(di), in = north(di), norm = std::hypot(ie, in);
      if (norm == 0) continue;
      r.cos[q] = ie / norm;
      r.sin[q] = in / norm;
      if (AxisVector(unit, valid, ny, nx, j, i, 1, 0, &dj) && ie * north(dj) - in * east(dj) < 0) {
        r.hand[q] = -1.0;
      }
    }
  }
  return r;
}

std::string Meta(const std::vector<std::pair<std::string, std::string>>& meta,
                 const std::string& key) {
  for (const auto& kv : meta) {
    if (kv.first == key) return kv.second;
  }
  return "";
}

bool Read2d(int ncid, int id, std::vector<double>* out) {
  size_t n = 1;
  for (int d : VarDims(ncid, id)) n *= DimLen(ncid, d);
  out->resize(n);
  return nc_get_var_double(ncid, id, out->data()) == NC_NOERR;
}

}  // namespace

// +1 if point (j, i) of (plon, plat) lies halfway between T(j, i) and T(j + dj, i + di) for at
// least 90 % of the nodes that have both, -1 if halfway between T(j - dj, i - di) and T(j, i),
// else 0.
int FaceSide(const std::vector<double>& plon, const std::vector<double>& plat,
             const std::vector<double>& tlon, const std::vector<double>& tlat, int ny, int nx,
             int dj, int di) {
  int votes[2] = {0, 0}, checked = 0;
  for (int j = 1; j + 1 < ny; ++j) {
    for (int i = 1; i + 1 < nx; ++i) {
      const size_t q = static_cast<size_t>(j) * nx + i;
      if (plon[q] == 0 && plat[q] == 0) continue;
      ++checked;
      for (int side = 0; side < 2; ++side) {
        const int s = side == 0 ? 1 : -1;
        const size_t r = static_cast<size_t>(j + s * dj) * nx + (i + s * di);
        const double dlon = std::remainder(tlon[r] - tlon[q], 360.0), dlat = tlat[r] - tlat[q];
        const double mlon = tlon[q] + 0.5 * dlon, mlat = tlat[q] + 0.5 * dlat;
        const double cell = std::hypot(dlon, dlat);
        if (cell > 0 &&
            std::hypot(std::remainder(plon[q] - mlon, 360.0), plat[q] - mlat) < 0.1 * cell) {
          ++votes[side];
        }
      }
    }
  }
  if (checked == 0) return 0;
  if (votes[0] >= 0.9 * checked) return 1;
  if (votes[1] >= 0.9 * checked) return -1;
  return 0;
}

std::optional<CGrid> FindCGrid(int ncid, int u_lon, int u_lat, int v_lon, int v_lat) {
  const std::vector<int> cdims = VarDims(ncid, u_lon);
  if (cdims.size() != 2) return std::nullopt;
  for (int id : {u_lat, v_lon, v_lat}) {
    if (VarDims(ncid, id) != cdims) return std::nullopt;
  }
  static const char* const kT[][2] = {{"nav_lon", "nav_lat"},    {"glamt", "gphit"},
                                      {"lon_rho", "lat_rho"},    {"lon", "lat"},
                                      {"longitude", "latitude"}, {"nav_lon_t", "nav_lat_t"}};
  for (const auto& names : kT) {
    int tlon_id = -1, tlat_id = -1;
    if (nc_inq_varid(ncid, names[0], &tlon_id) != NC_NOERR ||
        nc_inq_varid(ncid, names[1], &tlat_id) != NC_NOERR) {
      continue;
    }
    if (VarDims(ncid, tlon_id) != cdims || VarDims(ncid, tlat_id) != cdims) continue;
    if (tlon_id == u_lon || tlon_id == v_lon) continue;
    std::vector<double> tlon, tlat, ulon, ulat, vlon, vlat;
    if (!Read2d(ncid, tlon_id, &tlon) || !Read2d(ncid, tlat_id, &tlat) ||
        !Read2d(ncid, u_lon, &ulon) || !Read2d(ncid, u_lat, &ulat) || !Read2d(ncid, v_lon, &vlon) ||
        !Read2d(ncid, v_lat, &vlat)) {
      return std::nullopt;
    }
    const int ny = static_cast<int>(DimLen(ncid, cdims[0]));
    const int nx = static_cast<int>(DimLen(ncid, cdims[1]));
    const int u_di = FaceSide(ulon, ulat, tlon, tlat, ny, nx, 0, 1);
    const int v_dj = FaceSide(vlon, vlat, tlon, tlat, ny, nx, 1, 0);
    if (u_di == 0 || v_dj == 0) return std::nullopt;
    return CGrid{tlon_id, tlat_id, u_di, v_dj};
  }
  return std::nullopt;
}

absl::StatusOr<Forecast> ReadCurvilinear(int ncid, const std::string& path, int uid, int vid,
                                         const std::vector<int>& dims, double uscale, double vscale,
                                         VectorFrame frame, const std::string& source,
                                         const ReadOptions& options, const CGrid* cgrid,
                                         const Coords2d* coords) {
  const int lat_id = coords != nullptr  ? -1
                     : cgrid != nullptr ? cgrid->lat_id
                                        : Find2dCoord(ncid, uid, true);
  const int lon_id = coords != nullptr  ? -1
                     : cgrid != nullptr ? cgrid->lon_id
                                        : Find2dCoord(ncid, uid, false);
  const std::string uname = VarName(ncid, uid);
  if (coords == nullptr &&
      (lat_id < 0 || lon_id < 0 || VarDims(ncid, lat_id) != VarDims(ncid, lon_id))) {
    return IngestError(IngestReason::kUnsupported,
                       absl::StrCat(path, ": '", uname, "' has dimensions ", DimList(ncid, dims),
                                    ", expected (time, [depth,] lat, lon)"));
  }
  const std::vector<int> cdims = coords != nullptr ? coords->dims : VarDims(ncid, lat_id);
  const int ndims = static_cast<int>(dims.size());
  int pos_y = -1, pos_x = -1, pos_time = -1, pos_other = -1;
  bool bad = false;
  for (int d = 0; d < ndims; ++d) {
    if (dims[d] == cdims[0]) {
      pos_y = d;
    } else if (dims[d] == cdims[1]) {
      pos_x = d;
    } else if (ClassifyDim(ncid, dims[d]) == AxisKind::kTime && pos_time < 0) {
      pos_time = d;
    } else {
      bad = bad || pos_other >= 0;
      pos_other = d;
    }
  }
  if (bad || pos_y < 0 || pos_x < 0) {
    return IngestError(IngestReason::kUnsupported,
                       absl::StrCat(path, ": 2-D coordinates of '", uname,
                                    "' are not on the same points as its values"));
  }
  const int ny = static_cast<int>(DimLen(ncid, cdims[0]));
  const int nx = static_cast<int>(DimLen(ncid, cdims[1]));
  std::vector<double> lat(static_cast<size_t>(ny) * nx), lon(lat.size());
  if (coords != nullptr) {
    lat = coords->lat;
    lon = coords->lon;
  } else if (nc_get_var_double(ncid, lat_id, lat.data()) != NC_NOERR ||
             nc_get_var_double(ncid, lon_id, lon.data()) != NC_NOERR) {
    return IngestError(IngestReason::kTruncated,
                       absl::StrCat(path, ": cannot read 2-D coordinates"));
  }
  if (frame == VectorFrame::kUnknown) {
    if (AngleVar(ncid, cdims) < 0) {
      return IngestError(
          IngestReason::kUnsupported,
          absl::StrCat(path, ": '", uname, "' and '", VarName(ncid, vid),
                       "' are on a curvilinear grid but their frame is unknown (no standard_name, "
                       "no 'angle' variable): set their standard_name attributes to "
                       "eastward_/northward_sea_water_velocity or sea_water_x_/y_velocity, or "
                       "pass --vector-frame east-north|grid"));
    }
    frame = VectorFrame::kGrid;  // ROMS/CROCO: u, v along xi, eta with `angle`
  }
  SourceField field;
  field.ny = ny;
  field.nx = nx;
  field.lon = std::move(lon);
  field.lat = std::move(lat);
  // Invalid coordinates (NEMO's eliminated land processors: fill or (0, 0)) are dropped before
  // the hull is built, and their values are land.
  field.valid = ValidCoordinates(ncid, lon_id, lat_id, field.lon, field.lat, ny, nx);
  if (const int aid = AngleVar(ncid, cdims); aid >= 0 && frame == VectorFrame::kGrid) {
    absl::StatusOr<std::vector<double>> a = ReadAngle(ncid, aid, path);
    if (!a.ok()) return a.status();
    field.angle_rad = std::move(*a);
  }
  if (frame == VectorFrame::kGrid) {  // x_/y_ point to increasing x/y
    // Computed coordinates know their axes; a file's own 2-D lon/lat may sit beside 1-D
    // projected X/Y axes (OpenDrift's polar stereographic files), which may decrease too.
    const bool flip_x = coords != nullptr
                            ? coords->flip_x
                            : cgrid == nullptr && DecreasingProjectedAxis(ncid, cdims[1]);
    const bool flip_y = coords != nullptr
                            ? coords->flip_y
                            : cgrid == nullptr && DecreasingProjectedAxis(ncid, cdims[0]);
    if (flip_x) uscale = -uscale;
    if (flip_y) vscale = -vscale;
  }
  absl::StatusOr<std::vector<double>> times =
      ReadValidTimes(ncid, dims, pos_time, path, uname, options);
  if (!times.ok()) return times.status();
  field.times = std::move(*times);

  // All steps of both components on the source grid first: land stored as exact zeros is found
  // there (a regridded coast mixes zeros into ocean values).
  const size_t nt = field.times.size(), ns = static_cast<size_t>(ny) * nx;
  std::vector<double> src[2];
  std::vector<double> slice;
  for (int c = 0; c < 2; ++c) {
    SliceReader reader(ncid, c == 0 ? uid : vid, dims, pos_y, ny, pos_x, nx, pos_time, pos_other,
                       c == 0 ? uscale : vscale, path, options);
    src[c].resize(nt * ns);
    for (size_t k = 0; k < nt; ++k) {
      if (absl::Status s = reader.Read(k, &slice); !s.ok()) return s;  // Checks the deadline.
      for (size_t q = 0; q < ns; ++q) {  // nodes with invalid coordinates are land, unchecked
        if (field.valid[q] && std::abs(slice[q]) > kMaxCurrentMps) {
          return reader.SpeedError(slice[q], k);
        }
      }
      std::copy(slice.begin(), slice.end(), src[c].begin() + k * ns);
    }
  }
  if (coords != nullptr) field.meta = coords->meta;
  if (cgrid != nullptr) {  // faces -> T points: the mean of the two faces, land without both
    std::vector<double> face;
    for (int c = 0; c < 2; ++c) {
      const int dj = c == 0 ? 0 : cgrid->v_dj, di = c == 0 ? cgrid->u_di : 0;
      for (size_t k = 0; k < nt; ++k) {
        double* x = src[c].data() + k * ns;
        face.assign(x, x + ns);
        AverageFaces(face.data(), ny, nx, dj, di, ny, nx, x);
      }
    }
    field.meta.emplace_back(
        "ingest.destaggered",
        absl::StrCat("C-grid: u and v averaged from their faces onto the points of ",
                     VarName(ncid, lon_id), "/", VarName(ncid, lat_id)));
  }
  field.u = std::move(src[0]);
  field.v = std::move(src[1]);
  return FinishCurvilinear(ncid, path, std::move(field), frame, source, options);
}

absl::StatusOr<std::vector<double>> ReadAngle(int ncid, int angle_id, const std::string& path) {
  size_t n = 1;
  for (int d : VarDims(ncid, angle_id)) n *= DimLen(ncid, d);
  std::vector<double> a(n);
  if (nc_get_var_double(ncid, angle_id, a.data()) != NC_NOERR) {
    return IngestError(IngestReason::kTruncated,
                       absl::StrCat(path, ": cannot read '", VarName(ncid, angle_id), "'"));
  }
  const std::string units = Normalized(UnitsAtt(ncid, angle_id).value_or(""));
  if (units.starts_with("deg")) {
    for (double& x : a) x *= kDegToRad;
  }
  return a;
}

absl::StatusOr<Forecast> FinishCurvilinear(int ncid, const std::string& path, SourceField field,
                                           VectorFrame frame, const std::string& source,
                                           const ReadOptions& options) {
  const int ny = field.ny, nx = field.nx;
  std::vector<double>& lon = field.lon;
  const std::vector<double>& lat = field.lat;
  const std::vector<uint8_t>& valid = field.valid;
  std::vector<std::pair<std::string, std::string>> meta = std::move(field.meta);
  size_t first = 0, invalid = 0;
  for (size_t q = valid.size(); q-- > 0;) {
    if (valid[q]) first = q;
    invalid += !valid[q];
  }
  if (invalid == valid.size()) {
    return IngestError(IngestReason::kGridMismatch,
                       absl::StrCat(path,
                                    ": no node of the grid has valid coordinates (all fill, out "
                                    "of range or (0, 0))"));
  }
  for (double& x : lon) {  // one continuous range around the first valid node
    if (!std::isfinite(x)) continue;
    while (x - lon[first] > 180) x -= 360;
    while (x - lon[first] < -180) x += 360;
  }
  absl::StatusOr<RegridPlan> plan = PlanRegrid(lon, lat, ny, nx, options.regrid_deg, &valid);
  if (!plan.ok()) {
    return IngestError(IngestReason::kUnsupported,
                       absl::StrCat(path, ": ", plan.status().message()));
  }
  const size_t n = plan->grid.size(), nt = field.times.size(), ns = static_cast<size_t>(ny) * nx;
  std::vector<double>* src[2] = {&field.u, &field.v};
  for (int c = 0; c < 2; ++c) {
    for (size_t k = 0; k < nt; ++k) {
      for (size_t q = 0; q < ns; ++q) {
        if (!valid[q]) (*src[c])[k * ns + q] = std::numeric_limits<double>::quiet_NaN();
      }
    }
  }
  if (invalid > 0) meta.emplace_back("ingest.invalid_coordinate_nodes", absl::StrCat(invalid));
  bool masked = false;
  if (absl::Status s =
          ApplySourceMask(ncid, path, options, ny, nx, &field.u, &field.v, &meta, &masked);
      !s.ok()) {
    return s;
  }
  meta.emplace_back("ingest.native_resolution_deg", absl::StrFormat("%.4g", plan->native_deg));
  meta.emplace_back("ingest.stored_resolution_deg",
                    absl::StrFormat("%.4g%s", plan->grid.dlat_deg,
                                    options.regrid_deg > 0 ? " (--grid-deg)" : " (native)"));
  if (!options.zero_is_water && !DeclaresFillLand(ncid))
    NoteZeroLand(MarkZeroLand(&field.u, &field.v, ns), &meta);
  if (frame == VectorFrame::kGrid) {
    const Rotation rot = GridRotation(field.angle_rad, lon, lat, valid, ny, nx);
    for (size_t k = 0; k < nt; ++k) {
      double* u = field.u.data() + k * ns;
      double* v = field.v.data() + k * ns;
      for (size_t q = 0; q < ns; ++q) {
        const double c = rot.cos[q], sn = rot.sin[q], h = rot.hand[q];
        const double e = u[q] * c - h * v[q] * sn, nn = u[q] * sn + h * v[q] * c;
        u[q] = e;  // NaN where the direction is unknown: land
        v[q] = nn;
      }
    }
    meta.emplace_back("ingest.vector_rotation",
                      !field.angle_rad.empty()
                          ? absl::StrCat("grid-relative, rotated by '", field.angle_name, "'")
                          : "grid-relative, rotated by the grid direction");
  }
  std::vector<float> uv[2];
  for (int c = 0; c < 2; ++c) {
    uv[c].resize(nt * n);
    for (size_t k = 0; k < nt; ++k) {
      ApplyRegrid(*plan, src[c]->data() + k * ns, uv[c].data() + k * n);
    }
  }
  absl::StatusOr<Forecast> f = FinishForecast(ncid, path, plan->grid, std::move(field.times),
                                              std::move(uv[0]), std::move(uv[1]), source, options);
  if (f.ok()) {
    f->ingest_meta = std::move(meta);
  } else if (masked && IngestReasonName(f.status()) == "ALL_LAND") {
    return IngestError(IngestReason::kAllLand,
                       absl::StrCat(path, ": the mask leaves no water (", Meta(meta, "ingest.mask"),
                                    "); check its convention or name another with --mask"));
  } else if (!meta.empty() && IngestReasonName(f.status()) == "ALL_LAND") {
    return IngestError(IngestReason::kAllLand,
                       absl::StrCat(path,
                                    ": every ocean node has u = v = 0 at every time step, which is "
                                    "read as land; if the water is calm, pass --zero-is-water"));
  }
  return f;
}

}  // namespace hh::ingest
