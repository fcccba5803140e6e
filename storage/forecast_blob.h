// Forecast <-> blob (kind kForecast, fields u then v, mask = land), on top of blob.h.
//
// Contract:
// - WriteForecastBlob stores the flow's grid, times, u/v (land nodes hold 0, as in FlowField),
//   the land mask and the metadata (source, product, issue time, input files, flow source id,
//   and the forecast's ingest_meta pairs, only when there are any).
// - ForecastFromBlob copies the mapped arrays back into an owning Forecast whose FlowField has
//   the same land mask, velocities, times and grid, bit for bit. Use the MappedBlob directly
//   (zero copy) when a copy is not needed.
#ifndef HITCHHIKE_STORAGE_FORECAST_BLOB_H_
#define HITCHHIKE_STORAGE_FORECAST_BLOB_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/planning/flow/forecast.h"
#include "storage/blob.h"

namespace hh::storage {

absl::Status WriteForecastBlob(const std::string& path, const Forecast& forecast,
                               const WriteFault& fault = nullptr);
absl::StatusOr<Forecast> ForecastFromBlob(const MappedBlob& blob);

}  // namespace hh::storage

#endif  // HITCHHIKE_STORAGE_FORECAST_BLOB_H_
