#include "server/ingest/netcdf/netcdf_currents.h"

#include <netcdf.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <exception>
#include <filesystem>
#include <limits>
#include <netcdf>
#include <new>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "server/ingest/netcdf/netcdf_util.h"
#include "server/planning/common/time_util.h"

namespace hh {
namespace {

using netcdf_util::NcCloser;
using netcdf_util::NumAtt;
using netcdf_util::OpenForRead;
using netcdf_util::PutCoordVars;
using netcdf_util::TextAtt;
using netcdf_util::WriteViaTempFile;

constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
// The whole file, written to `file` (WriteCfCurrents renames it into place).
void WriteFile(const FlowField& flow, const std::map<std::string, std::string>& global_attrs,
               const std::string& file) {
  using netCDF::NcDim;
  using netCDF::NcFile;
  using netCDF::NcVar;
  const LonLatGrid& g = flow.grid();
  const size_t n = g.size();
  const size_t nt = flow.times_unix_s().size();
  NcFile f(file, NcFile::replace, NcFile::nc4classic);
  const NcDim td = f.addDim("time");  // unlimited
  const NcDim yd = f.addDim("lat", g.nlat);
  const NcDim xd = f.addDim("lon", g.nlon);
  NcVar tv, yv, xv;
  PutCoordVars(f, td, yd, xd, &tv, &yv, &xv);
  std::vector<size_t> chunks = {1, static_cast<size_t>(g.nlat), static_cast<size_t>(g.nlon)};
  NcVar comp[2];
  const char* names[2] = {"u", "v"};
  const char* std_names[2] = {"eastward_sea_water_velocity", "northward_sea_water_velocity"};
  const char* long_names[2] = {"eastward current", "northward current"};
  for (int c = 0; c < 2; ++c) {
    comp[c] = f.addVar(names[c], netCDF::ncFloat, std::vector<NcDim>{td, yd, xd});
    comp[c].setChunking(NcVar::nc_CHUNKED, chunks);
    comp[c].setFill(true, kNanF);  // writes _FillValue = NaNf
    comp[c].putAtt("standard_name", std_names[c]);
    comp[c].putAtt("long_name", long_names[c]);
    comp[c].putAtt("units", "m s-1");
  }
  f.putAtt("Conventions", "CF-1.8");
  f.putAtt("land_encoding", "fill");  // zeros are calm water (server/ingest/reader.h)
  for (const auto& [key, value] : global_attrs) f.putAtt(key, value);

  tv.putVar(std::vector<size_t>{0}, std::vector<size_t>{nt}, flow.times_unix_s().data());
  std::vector<double> coord(g.nlat);
  for (int j = 0; j < g.nlat; ++j) coord[j] = g.lat_deg(j);
  yv.putVar(coord.data());
  coord.resize(g.nlon);
  for (int i = 0; i < g.nlon; ++i) coord[i] = g.lon_deg(i);
  xv.putVar(coord.data());
  const std::vector<uint8_t>& land = flow.land_mask();
  std::vector<float> slice(n);
  for (int c = 0; c < 2; ++c) {
    for (size_t k = 0; k < nt; ++k) {
      const float* src = c == 0 ? flow.u_slice(k) : flow.v_slice(k);
      for (size_t q = 0; q < n; ++q) slice[q] = land[q] ? kNanF : src[q];
      comp[c].putVar({k, 0, 0}, {1, static_cast<size_t>(g.nlat), static_cast<size_t>(g.nlon)},
                     slice.data());
    }
  }
  f.close();
}

}  // namespace

absl::Status WriteCfCurrents(const FlowField& flow, const std::string& path,
                             const std::map<std::string, std::string>& global_attrs) {
  const LonLatGrid& g = flow.grid();
  const size_t n = g.size();
  const size_t nt = flow.times_unix_s().size();
  if (nt == 0 || n == 0 || flow.land_mask().size() != n) {
    return absl::InvalidArgumentError(absl::StrCat("cannot write ", path, ": empty flow field"));
  }
  return WriteViaTempFile(
      path, [&flow, &global_attrs](const std::string& tmp) { WriteFile(flow, global_attrs, tmp); });
}

}  // namespace hh
