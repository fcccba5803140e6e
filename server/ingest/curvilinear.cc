#include "server/ingest/curvilinear.h"

#include <netcdf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>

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

}  // namespace

absl::StatusOr<Forecast> ReadCurvilinear(int ncid, const std::string& path, int uid, int vid,
                                         const std::vector<int>& dims, double uscale, double vscale,
                                         const std::string& source, const ReadOptions& options) {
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
      for (double value : slice) {
        if (std::abs(value) > kMaxCurrentMps) return reader.SpeedError(value, k);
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
