// The bathymetry of a data directory (DATA/bathymetry/, written by `hitchhike bathymetry
// import`) applied to a planning flow, shared by `hitchhike plan` and the server.
//
// Contract: min_depth_m >= 0 asks for obstacles shallower than that (FailedPrecondition when no
// bathymetry is imported); a negative min_depth_m means "the imported setting": the depth
// stored at import time (150 m if unreadable) when a bathymetry exists, else nothing is done.
#ifndef HITCHHIKE_SERVER_INGEST_BATHY_DATA_DIR_OBSTACLES_H_
#define HITCHHIKE_SERVER_INGEST_BATHY_DATA_DIR_OBSTACLES_H_

#include <optional>
#include <string>

#include "absl/status/status.h"
#include "server/planning/flow/flow_field.h"

namespace hh {

std::string BathymetryDir(const std::string& data_dir);
// The depth stored at import time (150 m if unreadable) when a bathymetry is imported; nullopt
// when none is.
std::optional<double> ImportedMinDepthM(const std::string& data_dir);
absl::Status ApplyDataDirObstacles(const std::string& data_dir, double min_depth_m,
                                   FlowField* flow);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_INGEST_BATHY_DATA_DIR_OBSTACLES_H_
