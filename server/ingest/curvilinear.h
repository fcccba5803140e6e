// Reading files on curvilinear grids: 2-D lon/lat coordinate variables on the same points as
// u/v, regridded bilinearly onto a regular grid (regrid.h) at options.regrid_deg (0: the
// native spacing).
//
// Contract: `dims` are u's dimensions (v has the same ones; staggering is rejected earlier).
// Besides the two dimensions of the 2-D coordinates, u may have a time dimension and one other
// (e.g. depth; its surface level is read). Failures are IngestError statuses; the result is a
// single-file Forecast as from ReadGridded.
// Nodes with invalid coordinates (non-finite, the coordinate's fill value, out of range, or NEMO's
// (0, 0) points of eliminated land processors) are land and do not shape the regular grid's hull
// or spacing; their count is ingest_meta "ingest.invalid_coordinate_nodes". Land stored as exact
// zeros is found on the source nodes, per file (reader.h). Grid-relative components (`frame`, or
// kUnknown with an `angle` variable) are rotated to east/north on the source nodes, before
// regridding (reader.h gives the rule); kUnknown without `angle` is UNSUPPORTED.
#ifndef HITCHHIKE_SERVER_INGEST_CURVILINEAR_H_
#define HITCHHIKE_SERVER_INGEST_CURVILINEAR_H_

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "server/ingest/grid_reader.h"
#include "server/ingest/mapped_grid.h"
#include "server/ingest/reader.h"
#include "server/planning/flow/forecast.h"

namespace hh::ingest {

// A C-grid on one set of dimensions (NEMO: u on U points, v on V points, T-point coordinates in
// the file): u at (j, i) lies between T points i and i + u_di (u_di = +1: east face, -1: west
// face), v between T rows j and j + v_dj.
struct CGrid {
  int lon_id = -1, lat_id = -1;  // the T-point coordinates
  int u_di = 1, v_dj = 1;
};
// The C-grid layout of u and v whose `coordinates` name different lon/lat variables, found from
// the coordinates' values (each U point halfway between two T points along i, each V point along
// j), or nullopt.
std::optional<CGrid> FindCGrid(int ncid, int u_lon, int u_lat, int v_lon, int v_lat);

// 1 where node q of ny x nx 2-D coordinates (variables lon_id, lat_id of ncid, for their fill
// values) can be used (see above: finite, in range, not a lone (0, 0)).
std::vector<uint8_t> ValidCoordinates(int ncid, int lon_id, int lat_id,
                                      const std::vector<double>& lon,
                                      const std::vector<double>& lat, int ny, int nx);

// +1 if point (j, i) of (plon, plat) lies halfway between T(j, i) and T(j + dj, i + di) for at
// least 90 % of the interior nodes, -1 if halfway between T(j - dj, i - di) and T(j, i), else 0.
// All arrays are ny x nx.
int FaceSide(const std::vector<double>& plon, const std::vector<double>& plat,
             const std::vector<double>& tlon, const std::vector<double>& tlat, int ny, int nx,
             int dj, int di);

// An angle variable (ROMS `angle`: from east to the i axis) in radians, unless its units say
// degrees.
absl::StatusOr<std::vector<double>> ReadAngle(int ncid, int angle_id, const std::string& path);

// Both components on the source nodes of a curvilinear grid (T or rho points, after any
// destaggering), before masking, rotation and regridding.
struct SourceField {
  int ny = 0, nx = 0;
  std::vector<double> lon, lat;   // ny * nx, row-major
  std::vector<uint8_t> valid;     // ValidCoordinates
  std::vector<double> angle_rad;  // per node, the i axis from east; empty: from the lon/lat
  std::string angle_name = "angle";
  std::vector<double> times;
  std::vector<double> u, v;  // times.size() * ny * nx, m/s, NaN = land
  std::vector<std::pair<std::string, std::string>> meta;
};

// The shared tail of every curvilinear read: invalid nodes and the options' mask on these nodes
// (land_mask.h) become land, then land from exact zeros, rotation of grid-relative components
// (frame kGrid: by angle_rad, else by the grid direction), the regrid and FinishForecast.
// `ncid` is the forecast file (product name, issue time, land_encoding, a mask in the file).
absl::StatusOr<Forecast> FinishCurvilinear(int ncid, const std::string& path, SourceField field,
                                           VectorFrame frame, const std::string& source,
                                           const ReadOptions& options);

// With `cgrid`, u and v are first averaged from their faces onto the T points (a T point without
// both faces is land) and the T coordinates are used. With `coords` (mapped_grid.h), those
// computed 2-D lon/lat are used instead of the file's, and grid-relative components along a
// decreasing 1-D axis change sign first.
absl::StatusOr<Forecast> ReadCurvilinear(int ncid, const std::string& path, int uid, int vid,
                                         const std::vector<int>& dims, double uscale, double vscale,
                                         VectorFrame frame, const std::string& source,
                                         const ReadOptions& options, const CGrid* cgrid = nullptr,
                                         const Coords2d* coords = nullptr);

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_CURVILINEAR_H_
