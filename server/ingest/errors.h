// Stable reason codes for forecast-ingest failures.
//
// Contract: every error returned by the readers in server/ingest carries exactly one
// IngestReason as an absl::Status payload under kIngestReasonTypeUrl (the payload is the reason's
// name, e.g. "TRUNCATED"). The message is left as given (nothing is prefixed). The status code is
// NotFound for kNotFound, DeadlineExceeded for kDeadlineExceeded and InvalidArgument for every
// other reason. IngestReasonName returns the
// name of the attached reason, or "" for a status without one (including OK).
#ifndef HITCHHIKE_SERVER_INGEST_ERRORS_H_
#define HITCHHIKE_SERVER_INGEST_ERRORS_H_

#include <string>
#include <string_view>

#include "absl/status/status.h"

namespace hh {

inline constexpr char kIngestReasonTypeUrl[] = "type.hitchhike/ingest.reason";

enum class IngestReason {
  kNotNetcdf,
  kTruncated,
  kEmptyFile,
  kNotFound,
  kMissingVariable,
  kUnknownUnits,
  kBadTime,
  kNonMonotonicTime,
  kDuplicateTime,
  kAllLand,
  kSpeedOutOfRange,
  kGridMismatch,
  kStaggeredGrid,
  kUnsupported,
  kTooLarge,          // declared sizes over the decode budget (limits.h), refused before reading
  kDeadlineExceeded,  // the ingest ran past ReadOptions::deadline
};

// "NOT_NETCDF", "TRUNCATED", ... (upper snake case of the enumerator).
const char* IngestReasonString(IngestReason reason);

absl::Status IngestError(IngestReason reason, std::string message);

std::string IngestReasonName(const absl::Status& status);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_INGEST_ERRORS_H_
