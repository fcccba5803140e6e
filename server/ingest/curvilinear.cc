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
  std::vector<double> src;
  std::vector<float> uv[2];
  for (int c = 0; c < 2; ++c) {
    SliceReader reader(ncid, c == 0 ? uid : vid, dims, pos_y, ny, pos_x, nx, pos_time, pos_other,
                       c == 0 ? uscale : vscale, path);
    uv[c].resize(nt * n);
    for (size_t k = 0; k < nt; ++k) {
      if (absl::Status s = reader.Read(k, &src); !s.ok()) return s;
      for (double value : src) {
        if (std::abs(value) > kMaxCurrentMps) return reader.SpeedError(value, k);
      }
      ApplyRegrid(*plan, src.data(), uv[c].data() + k * n);
    }
  }
  return FinishForecast(ncid, path, plan->grid, std::move(*times), std::move(uv[0]),
                        std::move(uv[1]), source, options);
}

}  // namespace hh::ingest
