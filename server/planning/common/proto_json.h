// The one JSON print set-up for our protos: REST bodies and errors (server/transport/rest), the
// CLI's
// --json answers, the eval journal and results.json (server/sim/eval).
//
// Contract: proto field names as written in the .proto (snake_case, not lowerCamel), and every
// primitive field printed, defaults included, so that a reader sees the same keys in every
// answer. kOneLine prints no whitespace (one record per line); kIndented is protobuf's
// add_whitespace layout. The text is appended to *out, as MessageToJsonString does. A message
// protobuf cannot print gives InternalError with protobuf's message.
//
// Its own target (hh_proto_json), so that hh_core stays free of protobuf.
#ifndef HITCHHIKE_SERVER_PLANNING_COMMON_PROTO_JSON_H_
#define HITCHHIKE_SERVER_PLANNING_COMMON_PROTO_JSON_H_

#include <string>

#include "absl/status/status.h"
#include "google/protobuf/message.h"

namespace hh {

enum class JsonLayout { kOneLine, kIndented };

absl::Status MessageToJson(const google::protobuf::Message& message, std::string* out,
                           JsonLayout layout = JsonLayout::kOneLine);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_COMMON_PROTO_JSON_H_
