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
#include "server/ingest/errors.h"
#include "server/ingest/grid_reader.h"
#include "server/ingest/nc_decode.h"
#include "server/ingest/nc_dims.h"
#include "server/ingest/netcdf/netcdf_util.h"
#include "server/ingest/regrid.h"

namespace hh::ingest {
namespace {

// 1 where a node's coordinates can be used: finite, not the coordinate's _FillValue or
// missing_value, |lat| <= 90, |lon| <= 720, and not (0, 0) unless a neighbour lies within 2 deg
// of it (a real node at the origin has close neighbours; an eliminated land processor's block of
// (0, 0) points has none).
std::vector<uint8_t> ValidCoordinates(int ncid, int lon_id, int lat_id,
                                      const std::vector<double>& lon,
                                      const std::vector<double>& lat, int ny, int nx) {
  std::vector<double> fill;
  for (int id : {lon_id, lat_id}) {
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

// A unit vector on the sphere.
struct V3 {
  double x, y, z;
};
V3 Unit(double lon_deg, double lat_deg) {
  const double lo = lon_deg * kDegToRad, la = lat_deg * kDegToRad;
  return {std::cos(la) * std::cos(lo), std::cos(la) * std::sin(lo), std::sin(la)};
}

// The direction (radians counter-clockwise from east) of the grid's i axis (di = 1) or j axis
// (dj = 1) at node (j, i): central differences of the 3-D node positions, second-order
// one-sided at edges or next to invalid nodes, projected on the local east/north plane. NaN
// where no neighbour along that axis is valid.
double AxisAngle(const std::vector<double>& lon, const std::vector<double>& lat,
                 const std::vector<uint8_t>& valid, int ny, int nx, int j, int i, int dj, int di) {
  auto at = [&](int k) -> std::optional<V3> {
    const int jj = j + k * dj, ii = i + k * di;
    if (jj < 0 || jj >= ny || ii < 0 || ii >= nx) return std::nullopt;
    const size_t q = static_cast<size_t>(jj) * nx + ii;
    if (!valid[q]) return std::nullopt;
    return Unit(lon[q], lat[q]);
  };
  const std::optional<V3> p0 = at(0), pm = at(-1), pp = at(1);
  V3 d{0, 0, 0};
  if (pm && pp) {
    d = {pp->x - pm->x, pp->y - pm->y, pp->z - pm->z};
  } else if (pp) {
    if (const std::optional<V3> p2 = at(2)) {
      d = {-3 * p0->x + 4 * pp->x - p2->x, -3 * p0->y + 4 * pp->y - p2->y,
           -3 * p0->z + 4 * pp->z - p2->z};
    } else {
      d = {pp->x - p0->x, pp->y - p0->y, pp->z - p0->z};
    }
  } else if (pm) {
    if (const std::optional<V3> m2 = at(-2)) {
      d = {3 * p0->x - 4 * pm->x + m2->x, 3 * p0->y - 4 * pm->y + m2->y,
           3 * p0->z - 4 * pm->z + m2->z};
    } else {
      d = {p0->x - pm->x, p0->y - pm->y, p0->z - pm->z};
    }
  } else {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const size_t q = static_cast<size_t>(j) * nx + i;
  const double lo = lon[q] * kDegToRad, la = lat[q] * kDegToRad;
  const double de = -std::sin(lo) * d.x + std::cos(lo) * d.y;
  const double dn =
      -std::sin(la) * std::cos(lo) * d.x - std::sin(la) * std::sin(lo) * d.y + std::cos(la) * d.z;
  if (de == 0 && dn == 0) return std::numeric_limits<double>::quiet_NaN();
  return std::atan2(dn, de);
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

absl::StatusOr<Rotation> GridRotation(int ncid, const std::string& path,
                                      const std::vector<int>& cdims, const std::vector<double>& lon,
                                      const std::vector<double>& lat,
                                      const std::vector<uint8_t>& valid, int ny, int nx) {
  const size_t n = lon.size();
  Rotation r;
  r.cos.resize(n);
  r.sin.resize(n);
  r.hand.assign(n, 1.0);
  if (const int aid = AngleVar(ncid, cdims); aid >= 0) {
    std::vector<double> a(n);
    if (nc_get_var_double(ncid, aid, a.data()) != NC_NOERR) {
      return IngestError(IngestReason::kTruncated, absl::StrCat(path, ": cannot read 'angle'"));
    }
    const std::string units = Normalized(UnitsAtt(ncid, aid).value_or(""));
    const double scale = units.starts_with("deg") ? kDegToRad : 1.0;
    for (size_t q = 0; q < n; ++q) {
      r.cos[q] = std::cos(a[q] * scale);
      r.sin[q] = std::sin(a[q] * scale);
    }
    return r;
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const size_t q = static_cast<size_t>(j) * nx + i;
      const double ai = valid[q] ? AxisAngle(lon, lat, valid, ny, nx, j, i, 0, 1)
                                 : std::numeric_limits<double>::quiet_NaN();
      const double aj = valid[q] ? AxisAngle(lon, lat, valid, ny, nx, j, i, 1, 0)
                                 : std::numeric_limits<double>::quiet_NaN();
      r.cos[q] = std::cos(ai);
      r.sin[q] = std::sin(ai);
      if (std::isfinite(aj) && std::sin(aj - ai) < 0) r.hand[q] = -1.0;
    }
  }
  return r;
}

}  // namespace

absl::StatusOr<Forecast> ReadCurvilinear(int ncid, const std::string& path, int uid, int vid,
                                         const std::vector<int>& dims, double uscale, double vscale,
                                         VectorFrame frame, const std::string& source,
                                         const ReadOptions& options) {
  const int lat_id = Find2dCoord(ncid, uid, true), lon_id = Find2dCoord(ncid, uid, false);
  const std::string uname = VarName(ncid, uid);
  if (lat_id < 0 || lon_id < 0 || VarDims(ncid, lat_id) != VarDims(ncid, lon_id)) {
    return IngestError(IngestReason::kUnsupported,
                       absl::StrCat(path, ": '", uname, "' has dimensions ", DimList(ncid, dims),
                                    ", expected (time, [depth,] lat, lon)"));
  }
  const std::vector<int> cdims = VarDims(ncid, lat_id);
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
  if (nc_get_var_double(ncid, lat_id, lat.data()) != NC_NOERR ||
      nc_get_var_double(ncid, lon_id, lon.data()) != NC_NOERR) {
    return IngestError(IngestReason::kTruncated,
                       absl::StrCat(path, ": cannot read 2-D coordinates"));
  }
  // Invalid coordinates (NEMO's eliminated land processors: fill or (0, 0)) are dropped before
  // the hull is built, and their values are land.
  const std::vector<uint8_t> valid = ValidCoordinates(ncid, lon_id, lat_id, lon, lat, ny, nx);
  size_t first = 0, invalid = 0;
  for (size_t q = valid.size(); q-- > 0;) {
    if (valid[q]) first = q;
    invalid += !valid[q];
  }
  if (invalid == valid.size()) {
    return IngestError(IngestReason::kGridMismatch,
                       absl::StrCat(path, ": no node of '", uname,
                                    "' has valid coordinates (all fill, out of range or (0, 0))"));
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
  absl::StatusOr<std::vector<double>> times = ReadValidTimes(ncid, dims, pos_time, path, uname);
  if (!times.ok()) return times.status();

  // All steps of both components on the source grid first: land stored as exact zeros is found
  // there (a regridded coast mixes zeros into ocean values).
  const size_t n = plan->grid.size(), nt = times->size(), ns = static_cast<size_t>(ny) * nx;
  std::vector<double> src[2];
  std::vector<double> slice;
  for (int c = 0; c < 2; ++c) {
    SliceReader reader(ncid, c == 0 ? uid : vid, dims, pos_y, ny, pos_x, nx, pos_time, pos_other,
                       c == 0 ? uscale : vscale, path);
    src[c].resize(nt * ns);
    for (size_t k = 0; k < nt; ++k) {
      if (absl::Status s = reader.Read(k, &slice); !s.ok()) return s;
      for (size_t q = 0; q < ns; ++q) {  // nodes with invalid coordinates are land, unchecked
        if (valid[q] && std::abs(slice[q]) > kMaxCurrentMps) return reader.SpeedError(slice[q], k);
      }
      std::copy(slice.begin(), slice.end(), src[c].begin() + k * ns);
    }
  }
  for (int c = 0; c < 2; ++c) {
    for (size_t k = 0; k < nt; ++k) {
      for (size_t q = 0; q < ns; ++q) {
        if (!valid[q]) src[c][k * ns + q] = std::numeric_limits<double>::quiet_NaN();
      }
    }
  }
  std::vector<std::pair<std::string, std::string>> meta;
  if (invalid > 0) meta.emplace_back("ingest.invalid_coordinate_nodes", absl::StrCat(invalid));
  if (!options.zero_is_water && !DeclaresFillLand(ncid))
    NoteZeroLand(MarkZeroLand(&src[0], &src[1], ns), &meta);
  if (frame == VectorFrame::kGrid) {
    absl::StatusOr<Rotation> rot = GridRotation(ncid, path, cdims, lon, lat, valid, ny, nx);
    if (!rot.ok()) return rot.status();
    for (size_t k = 0; k < nt; ++k) {
      double* u = src[0].data() + k * ns;
      double* v = src[1].data() + k * ns;
      for (size_t q = 0; q < ns; ++q) {
        const double c = rot->cos[q], sn = rot->sin[q], h = rot->hand[q];
        const double e = u[q] * c - h * v[q] * sn, nn = u[q] * sn + h * v[q] * c;
        u[q] = e;  // NaN where the direction is unknown: land
        v[q] = nn;
      }
    }
    meta.emplace_back("ingest.vector_rotation",
                      AngleVar(ncid, cdims) >= 0 ? "grid-relative, rotated by 'angle'"
                                                 : "grid-relative, rotated by the grid direction");
  }
  std::vector<float> uv[2];
  for (int c = 0; c < 2; ++c) {
    uv[c].resize(nt * n);
    for (size_t k = 0; k < nt; ++k) {
      ApplyRegrid(*plan, src[c].data() + k * ns, uv[c].data() + k * n);
    }
  }
  absl::StatusOr<Forecast> f = FinishForecast(ncid, path, plan->grid, std::move(*times),
                                              std::move(uv[0]), std::move(uv[1]), source, options);
  if (f.ok()) {
    f->ingest_meta = std::move(meta);
  } else if (!meta.empty() && IngestReasonName(f.status()) == "ALL_LAND") {
    return IngestError(IngestReason::kAllLand,
                       absl::StrCat(path,
                                    ": every ocean node has u = v = 0 at every time step, which is "
                                    "read as land; if the water is calm, pass --zero-is-water"));
  }
  return f;
}

}  // namespace hh::ingest
