// Reading files on curvilinear grids: 2-D lon/lat coordinate variables on the same points as
// u/v, regridded bilinearly onto a regular grid (regrid.h) at options.regrid_deg (0: the mean
// native spacing).
//
// Contract: `dims` are u's dimensions (v has the same ones; staggering is rejected earlier).
// Besides the two dimensions of the 2-D coordinates, u may have a time dimension and one other
// (e.g. depth; its surface level is read). Failures are IngestError statuses; the result is a
// single-file Forecast as from ReadGridded.
#ifndef HITCHHIKE_SERVER_INGEST_CURVILINEAR_H_
#define HITCHHIKE_SERVER_INGEST_CURVILINEAR_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/ingest/reader.h"
#include "server/planning/flow/forecast.h"

namespace hh::ingest {

absl::StatusOr<Forecast> ReadCurvilinear(int ncid, const std::string& path, int uid, int vid,
                                         const std::vector<int>& dims, double uscale, double vscale,
                                         const std::string& source, const ReadOptions& options);

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_CURVILINEAR_H_
