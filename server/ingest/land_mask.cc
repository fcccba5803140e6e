#include "server/ingest/land_mask.h"

#include <netcdf.h>

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "server/ingest/errors.h"
#include "server/ingest/file_check.h"
#include "server/ingest/nc_decode.h"
#include "server/ingest/nc_dims.h"
#include "server/ingest/netcdf/netcdf_util.h"

namespace hh::ingest {
namespace {

using netcdf_util::TextAtt;

// An open mask variable, its last two dimensions read at index 0 of the others.
struct Mask {
  int ncid = -1, varid = -1;
  std::unique_ptr<netcdf_util::NcCloser> closer;  // set when the mask file is not the forecast's
  std::string name, file;
  std::vector<int> dims;  // all of the variable's
  size_t ny = 0, nx = 0;
  bool land_is_one = false;
  std::vector<double> values;  // ny * nx, decoded (fill as NaN)

  bool Water(size_t q) const {
    const double x = values[q];
    return std::isfinite(x) && (land_is_one ? x <= 0.5 : x > 0.5);
  }
  std::string Describe() const {
    return absl::StrCat("'", name, "' in ", file,
                        land_is_one ? " (a land mask: 1 = land)" : " (1 = water, 0 = land)");
  }
};

int FindNoCase(int ncid, const std::string& name) {
  int nvars = 0;
  nc_inq_nvars(ncid, &nvars);
  const std::string lower = absl::AsciiStrToLower(name);
  for (int id = 0; id < nvars; ++id) {
    if (absl::AsciiStrToLower(VarName(ncid, id)) == lower) return id;
  }
  return -1;
}

absl::StatusOr<std::unique_ptr<Mask>> OpenMask(int forecast_ncid, const std::string& path,
                                               const ReadOptions& options) {
  auto m = std::make_unique<Mask>();
  m->file = options.mask_file.empty() ? path : options.mask_file;
  if (options.mask_file.empty()) {
    m->ncid = forecast_ncid;
  } else {
    absl::StatusOr<int> ncid = OpenChecked(options.mask_file);
    if (!ncid.ok()) return ncid.status();  // its own reason, naming the file
    m->ncid = *ncid;
    m->closer = std::make_unique<netcdf_util::NcCloser>(*ncid);
  }
  if (!options.mask_var.empty()) {
    m->varid = FindNoCase(m->ncid, options.mask_var);
  } else {
    int nvars = 0;
    nc_inq_nvars(m->ncid, &nvars);
    for (int id = 0; id < nvars && m->varid < 0; ++id) {
      const std::string sn = Normalized(TextAtt(m->ncid, id, "standard_name").value_or(""));
      if (sn == "sea_binary_mask" || sn == "land_binary_mask") m->varid = id;
    }
    for (const char* n :
         {"mask", "tmask", "mask_rho", "lsm", "land_mask", "landmask", "land_sea_mask"}) {
      if (m->varid < 0) m->varid = FindNoCase(m->ncid, n);
    }
  }
  if (m->varid < 0) {
    return IngestError(
        IngestReason::kMissingVariable,
        absl::StrCat(m->file, ": no mask variable ",
                     options.mask_var.empty()
                         ? "(looked for standard_name sea_binary_mask/land_binary_mask and mask, "
                           "tmask, mask_rho, lsm, land_mask, landmask)"
                         : absl::StrCat("'", options.mask_var, "'"),
                     "; name it with --mask ", options.mask_file.empty() ? "" : options.mask_file,
                     ":VAR"));
  }
  m->name = VarName(m->ncid, m->varid);
  m->dims = VarDims(m->ncid, m->varid);
  if (m->dims.size() < 2) {
    return IngestError(IngestReason::kGridMismatch,
                       absl::StrCat(m->file, ": mask '", m->name, "' has ", m->dims.size(),
                                    " dimension(s); a mask needs two (y, x) or (lat, lon)"));
  }
  const std::string sn = Normalized(TextAtt(m->ncid, m->varid, "standard_name").value_or(""));
  const std::string lower = absl::AsciiStrToLower(m->name);
  m->land_is_one = sn == "land_binary_mask" || lower == "lsm" || lower == "land_mask" ||
                   lower == "landmask" || lower == "land_sea_mask";
  const size_t nd = m->dims.size();
  m->ny = DimLen(m->ncid, m->dims[nd - 2]);
  m->nx = DimLen(m->ncid, m->dims[nd - 1]);
  std::vector<size_t> start(nd, 0), count(nd, 1);
  count[nd - 2] = m->ny;
  count[nd - 1] = m->nx;
  std::vector<double> raw(m->ny * m->nx);
  if (!raw.empty() &&
      nc_get_vara_double(m->ncid, m->varid, start.data(), count.data(), raw.data()) != NC_NOERR) {
    return IngestError(IngestReason::kTruncated,
                       absl::StrCat(m->file, ": cannot read mask '", m->name, "'"));
  }
  const Packing packing = ReadPacking(m->ncid, m->varid, 1.0);
  m->values.resize(raw.size());
  for (size_t q = 0; q < raw.size(); ++q) m->values[q] = Decode(raw[q], packing);
  return m;
}

void NoteMask(const Mask& m, size_t count, std::vector<std::pair<std::string, std::string>>* meta) {
  meta->emplace_back("ingest.mask",
                     absl::StrCat(m.Describe(), ": ", count, " nodes made land by the mask"));
}

absl::Status NoWater(const Mask& m) {
  return IngestError(IngestReason::kAllLand,
                     absl::StrCat(m.file, ": the mask ", m.Describe(),
                                  " leaves no water; check its convention or name another "
                                  "variable with --mask FILE:VAR"));
}

// The index along a mask axis of coordinate x, or -1 when no mask node is within 1e-2 of a cell.
int AxisIndex(const RegularAxis& ax, double x, bool is_lon) {
  double d = x - ax.x0;
  if (is_lon) {
    d = std::remainder(d, 360.0);
    if (d < -0.01 * ax.dx) d += 360.0;
  }
  const double t = d / ax.dx;
  const long k = std::lround(t);
  if (k < 0 || k >= ax.n || std::abs(t - static_cast<double>(k)) > 1e-2) return -1;
  return ax.file_index[k];
}

}  // namespace

bool WantsMask(const ReadOptions& options) {
  return !options.mask_file.empty() || !options.mask_var.empty();
}

absl::Status ApplySourceMask(int ncid, const std::string& path, const ReadOptions& options, int ny,
                             int nx, std::vector<double>* u, std::vector<double>* v,
                             std::vector<std::pair<std::string, std::string>>* meta,
                             bool* applied) {
  *applied = false;
  if (!WantsMask(options)) return absl::OkStatus();
  absl::StatusOr<std::unique_ptr<Mask>> m = OpenMask(ncid, path, options);
  if (!m.ok()) return m.status();
  if ((*m)->ny != static_cast<size_t>(ny) || (*m)->nx != static_cast<size_t>(nx)) {
    return absl::OkStatus();  // not on these nodes: tried on the regular result
  }
  const size_t ns = static_cast<size_t>(ny) * nx, nt = ns == 0 ? 0 : u->size() / ns;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  size_t count = 0, water = 0;
  for (size_t q = 0; q < ns; ++q) {
    if ((*m)->Water(q)) {
      water += nt > 0 && std::isfinite((*u)[q]);
      continue;
    }
    count += nt > 0 && std::isfinite((*u)[q]) && std::isfinite((*v)[q]);
    for (size_t k = 0; k < nt; ++k) (*u)[k * ns + q] = (*v)[k * ns + q] = nan;
  }
  if (water == 0) return NoWater(**m);
  NoteMask(**m, count, meta);
  *applied = true;
  return absl::OkStatus();
}

absl::Status ApplyGridMask(Forecast* f, const std::string& path, const ReadOptions& options) {
  if (!WantsMask(options)) return absl::OkStatus();
  for (const auto& kv : f->ingest_meta) {
    if (kv.first == "ingest.mask") return absl::OkStatus();
  }
  const LonLatGrid& g = f->flow.grid();
  std::unique_ptr<Mask> m;
  {
    std::optional<int> own;  // a mask in the forecast file itself: reopen it
    std::unique_ptr<netcdf_util::NcCloser> own_closer;
    if (options.mask_file.empty()) {
      absl::StatusOr<int> ncid = OpenChecked(path);
      if (!ncid.ok()) return ncid.status();
      own = *ncid;
    }
    absl::StatusOr<std::unique_ptr<Mask>> opened = OpenMask(own.value_or(-1), path, options);
    if (!opened.ok()) {
      if (own) nc_close(*own);
      return opened.status();
    }
    m = std::move(*opened);
    if (own) m->closer = std::make_unique<netcdf_util::NcCloser>(*own);
  }
  const size_t nd = m->dims.size();
  const int ydim = m->dims[nd - 2], xdim = m->dims[nd - 1];
  const std::string fix = absl::StrFormat(
      "the forecast is on a regular grid of %d x %d nodes, lon %g..%g, lat %g..%g (step %g x "
      "%g deg); give a mask on the forecast's own grid, e.g. regrid it with cdo "
      "remapnn,FORECAST_FILE MASK_FILE OUT, or leave out --mask",
      g.nlon, g.nlat, g.lon0_deg, g.lon_max_deg(), g.lat0_deg, g.lat_max_deg(), g.dlon_deg,
      g.dlat_deg);
  if (ClassifyDim(m->ncid, ydim) != AxisKind::kLat ||
      ClassifyDim(m->ncid, xdim) != AxisKind::kLon) {
    return IngestError(
        IngestReason::kGridMismatch,
        absl::StrCat(m->file, ": mask '", m->name, "' is on ", DimList(m->ncid, m->dims),
                     " without 1-D latitude/longitude coordinates and not on the "
                     "forecast's native points; ",
                     fix));
  }
  bool lat_float = false, lon_float = false;
  absl::StatusOr<std::vector<double>> lat = ReadCoordValues(m->ncid, ydim, m->file, &lat_float);
  if (!lat.ok()) return lat.status();
  absl::StatusOr<std::vector<double>> lon = ReadCoordValues(m->ncid, xdim, m->file, &lon_float);
  if (!lon.ok()) return lon.status();
  absl::StatusOr<RegularAxis> ax_lat =
      FitRegularAxis(std::move(*lat), false, lat_float, m->file, "mask latitude");
  if (!ax_lat.ok()) return ax_lat.status();
  absl::StatusOr<RegularAxis> ax_lon =
      FitRegularAxis(std::move(*lon), true, lon_float, m->file, "mask longitude");
  if (!ax_lon.ok()) return ax_lon.status();
  const size_t n = g.size(), nt = f->flow.num_times();
  std::vector<uint8_t> dry(n, 0);
  for (int j = 0; j < g.nlat; ++j) {
    const int jj = AxisIndex(*ax_lat, g.lat_deg(j), false);
    for (int i = 0; i < g.nlon; ++i) {
      const int ii = AxisIndex(*ax_lon, g.lon_deg(i), true);
      if (jj < 0 || ii < 0) {
        return IngestError(
            IngestReason::kGridMismatch,
            absl::StrFormat("%s: mask '%s' (lon %g.., step %g, %d nodes; lat %g.., step %g, %d "
                            "nodes) has no node at the forecast's node lon %g, lat %g: %s",
                            m->file, m->name, ax_lon->x0, ax_lon->dx, ax_lon->n, ax_lat->x0,
                            ax_lat->dx, ax_lat->n, g.lon_deg(i), g.lat_deg(j), fix));
      }
      dry[g.index(i, j)] = !m->Water(static_cast<size_t>(jj) * m->nx + ii);
    }
  }
  const std::vector<uint8_t>& land = f->flow.land_mask();
  size_t count = 0;
  for (size_t q = 0; q < n; ++q) count += dry[q] && !land[q];
  std::vector<float> u(nt * n), v(nt * n);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t k = 0; k < nt; ++k) {
    for (size_t q = 0; q < n; ++q) {
      const bool out = land[q] || dry[q];
      u[k * n + q] = out ? nan : f->flow.u_slice(k)[q];
      v[k * n + q] = out ? nan : f->flow.v_slice(k)[q];
    }
  }
  absl::StatusOr<FlowField> flow =
      FlowField::Create(g, f->flow.times_unix_s(), std::move(u), std::move(v), f->flow.source_id());
  if (!flow.ok()) {
    return IngestError(IngestReason::kUnsupported, std::string(flow.status().message()));
  }
  if (flow->land_fraction() >= 1.0) return NoWater(*m);
  f->flow = std::move(*flow);
  NoteMask(*m, count, &f->ingest_meta);
  return absl::OkStatus();
}

}  // namespace hh::ingest
