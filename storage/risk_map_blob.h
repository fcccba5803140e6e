// RiskMap (planning/risk/risk_map.h) <-> blob (kind kRiskMap), and its durable publish.
//
// Contract:
// - Layout: times = the map's start times; fields = one per horizon (the probabilities of every
//   start, (start, lat, lon)), then the p10, p50 and p90 times to strand, the forecast drift's
//   time to strand and the left-domain fraction (each (start, lat, lon)); mask = the obstacle
//   cells; meta = horizons_s (comma-separated), members, error_rmse_mps, error_model,
//   forecast_id, forecast_end_unix_s, dt_s, plus `extra`.
// - LoadRiskMapBlob verifies the checksums and gives back an equal RiskMap (copied out of the
//   mapping: maps are small), bit for bit; a blob of another kind or a field count that does not
//   match its horizons is FailedPrecondition.
// - PublishRiskMapBlob writes atomically and durably (fs_util.h PublishFileDurably).
#ifndef HITCHHIKE_STORAGE_RISK_MAP_BLOB_H_
#define HITCHHIKE_STORAGE_RISK_MAP_BLOB_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/planning/risk/risk_map.h"
#include "storage/blob.h"

namespace hh::storage {

absl::Status WriteRiskMapBlob(const std::string& path, const RiskMap& map,
                              const BlobMeta& extra = {});
absl::StatusOr<std::string> PublishRiskMapBlob(const std::string& dir, const std::string& file,
                                               const RiskMap& map, const BlobMeta& extra = {});
absl::StatusOr<RiskMap> LoadRiskMapBlob(const std::string& path);

}  // namespace hh::storage

#endif  // HITCHHIKE_STORAGE_RISK_MAP_BLOB_H_
