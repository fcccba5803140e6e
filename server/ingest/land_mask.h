// Land/sea masks given by the user (--mask FILE[:VAR], ReadOptions::mask_file / mask_var).
//
// Contract:
// - The mask is variable options.mask_var of options.mask_file (empty file: the forecast file
//   itself). Without a name it is the first variable whose standard_name is sea_binary_mask or
//   land_binary_mask, else the first of mask, tmask, mask_rho, lsm, land_mask, landmask,
//   land_sea_mask (names in any case); none: MISSING_VARIABLE naming --mask FILE:VAR. A mask file
//   that cannot be opened keeps its file_check.h reason (NOT_FOUND, NOT_NETCDF, ...).
// - Convention: a water mask (1 = water, 0 = land: NEMO tmask, ROMS mask_rho, sea_binary_mask)
//   unless the variable is a land mask (standard_name land_binary_mask, or named lsm, land_mask,
//   landmask, land_sea_mask, which ERA5 and most atmospheric models write as a land fraction):
//   water is a value above 0.5 in a water mask, at or below 0.5 in a land mask; fill or NaN is
//   land. Dimensions before the last two are read at index 0 (NEMO tmask(t, z, y, x): the
//   surface level).
// - ApplySourceMask works on the source nodes of a curvilinear grid (ny x nx) and applies the
//   mask only when its last two dimensions have those lengths (*applied); otherwise it leaves
//   the field alone and ApplyGridMask is tried on the regular result.
// - ApplyGridMask works on a forecast's regular lon/lat grid: the mask's last two dimensions need
//   1-D latitude/longitude coordinates with a node at every forecast node (to 1e-2 of a cell),
//   else GRID_MISMATCH naming both grids and the fix. It does nothing when no mask is asked for
//   or when "ingest.mask" is already set.
// - Both record "ingest.mask" (the variable, file, convention and the count of nodes it made
//   land) in the metadata. A mask that leaves no water is ALL_LAND naming the convention.
#ifndef HITCHHIKE_SERVER_INGEST_LAND_MASK_H_
#define HITCHHIKE_SERVER_INGEST_LAND_MASK_H_

#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "server/ingest/reader.h"
#include "server/planning/flow/forecast.h"

namespace hh::ingest {

// True if options ask for a mask.
bool WantsMask(const ReadOptions& options);

// u and v: nt steps of ny * nx nodes (NaN = land). `ncid` is the forecast file.
absl::Status ApplySourceMask(int ncid, const std::string& path, const ReadOptions& options, int ny,
                             int nx, std::vector<double>* u, std::vector<double>* v,
                             std::vector<std::pair<std::string, std::string>>* meta, bool* applied);

// `path` is the forecast's (first) file, for a mask inside it.
absl::Status ApplyGridMask(Forecast* f, const std::string& path, const ReadOptions& options);

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_LAND_MASK_H_
