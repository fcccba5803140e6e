// Output shared by the client subcommands that talk to a server (client_commands.cc,
// whatif_commands.cc): a failed call as "error: CODE: message" with exit 1 for codes that mean
// the server or the link failed (UNAVAILABLE, INTERNAL, UNKNOWN, DATA_LOSS, DEADLINE_EXCEEDED)
// and 2 for what the user can fix; answers as one line of REST JSON (proto field names).
#ifndef HITCHHIKE_SERVER_TOOLS_REMOTE_RPC_OUTPUT_H_
#define HITCHHIKE_SERVER_TOOLS_REMOTE_RPC_OUTPUT_H_

#include <google/protobuf/message.h>

#include <cstdio>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "server/planning/common/proto_json.h"
#include "server/tools/common/cli_errors.h"

namespace hh::cli {

inline bool IsInternal(absl::StatusCode code) {
  return code == absl::StatusCode::kUnavailable || code == absl::StatusCode::kInternal ||
         code == absl::StatusCode::kUnknown || code == absl::StatusCode::kDataLoss ||
         code == absl::StatusCode::kDeadlineExceeded;
}

inline int FailRpc(const absl::Status& s) {
  Fail(absl::Status(s.code(), absl::StrCat(absl::StatusCodeToString(s.code()), ": ", s.message())));
  return IsInternal(s.code()) ? 1 : 2;
}

inline int PrintJson(const google::protobuf::Message& m) {
  std::string json;
  if (!MessageToJson(m, &json).ok()) {
    return Fail(
        absl::InternalError(absl::StrCat("cannot print the ", m.GetTypeName(), " as JSON")));
  }
  std::printf("%s\n", json.c_str());
  return 0;
}

}  // namespace hh::cli

#endif  // HITCHHIKE_SERVER_TOOLS_REMOTE_RPC_OUTPUT_H_
