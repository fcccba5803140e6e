// AIP-193 error responses for the REST transport, on the convention of server/serving/errors.h.
//
// Contract:
// - ErrorResponse turns any status into an HTTP response whose body parses back as
//   hitchhike.v1.ErrorBody; an OK status is reported as INTERNAL. Every string taken from the
//   status (message, ErrorInfo reason/domain/metadata) is made valid UTF-8 (invalid bytes become
//   U+FFFD) and cut so that huge input is never echoed back: the message at about 1 KiB, each
//   ErrorInfo string at about 256 bytes (then "..."), so the body is always small printable JSON.
// - BadRequest is the InvalidArgument every 400 of the transcoder is built from.
// - Every function here is pure: no state, safe to call from many threads at once.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_ERROR_RESPONSE_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_ERROR_RESPONSE_H_

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "server/transport/rest/http_message.h"

namespace hh::rest {

// The AIP-193 response for a non-OK status: HTTP code from the code table (or http_status when
// > 0), body {"error":{code,message,status,details:[ErrorInfo, RetryInfo?...]}} from
// hitchhike.v1.ErrorBody. Without an ErrorInfo payload, one with reason = code name is added.
// RESOURCE_EXHAUSTED/UNAVAILABLE with RetryInfo add "Retry-After: <ceil seconds>".
RestResponse ErrorResponse(const absl::Status& status, int http_status = 0);

// InvalidArgument with an ErrorInfo of `reason`; the message is sanitised as described above.
absl::Status BadRequest(absl::string_view reason, absl::string_view message);

// Whether `s` is valid UTF-8 (no overlong forms, surrogates or code points above U+10FFFF).
bool IsValidUtf8(absl::string_view s);

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_ERROR_RESPONSE_H_
