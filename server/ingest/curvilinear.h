// Reading files on curvilinear grids: 2-D lon/lat coordinate variables on the same points as
// u/v, regridded bilinearly onto a regular grid (regrid.h) at options.regrid_deg (0: the mean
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

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/ingest/grid_reader.h"
#include "server/ingest/reader.h"
#include "server/planning/flow/forecast.h"

namespace hh::ingest {

absl::StatusOr<Forecast> ReadCurvilinear(int ncid, const std::string& path, int uid, int vid,
                                         const std::vector<int>& dims, double uscale, double vscale,
                                         VectorFrame frame, const std::string& source,
                                         const ReadOptions& options);

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_CURVILINEAR_H_
