// The reading engine shared by all forecast families: finds the velocity variables, decodes one
// file's surface currents on a regular lon/lat grid into a single-file Forecast.
//
// Contract (see reader.h for the overall rules):
// - u and v must have the same dimensions, unless they are a ROMS/CROCO C-grid beside 2-D
//   lon_rho/lat_rho (cgrid.h); otherwise STAGGERED_GRID ("unsupported: staggered grid"). They must
//   also sit on the same points: when their `coordinates` attributes name different lon/lat
//   variables whose values differ (by more than 1e-5 deg, or in size), they are a C-grid: when 2-D
//   T-point coordinates (nav_lon/nav_lat, glamt/gphit, lon_rho/lat_rho, ...) lie halfway between
//   the U points along i and the V points along j, u and v are averaged onto the T points
//   (curvilinear.h; ingest_meta "ingest.destaggered"); otherwise STAGGERED_GRID ("unsupported:
//   staggered C-grid", naming both sets and the fix).
// - Unstructured meshes (UGRID mesh_topology, a `mesh`/`location` attribute, or lon and lat along
//   u's one spatial dimension) are UNSUPPORTED: "unsupported: unstructured mesh (FESOM, ADCIRC,
//   ...)". Variable names are matched exactly, then ignoring case (`U`, `UVEL`); unit attributes
//   in any case (`units`, `Unit`, `UNITS`), time included.
//   Dimensions are (time, [one other, e.g. depth,] lat, lon) in any order; the time dimension may
//   be absent when a scalar time variable exists. Of the extra dimension the level nearest the
//   surface (smallest |coordinate|, else level 0) is read.
// - 2-D (curvilinear) lon/lat coordinates on the same points as u/v are regridded bilinearly
//   onto a regular grid at options.regrid_deg (0: the native spacing), see regrid.h.
// - Values are decoded (scale_factor/add_offset, _FillValue/missing_value/NaN as land, cm/s to
//   m/s); a decoded non-land |u| or |v| above kMaxCurrentMps is SPEED_OUT_OF_RANGE; a file
//   without one ocean node is ALL_LAND.
#ifndef HITCHHIKE_SERVER_INGEST_GRID_READER_H_
#define HITCHHIKE_SERVER_INGEST_GRID_READER_H_

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "server/ingest/nc_decode.h"
#include "server/ingest/reader.h"
#include "server/planning/flow/forecast.h"

namespace hh::ingest {

inline constexpr double kMaxCurrentMps = 10.0;

// True if the file has a variable of that name.
bool HasVar(int ncid, const char* name);

// A velocity component: `explicit_name` if not empty (MISSING_VARIABLE if absent), else the first
// variable whose standard_name is in `standard_names`, or contains every word of one of
// `standard_name_words`, else the first of `names` present.
struct VelocityLookup {
  std::vector<std::string> standard_names;
  std::vector<std::vector<std::string>> standard_name_words;
  std::vector<std::string> names;
  const char* direction = "eastward";
};
absl::StatusOr<int> FindVelocity(int ncid, const std::string& path,
                                 const std::string& explicit_name, const VelocityLookup& lookup);

// The provider's product name (global product_id, product, source or title), else `fallback`.
std::string ProductName(int ncid, const std::string& fallback);

// A forecast reference time in the file, if any (see reader.h).
std::optional<double> ReferenceTime(int ncid);

// SPEED_OUT_OF_RANGE for a decoded `value` of variable `varid` at time step k.
absl::Status SpeedError(const std::string& path, int ncid, int varid, double value, size_t k);

// One velocity variable's (y, x) slices, read one time step at a time and decoded to m/s
// (packing, fill as NaN) in file order: out[j * nx + i]. The variable's other dimension, if any,
// is read at its surface level. A failed read is TRUNCATED naming the step. Range checks are the
// caller's (SpeedError), since a reader may drop some file nodes.
// Limits (from the ReadOptions given): one slice is read in NetCDF reads of at most
// options.max_cells_per_read values (bands of whole chunks along the outer spatial dimension),
// the deadline checked before each, so one huge slice cannot outlast the deadline by more than
// one band; and before the first read a variable whose declared chunk is larger than
// options.max_decoded_bytes once decompressed is TOO_LARGE (limits.h CheckChunkSize).
class SliceReader {
 public:
  // pos_* are positions in `dims` (the variable's dimension ids); pos_time and pos_other may be
  // -1. ny, nx: the lengths of dims[pos_y] and dims[pos_x].
  SliceReader(int ncid, int varid, const std::vector<int>& dims, int pos_y, size_t ny, int pos_x,
              size_t nx, int pos_time, int pos_other, double unit_scale, std::string path,
              const ReadOptions& options);
  absl::Status Read(size_t k, std::vector<double>* out);
  absl::Status SpeedError(double value, size_t k) const;
  // Reads the other dimension at `level` instead of its surface level (ROMS s_rho: the last).
  void SetLevel(size_t level) {
    if (pos_other_ >= 0) start_[pos_other_] = level;
  }

 private:
  absl::Status CheckChunks();

  int ncid_, varid_, pos_time_, pos_other_;
  int pos_outer_;  // The spatial dimension that comes first in the variable's order.
  size_t ny_, nx_, stride_y_ = 1, stride_x_ = 1;
  size_t chunk_outer_ = 0;  // Chunk length along pos_outer_ (0: not chunked).
  bool chunks_checked_ = false;
  std::vector<size_t> start_, count_;
  std::vector<double> buf_;
  Packing packing_;
  std::string path_;
  const ReadOptions& options_;
};

// The frame of a velocity component (reader.h).
enum class VectorFrame { kEastNorth, kGrid, kUnknown };
// From a standard_name: grid_eastward_/grid_northward_ or an x / y word (x_sea_water_velocity,
// sea_water_x_velocity) is kGrid; eastward / northward is kEastNorth; otherwise kUnknown.
VectorFrame FrameFromStandardName(const std::string& standard_name);
// The frame the names of components without standard_name say, by '_'-separated tokens in any
// case: eastward/east/e in u and northward/north/n in v are east/north ("u_east", "v_north");
// x in u and y in v, xi and eta, or grid in both are grid-relative ("x_velocity", "u_x",
// "u_xi", "u_grid"); else kUnknown (plain "u"/"v", "uo"/"vo" say nothing). Used on grid_mapping
// grids only.
VectorFrame FrameFromVariableNames(const std::string& u_name, const std::string& v_name);

// Land stored as exact zeros: over nt steps of n nodes each (u and v laid out step by step, NaN =
// land), sets to NaN every node whose u and v are both exactly 0 at every step. Returns how many
// nodes it marked.
template <typename T>
size_t MarkZeroLand(std::vector<T>* u, std::vector<T>* v, size_t n) {
  const size_t nt = n == 0 ? 0 : u->size() / n;
  std::vector<uint8_t> zero(n, 1);
  for (size_t k = 0; k < nt; ++k) {
    const T* uk = u->data() + k * n;
    const T* vk = v->data() + k * n;
    for (size_t q = 0; q < n; ++q) {
      if (!(uk[q] == 0 && vk[q] == 0)) zero[q] = 0;  // a value, or NaN (already land)
    }
  }
  size_t count = 0;
  for (size_t q = 0; q < n; ++q) count += zero[q];
  if (count == 0) return 0;
  const T nan = std::numeric_limits<T>::quiet_NaN();
  for (size_t k = 0; k < nt; ++k) {
    for (size_t q = 0; q < n; ++q) {
      if (zero[q]) (*u)[k * n + q] = (*v)[k * n + q] = nan;
    }
  }
  return count;
}

// True if the file declares that its land is fill or NaN only (global attribute
// land_encoding = "fill", as WriteCfCurrents writes): exact zeros there are calm water.
bool DeclaresFillLand(int ncid);

// Records `count` more nodes taken as land from exact zeros in f->ingest_meta (see reader.h).
void NoteZeroLand(size_t count, std::vector<std::pair<std::string, std::string>>* meta);

// The single-file Forecast from decoded arrays (land as NaN): FlowField, ALL_LAND check,
// product name and issue time.
absl::StatusOr<Forecast> FinishForecast(int ncid, const std::string& path, const LonLatGrid& grid,
                                        std::vector<double> times, std::vector<float> u,
                                        std::vector<float> v, const std::string& source,
                                        const ReadOptions& options);

// The valid times of variable `uname` whose dimensions are `dims`: the coordinate of
// dims[pos_time], or a scalar `time` variable when pos_time < 0, decoded with the options' time
// overrides; without either, options.valid_time_unix_s (--valid-time) as the one time, else
// BAD_TIME naming it. NON_MONOTONIC_TIME / DUPLICATE_TIME if they are not strictly increasing.
absl::StatusOr<std::vector<double>> ReadValidTimes(int ncid, const std::vector<int>& dims,
                                                   int pos_time, const std::string& path,
                                                   const std::string& uname,
                                                   const ReadOptions& options);

// A family's Read(): finds u and v with the lookups (explicit names in options win), then
// ReadGridded.
absl::StatusOr<Forecast> ReadWithLookups(int ncid, const std::string& path, const VelocityLookup& u,
                                         const VelocityLookup& v, const std::string& source,
                                         const ReadOptions& options);

// Reads one file, with u and v already chosen. Sets source, product, issue time, files, flow.
absl::StatusOr<Forecast> ReadGridded(int ncid, const std::string& path, int uid, int vid,
                                     const std::string& source, const ReadOptions& options);

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_GRID_READER_H_
