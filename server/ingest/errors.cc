#include "server/ingest/errors.h"

#include <optional>
#include <utility>

#include "absl/strings/cord.h"

namespace hh {

const char* IngestReasonString(IngestReason reason) {
  switch (reason) {
    case IngestReason::kNotNetcdf:
      return "NOT_NETCDF";
    case IngestReason::kTruncated:
      return "TRUNCATED";
    case IngestReason::kEmptyFile:
      return "EMPTY_FILE";
    case IngestReason::kNotFound:
      return "NOT_FOUND";
    case IngestReason::kMissingVariable:
      return "MISSING_VARIABLE";
    case IngestReason::kUnknownUnits:
      return "UNKNOWN_UNITS";
    case IngestReason::kBadTime:
      return "BAD_TIME";
    case IngestReason::kNonMonotonicTime:
      return "NON_MONOTONIC_TIME";
    case IngestReason::kDuplicateTime:
      return "DUPLICATE_TIME";
    case IngestReason::kAllLand:
      return "ALL_LAND";
    case IngestReason::kSpeedOutOfRange:
      return "SPEED_OUT_OF_RANGE";
    case IngestReason::kGridMismatch:
      return "GRID_MISMATCH";
    case IngestReason::kStaggeredGrid:
      return "STAGGERED_GRID";
    case IngestReason::kUnsupported:
      return "UNSUPPORTED";
    case IngestReason::kTooLarge:
      return "TOO_LARGE";
    case IngestReason::kDeadlineExceeded:
      return "DEADLINE_EXCEEDED";
  }
  return "UNSUPPORTED";
}

absl::Status IngestError(IngestReason reason, std::string message) {
  absl::Status s = reason == IngestReason::kNotFound ? absl::NotFoundError(std::move(message))
                   : reason == IngestReason::kDeadlineExceeded
                       ? absl::DeadlineExceededError(std::move(message))
                       : absl::InvalidArgumentError(std::move(message));
  s.SetPayload(kIngestReasonTypeUrl, absl::Cord(IngestReasonString(reason)));
  return s;
}

std::string IngestReasonName(const absl::Status& status) {
  const auto p = status.GetPayload(kIngestReasonTypeUrl);
  return p ? std::string(*p) : std::string();
}

}  // namespace hh
