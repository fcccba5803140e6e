// Error-details convention shared by the REST and gRPC front ends.
//
// Contract: an absl::Status may carry google.rpc detail messages as payloads, keyed by their
// type URL ("type.googleapis.com/google.rpc.ErrorInfo", "...google.rpc.RetryInfo"), each holding
// the serialized proto. WithErrorInfo/WithRetryAfter attach them (replacing an existing one of the
// same type); GetErrorInfo/GetRetryAfterSeconds read them back (nullopt when absent or
// unparsable). ToRpcStatus turns a status into google.rpc.Status with every payload as an Any
// (ErrorInfo first), ready for grpc::Status binary error details. HttpStatusFromCode follows the
// table in google/rpc/code.proto. Echoed input is bounded: EchoValue cuts a value at
// kMaxEchoBytes (at a UTF-8 boundary, with "..." and the full size), and BoundForClients cuts a
// status's message at kMaxErrorMessageBytes and each ErrorInfo metadata value at kMaxEchoBytes,
// so no error (gRPC trailers included) grows with the request. All functions are pure and
// thread-safe; none throws.
#ifndef HITCHHIKE_SERVER_SERVING_ERRORS_H_
#define HITCHHIKE_SERVER_SERVING_ERRORS_H_

#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace hh {

// Every ErrorInfo we emit uses this domain.
inline constexpr char kErrorDomain[] = "hitchhike.dev";
inline constexpr char kErrorInfoTypeUrl[] = "type.googleapis.com/google.rpc.ErrorInfo";
inline constexpr char kRetryInfoTypeUrl[] = "type.googleapis.com/google.rpc.RetryInfo";

inline constexpr size_t kMaxEchoBytes = 256;
inline constexpr size_t kMaxErrorMessageBytes = 1024;

// `value` itself when it has at most `max_bytes` bytes, else its first <= max_bytes bytes (not
// splitting a UTF-8 sequence) followed by "... (N bytes)".
std::string EchoValue(std::string_view value, size_t max_bytes = kMaxEchoBytes);

// `s` with its message and ErrorInfo metadata values bounded as above (payloads kept; OK as is).
absl::Status BoundForClients(absl::Status s);

// Attaches google.rpc.ErrorInfo{reason, domain "hitchhike.dev", metadata}. An OK status is
// returned unchanged (absl drops payloads on OK statuses).
absl::Status WithErrorInfo(absl::Status s, std::string reason,
                           std::map<std::string, std::string> metadata = {});

// Attaches google.rpc.RetryInfo{retry_delay = seconds} (negative or NaN seconds become 0).
absl::Status WithRetryAfter(absl::Status s, double seconds);

std::optional<google::rpc::ErrorInfo> GetErrorInfo(const absl::Status& s);
std::optional<double> GetRetryAfterSeconds(const absl::Status& s);

// The HTTP status for a canonical code (OK 200, NOT_FOUND 404, ...); unknown codes give 500.
int HttpStatusFromCode(absl::StatusCode code);

// The canonical name, e.g. "NOT_FOUND"; unknown codes give "UNKNOWN".
std::string CodeName(absl::StatusCode code);

// code, message and every payload as an Any (ErrorInfo first, the rest by type URL).
google::rpc::Status ToRpcStatus(const absl::Status& s);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_SERVING_ERRORS_H_
