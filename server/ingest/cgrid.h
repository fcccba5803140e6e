// Arakawa C-grids read onto their centre points (NEMO T points, ROMS/CROCO rho points).
//
// Contract:
// - AverageFaces: t(j, i) = (face(j, i) + face(j - dj, i - di)) / 2 for a face array of fny x fnx
//   onto ny x nx centre points; NaN where either face is outside the array or NaN. Every C-grid
//   path uses it (the single-file NEMO path of curvilinear.h too).
// - Faces: a face whose mask (umask/vmask, mask_u/mask_v) is 0 is closed: no flow through it,
//   taken as 0 whatever the file holds there. A centre point whose mask (tmask, mask_rho) is 0 is
//   land; so is one with a face outside the array or an unmasked face that is fill (the edges of
//   a ROMS grid: the result is on the interior rho points).
// - Components on faces are along the grid axes (i, j): they are rotated to east/north at the
//   centre points (curvilinear.h FinishCurvilinear: by `angle` when given, else by the grid
//   direction from the centre coordinates), unless their standard_name says eastward/northward or
//   options.vector_frame is east-north. Mixed frames are refused.
// - ROMS/CROCO (IsRomsCGrid): a 2-D lon_rho/lat_rho of Ny x Nx, u on Ny x (Nx - 1) (u(j, i)
//   between rho(j, i) and rho(j, i + 1)) and v on (Ny - 1) x Nx, found from the sizes, whatever
//   the dimensions are called (ROMS eta_u/xi_u, CROCO eta_rho/xi_u). Masks mask_rho, mask_u,
//   mask_v and `angle` (radians unless its units say degrees) come from the same file. A level
//   dimension (s_rho) is read at its LAST level, the surface; ubar/vbar (no level) are read as
//   they are (--roms-barotropic picks them). Metadata: ingest.destaggered, ingest.level,
//   ingest.cgrid_masks.
// - NEMO (ReadNemoCGrid, for options.v_file or options.mesh_file): u in the one path (grid_U),
//   v in options.v_file (grid_V; default: the same file), T-point coordinates glamt/gphit (else
//   nav_lon/nav_lat) and masks tmask/umask/vmask (surface level; else *maskutil) in
//   options.mesh_file (default: the U file). U and V are on arrays of the T points' size; which
//   side of the T point they lie on is found from glamu/gphiu and glamv/gphiv (or the U and V
//   files' own 2-D coordinates), NEMO's east/north faces when neither is given. Times of the U
//   and V files must be equal. Refusals name the fix: --v-file when v is missing, --mesh when no
//   T coordinates are found, GRID_MISMATCH when the mesh's shape or points do not fit.
#ifndef HITCHHIKE_SERVER_INGEST_CGRID_H_
#define HITCHHIKE_SERVER_INGEST_CGRID_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/ingest/reader.h"
#include "server/planning/flow/forecast.h"

namespace hh::ingest {

void AverageFaces(const double* face, int fny, int fnx, int dj, int di, int ny, int nx, double* t);

// True if options select the NEMO multi-file reader.
bool WantsNemoCGrid(const ReadOptions& options);

absl::StatusOr<Forecast> ReadNemoCGrid(const std::vector<std::string>& paths,
                                       const ReadOptions& options);

bool IsRomsCGrid(int ncid, int uid, int vid);

absl::StatusOr<Forecast> ReadRomsCGrid(int ncid, const std::string& path, int uid, int vid,
                                       const std::string& source, const ReadOptions& options);

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_CGRID_H_
