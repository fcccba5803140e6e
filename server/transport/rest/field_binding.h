// Filling a REST request message (generated or DynamicMessage) from the JSON body, the path
// variables and the query parameters, all through reflection.
//
// Contract:
// - Body: strict protobuf JSON (unknown fields, wrong types and malformed JSON are errors).
// - Path variables: the value is a scalar or enum field in the text forms of the query rules.
// - Query rules: a parameter names a field path by proto or JSON names joined with '.'; values
//   are scalars (bools "true"/"false", enums by name or number, bytes as base64), Timestamp
//   (RFC 3339), Duration ("3.5s"), FieldMask (comma-separated) and wrapper types. Repeated fields
//   take one value per repetition; a singular field given twice, two members of one oneof, a
//   field bound by the path or the body, a map field and an unknown name are all errors. With
//   body "*" no query parameters are accepted. Ignored names are skipped.
// - Every error is a BadRequest (error_response.h) with reason INVALID_BODY,
//   INVALID_PATH_PARAMETER or INVALID_QUERY_PARAMETER; the message may already be partly filled.
// - No state: safe to call from many threads at once on different messages.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_FIELD_BINDING_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_FIELD_BINDING_H_

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"

namespace hh::rest {

// Merges the JSON object `json` into *m (strict, see above; the text must also pass
// CheckStrictJson of json_strict.h: no trailing comma, no duplicate key). INVALID_BODY on failure.
absl::Status ParseJsonInto(absl::string_view json, google::protobuf::Message* m);

// Sets the scalar or enum field at the end of `chain` from a decoded path variable. chain[0] is
// a field of *request and every field before the last a singular message field of the one
// before (Router::AddMethod checks this). INVALID_PATH_PARAMETER on a bad value or when another
// member of the field's oneof is set.
absl::Status SetPathVariable(google::protobuf::Message* request,
                             const std::vector<const google::protobuf::FieldDescriptor*>& chain,
                             absl::string_view value);

// What a binding already fills, which the query parameters may not touch. The spans must
// outlive the SetQueryParameters call.
struct QueryBinding {
  std::span<const std::string> ignored;  // Names skipped altogether.
  bool body_is_message = false;          // Body "*": no parameter is accepted.
  const google::protobuf::FieldDescriptor* body_field = nullptr;  // Top-level; null for none.
  std::span<const std::string> path_fields;  // Dotted proto names bound by the path.
};

// Sets the fields named by `query` (decoded name/value pairs, in order) by the query rules
// above. Stops at the first error (INVALID_QUERY_PARAMETER).
absl::Status SetQueryParameters(google::protobuf::Message* request,
                                const std::vector<std::pair<std::string, std::string>>& query,
                                const QueryBinding& binding);

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_FIELD_BINDING_H_
