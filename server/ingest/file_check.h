// Pre-open and post-open sanity checks on forecast files, so that damaged inputs get a precise
// reason (errors.h) instead of a crash or silently zero-filled data.
//
// Contract:
// - OpenChecked: NOT_FOUND (missing path), EMPTY_FILE (0 bytes), TRUNCATED (an HDF5 file shorter
//   than the end-of-file address in its superblock; a classic "CDF" file that the library cannot
//   open or that is shorter than its variables' data), NOT_NETCDF (not a regular file, or any
//   other file the NetCDF library cannot open: text, HDF5 without NetCDF structure, ...).
//   On success returns an open ncid (the caller closes it).
// - Limitation: a classic file cut by less than its header size may pass (the library then
//   returns zeros for the missing tail); the 50 % cuts of the real samples are caught.
#ifndef HITCHHIKE_SERVER_INGEST_FILE_CHECK_H_
#define HITCHHIKE_SERVER_INGEST_FILE_CHECK_H_

#include <string>

#include "absl/status/statusor.h"

namespace hh::ingest {

absl::StatusOr<int> OpenChecked(const std::string& path);

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_FILE_CHECK_H_
