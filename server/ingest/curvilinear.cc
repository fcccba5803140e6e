#include "server/ingest/curvilinear.h"

#include <netcdf.h>

#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/ingest/errors.h"
#include "server/ingest/grid_reader.h"
#include "server/ingest/nc_decode.h"
#include "server/ingest/nc_dims.h"
#include "server/ingest/regrid.h"

namespace hh::ingest {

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
  for (double& x : lon) {  // one continuous range around the first node
    while (x - lon[0] > 180) x -= 360;
    while (x - lon[0] < -180) x += 360;
  }
  absl::StatusOr<RegridPlan> plan = PlanRegrid(lon, lat, ny, nx, options.regrid_deg);
  if (!plan.ok()) {
    return IngestError(IngestReason::kUnsupported,
                       absl::StrCat(path, ": ", plan.status().message()));
  }
  absl::StatusOr<std::vector<double>> times = ReadValidTimes(ncid, dims, pos_time, path, uname);
  if (!times.ok()) return times.status();

  const size_t n = plan->grid.size(), nt = times->size();
  std::vector<size_t> start(ndims, 0), count(ndims, 1);
  count[pos_y] = ny;
  count[pos_x] = nx;
  if (pos_other >= 0) start[pos_other] = SurfaceLevel(ncid, dims[pos_other]);
  std::vector<size_t> stride(ndims, 1);
  for (int d = ndims - 2; d >= 0; --d) stride[d] = stride[d + 1] * count[d + 1];
  std::vector<double> buf(lat.size()), src(lat.size());
  std::vector<float> uv[2];
  for (int c = 0; c < 2; ++c) {
    const int varid = c == 0 ? uid : vid;
    const Packing packing = ReadPacking(ncid, varid, c == 0 ? uscale : vscale);
    uv[c].resize(nt * n);
    for (size_t k = 0; k < nt; ++k) {
      if (pos_time >= 0) start[pos_time] = k;
      const int rc = nc_get_vara_double(ncid, varid, start.data(), count.data(), buf.data());
      if (rc != NC_NOERR) {
        return IngestError(IngestReason::kTruncated,
                           absl::StrFormat("%s: cannot read '%s' at time step %d: %s", path,
                                           VarName(ncid, varid), k, nc_strerror(rc)));
      }
      for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
          const double value = Decode(buf[j * stride[pos_y] + i * stride[pos_x]], packing);
          if (std::abs(value) > kMaxCurrentMps) return SpeedError(path, ncid, varid, value, k);
          src[static_cast<size_t>(j) * nx + i] = value;
        }
      }
      ApplyRegrid(*plan, src.data(), uv[c].data() + k * n);
    }
  }
  return FinishForecast(ncid, path, plan->grid, std::move(*times), std::move(uv[0]),
                        std::move(uv[1]), source, options);
}

}  // namespace hh::ingest
