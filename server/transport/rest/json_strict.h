// CheckStrictJson: the RFC 8259 grammar check run on every REST request body before the protobuf
// JSON parser, which is lenient (it takes a trailing comma, and the last of duplicate keys).
//
// Contract:
// - OK when `json` is exactly one JSON value (surrounded by optional whitespace) with no trailing
//   comma, no duplicate key within one object (keys compared after unescaping), strings that
//   are valid escapes (no raw control characters) and nesting at most max_depth deep.
// - Otherwise InvalidArgument with an ErrorInfo reason INVALID_BODY and a message naming the
//   byte offset; an echoed key is cut to 64 bytes.
// - Pure; linear time in json.size() plus the keys of each object.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_JSON_STRICT_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_JSON_STRICT_H_

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace hh::rest {

absl::Status CheckStrictJson(absl::string_view json, int max_depth = 100);

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_JSON_STRICT_H_
