#include "server/ingest/bgc_reader.h"

#include <netcdf.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "server/ingest/errors.h"
#include "server/ingest/file_check.h"
#include "server/ingest/grid_reader.h"
#include "server/ingest/nc_decode.h"
#include "server/ingest/nc_dims.h"
#include "server/ingest/netcdf/netcdf_util.h"

namespace hh::ingest {
namespace {

using netcdf_util::NcCloser;
using netcdf_util::TextAtt;

struct Role {
  const char* what;  // "temperature", ...
  const char* name;  // the CMEMS name
  std::vector<std::string> names;
  std::vector<std::string> standard_names;
  double lo, hi;      // plausible decoded range
  const char* units;  // after conversion
};

const Role& TemperatureRole() {
  static const Role r{"temperature",
                      "thetao",
                      {"thetao", "votemper", "temp", "temperature", "sst", "analysed_sst"},
                      {"sea_water_potential_temperature", "sea_water_temperature",
                       "sea_water_conservative_temperature", "sea_surface_temperature"},
                      -5,
                      45,
                      "degC"};
  return r;
}
const Role& NitrateRole() {
  static const Role r{
      "nitrate", "no3", {"no3", "nitrate"}, {"mole_concentration_of_nitrate_in_sea_water"},
      -1,        100,   "mmol m-3"};
  return r;
}
const Role& PhosphateRole() {
  static const Role r{"phosphate",
                      "po4",
                      {"po4", "phosphate"},
                      {"mole_concentration_of_phosphate_in_sea_water"},
                      -1,
                      100,
                      "mmol m-3"};
  return r;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The variable of a role in one file, or -1; MISSING_VARIABLE for an explicit name not there.
absl::StatusOr<int> FindRoleVar(int ncid, const std::string& path, const std::string& explicit_name,
                                const Role& role) {
  int nvars = 0;
  nc_inq_nvars(ncid, &nvars);
  if (!explicit_name.empty()) {
    int id = -1;
    if (nc_inq_varid(ncid, explicit_name.c_str(), &id) == NC_NOERR) return id;
    return IngestError(IngestReason::kMissingVariable,
                       absl::StrCat(path, ": no variable '", explicit_name, "' (", role.what, ")"));
  }
  for (const std::string& n : role.names) {
    int id = -1;
    if (nc_inq_varid(ncid, n.c_str(), &id) == NC_NOERR) return id;
  }
  for (int v = 0; v < nvars; ++v) {
    const std::string name = Lower(VarName(ncid, v));
    for (const std::string& n : role.names) {
      if (name == n) return v;
    }
  }
  for (int v = 0; v < nvars; ++v) {
    const std::string sn = TextAtt(ncid, v, "standard_name").value_or("");
    for (const std::string& s : role.standard_names) {
      if (sn == s && !VarDims(ncid, v).empty()) return v;
    }
  }
  return -1;
}

// scale and offset from the file's units to the role's; sets *assumed when the file has none.
absl::StatusOr<std::pair<double, double>> UnitConversion(int ncid, int varid, const Role& role,
                                                         const std::string& path, bool* assumed) {
  const std::optional<std::string> units = UnitsAtt(ncid, varid);
  *assumed = !units || units->empty();
  if (*assumed) return std::pair{1.0, 0.0};
  std::string u = absl::StrReplaceAll(Normalized(*units), {{" ", ""}, {"**", ""}, {"^", ""}});
  if (&role == &TemperatureRole()) {
    for (const char* c : {"degrees_c", "degree_c", "degc", "celsius", "c", "degreesc",
                          "degreescelsius", "°c", "deg_c"}) {
      if (u == c) return std::pair{1.0, 0.0};
    }
    for (const char* k : {"k", "kelvin", "degk", "degrees_k", "degree_k", "degreesk"}) {
      if (u == k) return std::pair{1.0, -273.15};
    }
  } else {
    for (const char* m :
         {"mmolm-3", "mmol/m3", "mmol.m-3", "mmol/m-3", "umol/l", "µmol/l", "micromol/l",
          "micromole/l", "umoll-1", "µmoll-1", "1e-3molm-3", "millimolem-3", "mmolm3"}) {
      if (u == m) return std::pair{1.0, 0.0};
    }
    for (const char* m : {"molm-3", "mol/m3", "mol.m-3", "molm3"}) {
      if (u == m) return std::pair{1000.0, 0.0};
    }
  }
  return IngestError(
      IngestReason::kUnknownUnits,
      absl::StrCat(path, ": unknown units '", *units, "' for ", role.what, " '",
                   VarName(ncid, varid), "' (expected ",
                   &role == &TemperatureRole() ? "degrees_C or K" : "mmol m-3", ")"));
}

struct Block {
  LonLatGrid grid;
  std::vector<double> times;
  std::vector<float> values;
  std::string file;
};

absl::StatusOr<Block> ReadBlock(int ncid, const std::string& path, int varid, const Role& role,
                                const ReadOptions& options, std::vector<std::string>* notes) {
  const std::string name = VarName(ncid, varid);
  const std::vector<int> dims = VarDims(ncid, varid);
  const int ndims = static_cast<int>(dims.size());
  int pos_time = -1, pos_lat = -1, pos_lon = -1, pos_other = -1;
  bool bad = ndims < 2 || ndims > 4;
  for (int d = 0; d < ndims && !bad; ++d) {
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
    if (*slot >= 0) bad = true;
    *slot = d;
  }
  if (bad || pos_lat < 0 || pos_lon < 0) {
    return IngestError(
        IngestReason::kUnsupported,
        absl::StrCat(path, ": ", role.what, " '", name, "' has dimensions ", DimList(ncid, dims),
                     ", expected (time, [depth,] lat, lon) on a regular grid"));
  }
  bool assumed = false;
  absl::StatusOr<std::pair<double, double>> conv =
      UnitConversion(ncid, varid, role, path, &assumed);
  if (!conv.ok()) return conv.status();
  if (assumed) {
    notes->push_back(
        absl::StrCat(path, ": ", role.what, " '", name, "' has no units; taken as ", role.units));
  }
  absl::StatusOr<std::vector<double>> times =
      ReadValidTimes(ncid, dims, pos_time, path, name, options);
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
  Block b;
  b.grid = *grid;
  b.times = *times;
  b.file = path;
  const size_t n = grid->size(), nt = times->size();
  const size_t file_nlon = DimLen(ncid, dims[pos_lon]);
  b.values.resize(nt * n);
  SliceReader reader(ncid, varid, dims, pos_lat, DimLen(ncid, dims[pos_lat]), pos_lon, file_nlon,
                     pos_time, pos_other, 1.0, path, options);
  std::vector<double> slice;
  size_t valid = 0;
  for (size_t k = 0; k < nt; ++k) {
    if (absl::Status s = reader.Read(k, &slice); !s.ok()) return s;
    float* out = b.values.data() + k * n;
    for (int j = 0; j < ax_lat->n; ++j) {
      const size_t jj = ax_lat->file_index[j];
      for (int i = 0; i < ax_lon->n; ++i) {
        double v = slice[jj * file_nlon + ax_lon->file_index[i]];
        if (std::isfinite(v)) {
          v = v * conv->first + conv->second;
          if (v < role.lo || v > role.hi) {
            return IngestError(
                IngestReason::kUnknownUnits,
                absl::StrFormat("%s: %s '%s' = %g %s at (%.3f, %.3f), step %d: outside %g..%g "
                                "(wrong units or packing?)",
                                path, role.what, name, v, role.units, grid->lon_deg(i),
                                grid->lat_deg(j), k, role.lo, role.hi));
          }
          ++valid;
        }
        out[grid->index(i, j)] = static_cast<float>(v);
      }
    }
  }
  if (valid == 0) {
    return IngestError(IngestReason::kAllLand,
                       absl::StrCat(path, ": ", role.what, " '", name, "' has no data (all fill)"));
  }
  return b;
}

absl::StatusOr<ScalarField> Combine(std::vector<Block> blocks, const Role& role,
                                    const std::string& product) {
  std::sort(blocks.begin(), blocks.end(),
            [](const Block& a, const Block& b) { return a.times.front() < b.times.front(); });
  std::vector<double> all;
  for (const Block& b : blocks) all.insert(all.end(), b.times.begin(), b.times.end());
  std::sort(all.begin(), all.end());
  for (size_t k = 1; k < all.size(); ++k) {
    if (all[k] == all[k - 1]) {
      return IngestError(IngestReason::kDuplicateTime,
                         absl::StrFormat("%s: time %.0f appears twice (the same file given twice, "
                                         "or files that overlap)",
                                         role.what, all[k]));
    }
  }
  std::vector<double> times;
  std::vector<float> values;
  std::vector<std::string> files;
  for (const Block& b : blocks) {
    if (!b.grid.SameNodes(blocks.front().grid)) {
      return IngestError(IngestReason::kGridMismatch,
                         absl::StrCat(b.file, ": ", role.what, " is on another grid than in ",
                                      blocks.front().file));
    }
    times.insert(times.end(), b.times.begin(), b.times.end());
    values.insert(values.end(), b.values.begin(), b.values.end());
    files.push_back(std::filesystem::path(b.file).filename().string());
  }
  if (absl::Status s =
          CheckTimeOrder(times, absl::StrCat(role.what, " in ", absl::StrJoin(files, ", ")));
      !s.ok()) {
    return s;
  }
  const std::string source =
      absl::StrCat(product, ": ", files.front(),
                   files.size() > 1 ? absl::StrFormat(" (+%d files)", files.size() - 1) : "");
  absl::StatusOr<ScalarField> f = ScalarField::Create(
      blocks.front().grid, std::move(times), std::move(values), role.name, role.units, source);
  if (!f.ok()) return IngestError(IngestReason::kUnsupported, std::string(f.status().message()));
  return f;
}

}  // namespace

absl::StatusOr<BgcFields> ReadBgcFields(const std::vector<std::string>& paths,
                                        const BgcReadOptions& options) {
  if (paths.empty()) return IngestError(IngestReason::kNotFound, "no biogeochemistry files given");
  const Role* roles[3] = {&TemperatureRole(), &NitrateRole(), &PhosphateRole()};
  const std::string* explicit_names[3] = {&options.temperature_var, &options.nitrate_var,
                                          &options.phosphate_var};
  std::vector<Block> blocks[3];
  BgcFields out;
  for (const std::string& path : paths) {
    absl::StatusOr<int> ncid = OpenChecked(path);
    if (!ncid.ok()) return ncid.status();
    NcCloser closer(*ncid);
    if (out.product.empty()) {
      out.product = ProductName(*ncid, std::filesystem::path(path).filename().string());
    }
    bool any = false;
    for (int r = 0; r < 3; ++r) {
      // An explicit name need only be in one of several files.
      absl::StatusOr<int> v =
          FindRoleVar(*ncid, path, paths.size() > 1 ? "" : *explicit_names[r], *roles[r]);
      if (!v.ok()) return v.status();
      int varid = *v;
      if (paths.size() > 1 && !explicit_names[r]->empty()) {
        if (nc_inq_varid(*ncid, explicit_names[r]->c_str(), &varid) != NC_NOERR) varid = -1;
      }
      if (varid < 0) continue;
      absl::StatusOr<Block> b = ReadBlock(*ncid, path, varid, *roles[r], options.read, &out.notes);
      if (!b.ok()) return b.status();
      blocks[r].push_back(std::move(*b));
      any = true;
    }
    if (!any) {
      out.notes.push_back(absl::StrCat(path, ": no temperature, nitrate or phosphate variable"));
    }
  }
  for (int r = 0; r < 3; ++r) {
    if (blocks[r].empty()) {
      if (!explicit_names[r]->empty()) {
        return IngestError(IngestReason::kMissingVariable,
                           absl::StrCat("no file has the ", roles[r]->what, " variable '",
                                        *explicit_names[r], "'"));
      }
      out.notes.push_back(
          absl::StrCat("no ", roles[r]->what, " (", roles[r]->name, ") in the files",
                       r == 0 ? "" : "; the growth model falls back on its nutrient climatology"));
      continue;
    }
    absl::StatusOr<ScalarField> f = Combine(std::move(blocks[r]), *roles[r], out.product);
    if (!f.ok()) return f.status();
    (r == 0   ? out.temperature_c
     : r == 1 ? out.nitrate_mmolpm3
              : out.phosphate_mmolpm3) = std::move(*f);
  }
  if (!out.temperature_c && !out.nitrate_mmolpm3 && !out.phosphate_mmolpm3) {
    return IngestError(
        IngestReason::kMissingVariable,
        absl::StrCat(paths.front(),
                     paths.size() > 1 ? absl::StrFormat(" (and %d more)", paths.size() - 1) : "",
                     ": no temperature (thetao), nitrate (no3) or phosphate (po4)"));
  }
  return out;
}

}  // namespace hh::ingest
