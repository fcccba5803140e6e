// Gzip for REST answers: whether a request accepts it, and the compression itself (zlib).
//
// Contract:
// - AcceptsGzip is true when the request's Accept-Encoding lists gzip (any case) or "*" without
//   q=0 (RFC 9110 §12.5.3); absent or other codings: false.
// - Gzip returns an RFC 1952 stream (no name, mtime 0: the output depends only on the input and
//   the level) that inflates back to the input; INTERNAL if zlib fails.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_GZIP_BODY_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_GZIP_BODY_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "server/transport/rest/http_message.h"

namespace hh::rest {

bool AcceptsGzip(const RestRequest& request);

absl::StatusOr<std::string> Gzip(absl::string_view data, int level);

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_GZIP_BODY_H_
