// Bathymetry: a regular lon/lat grid of sea-floor / land elevation, read from NetCDF.
//
// Contract:
// - elevation_m is positive up (ocean negative, land positive), laid out like LonLatGrid
//   (row-major, rows south to north). NaN marks nodes without data (_FillValue, missing_value,
//   or |value| >= 1e30); consumers treat NaN as "unknown, unsafe".
// - ReadBathymetry accepts a 2-D variable over a latitude and a longitude coordinate (either
//   order). Variable choice, in order: a 2-D variable whose standard_name is a depth
//   (sea_floor_depth_below_sea_level, depth) or a height (height_above_reference_ellipsoid,
//   height_above_mean_sea_level, altitude, elevation, z); else one named (case-insensitive)
//   ROSE (ETOPO5), elevation (GEBCO), z, altitude, height, topo, depth, bathymetry, deptho.
// - Axes are found by name (lat/latitude/ETOPO05_Y, lon/longitude/ETOPO05_X), else by the
//   coordinate's standard_name, axis or units (degrees_north/degrees_east), so GMT-style x/y
//   grids need degree units and projected (metre) grids are rejected. Coordinates are read as
//   stored and must be regular: every step within 1e-3 of the mean step (plus float32 rounding for
//   float axes). The grid uses the mean step, e.g. ETOPO5's 0.0833341 deg, not a nominal 5'.
//   Descending axes are reversed; longitudes crossing the dateline are unwrapped into one
//   increasing range.
// - Longitudes: the western edge is moved by a multiple of 360 into [-180, 180), so a 0-360 cut
//   east of 180E (ETOPO5 231-238E) reads as -129..-122 and matches -180..180 planning grids; an
//   axis may still extend past 180 (e.g. 170..190). CoarsenShallowest wraps longitudes modulo
//   360 in any case.
// - Sign convention, first rule that applies (the rule used is written to sign_convention_note):
//   1. a `positive` attribute "up" or "down";
//   2. the standard_name: depth names are positive down, height names positive up;
//   3. the variable name: ROSE, elevation, z, altitude, height, topo are positive up;
//   4. depth-like names (depth, bathymetry, deptho) without 1-3: positive down if at least half
//      of the finite values are > 0 (sea-floor depths), else positive up.
//   Positive-down data are negated on read.
// - scale_factor / add_offset are applied. Latitudes must stay within [-89, 89] (LonLatGrid).
// - Every failure is an absl::Status with a one-line message naming the file.
#ifndef HITCHHIKE_SERVER_INGEST_BATHY_BATHYMETRY_H_
#define HITCHHIKE_SERVER_INGEST_BATHY_BATHYMETRY_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh {

struct Bathymetry {
  LonLatGrid grid;
  std::vector<float> elevation_m;  // positive up, ocean negative; NaN = no data
  std::string source;              // "<file>:<variable>"
  std::string sign_convention_note;
};

absl::StatusOr<Bathymetry> ReadBathymetry(const std::string& path);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_INGEST_BATHY_BATHYMETRY_H_
