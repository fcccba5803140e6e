#include "server/ingest/netcdf/netcdf_risk_map.h"

#include <cmath>
#include <limits>
#include <netcdf>

#include "absl/strings/str_cat.h"
#include "server/ingest/netcdf/netcdf_util.h"
#include "server/planning/common/time_util.h"

namespace hh {
namespace {

using netcdf_util::PutCoordVars;
using netcdf_util::WriteViaTempFile;

constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();

void WriteFile(const RiskMap& m, const std::string& file, double created_unix_s,
               const std::vector<std::pair<std::string, std::string>>& extra) {
  using netCDF::ncByte;
  using netCDF::NcDim;
  using netCDF::ncDouble;
  using netCDF::NcFile;
  using netCDF::ncFloat;
  using netCDF::ncInt;
  using netCDF::NcVar;
  const LonLatGrid& g = m.grid;
  const size_t n = g.size(), ns = m.starts_unix_s.size(), nh = m.horizons_s.size();
  const size_t nlat = g.nlat, nlon = g.nlon;

  NcFile f(file, NcFile::replace, NcFile::nc4classic);
  const NcDim td = f.addDim("time", ns);
  const NcDim hd = f.addDim("horizon", nh);
  const NcDim yd = f.addDim("lat", nlat);
  const NcDim xd = f.addDim("lon", nlon);
  NcVar tv, yv, xv;
  PutCoordVars(f, td, yd, xd, &tv, &yv, &xv);
  NcVar hv = f.addVar("horizon", ncDouble, hd);
  // "h" (UDUNITS hours), not "hours": xarray would decode "hours" as a timedelta.
  hv.putAtt("units", "h");
  hv.putAtt("long_name", "stranding horizon");

  NcVar prob = f.addVar("stranding_probability", ncFloat, std::vector<NcDim>{td, hd, yd, xd});
  std::vector<size_t> chunks4 = {1, 1, nlat, nlon}, chunks3 = {1, nlat, nlon};
  prob.setChunking(NcVar::nc_CHUNKED, chunks4);
  prob.setFill(true, kNanF);
  prob.putAtt("units", "1");
  prob.putAtt("long_name",
              "probability of stranding within the horizon while floating from the cell");
  const float range[2] = {0, 1};
  prob.putAtt("valid_range", ncFloat, 2, range);
  struct CellVar {
    const char* name;
    const char* units;
    const char* long_name;
    const std::vector<float>* data;
    NcVar var;
  };
  CellVar cells[] = {
      {"time_to_strand_p10_s",
       "s",
       "10th percentile of the members' time to strand",
       &m.time_to_strand_p10_s,
       {}},
      {"time_to_strand_p50_s",
       "s",
       "median of the members' time to strand",
       &m.time_to_strand_p50_s,
       {}},
      {"time_to_strand_p90_s",
       "s",
       "90th percentile of the members' time to strand",
       &m.time_to_strand_p90_s,
       {}},
      {"forecast_time_to_strand_s",
       "s",
       "time to strand of the unperturbed forecast drift",
       &m.forecast_time_to_strand_s,
       {}},
      {"left_domain_fraction",
       "1",
       "fraction of members that left the forecast's domain",
       &m.left_domain_fraction,
       {}},
  };
  for (CellVar& c : cells) {
    c.var = f.addVar(c.name, ncFloat, std::vector<NcDim>{td, yd, xd});
    c.var.setChunking(NcVar::nc_CHUNKED, chunks3);
    c.var.setFill(true, kNanF);
    c.var.putAtt("units", c.units);
    c.var.putAtt("long_name", c.long_name);
    if (c.units[0] == 's') {
      c.var.putAtt("comment",
                   "NaN on obstacles and where the drift does not strand within the longest "
                   "horizon");
    }
  }
  NcVar obst = f.addVar("obstacle", ncByte, std::vector<NcDim>{yd, xd});
  obst.putAtt("long_name", "obstacle mask (land or excluded water)");
  const signed char flags[2] = {0, 1};
  obst.putAtt("flag_values", ncByte, 2, flags);
  obst.putAtt("flag_meanings", "water obstacle");

  f.putAtt("Conventions", "CF-1.8");
  f.putAtt("title", "Hitchhike regional stranding-risk map (floating drifts)");
  f.putAtt("members", ncInt, m.members);
  f.putAtt("error_model", m.error_model);
  f.putAtt("error_rmse_mps", ncDouble, m.error_rmse_mps);
  f.putAtt("forecast_id", m.forecast_id);
  f.putAtt("forecast_end_time", FormatRfc3339(m.forecast_end_unix_s));
  f.putAtt("drift_dt_s", ncDouble, m.dt_s);
  for (const auto& [k, v] : extra) f.putAtt(k, v);
  f.putAtt("creation_time", FormatRfc3339(created_unix_s));
  f.putAtt("history",
           absl::StrCat(FormatRfc3339(created_unix_s), " hitchhike: regional stranding risk"));

  tv.putVar(m.starts_unix_s.data());
  std::vector<double> hours(nh);
  for (size_t h = 0; h < nh; ++h) hours[h] = m.horizons_s[h] / 3600;
  hv.putVar(hours.data());
  std::vector<double> coord(nlat);
  for (size_t j = 0; j < nlat; ++j) coord[j] = g.lat_deg(static_cast<int>(j));
  yv.putVar(coord.data());
  coord.resize(nlon);
  for (size_t i = 0; i < nlon; ++i) coord[i] = g.lon_deg(static_cast<int>(i));
  xv.putVar(coord.data());
  std::vector<signed char> mask(n);
  for (size_t q = 0; q < n; ++q) mask[q] = m.obstacle[q] ? 1 : 0;
  obst.putVar(mask.data());
  std::vector<float> slice(n);
  for (size_t s = 0; s < ns; ++s) {
    for (size_t h = 0; h < nh; ++h) {
      for (size_t q = 0; q < n; ++q) {
        slice[q] =
            m.obstacle[q]
                ? kNanF
                : m.probability[m.ProbabilityIndex(static_cast<int>(s), static_cast<int>(h), q)];
      }
      prob.putVar(std::vector<size_t>{s, h, 0, 0}, std::vector<size_t>{1, 1, nlat, nlon},
                  slice.data());
    }
    for (CellVar& c : cells) {
      for (size_t q = 0; q < n; ++q) {
        const float x = (*c.data)[m.CellIndex(static_cast<int>(s), q)];
        slice[q] = m.obstacle[q] || !std::isfinite(x) ? kNanF : x;
      }
      c.var.putVar(std::vector<size_t>{s, 0, 0}, std::vector<size_t>{1, nlat, nlon}, slice.data());
    }
  }
  f.close();
}

}  // namespace

absl::Status WriteRiskMapNetcdf(const RiskMap& map, const std::string& path, double created_unix_s,
                                const std::vector<std::pair<std::string, std::string>>& extra) {
  if (absl::Status s = map.Validate(); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("cannot write ", path, ": ", s.message()));
  }
  return WriteViaTempFile(
      path, [&](const std::string& tmp) { WriteFile(map, tmp, created_unix_s, extra); });
}

}  // namespace hh
