// How every `hitchhike` subcommand reports a failure: one "error: [CODE: ]message" line on
// stderr (CODE is the stable ingest reason when the status carries one) and the exit code:
// 1 for internal failures and corrupted stored data, 2 for everything a user can fix.
#ifndef HITCHHIKE_SERVER_TOOLS_COMMON_CLI_ERRORS_H_
#define HITCHHIKE_SERVER_TOOLS_COMMON_CLI_ERRORS_H_

#include <cstdio>
#include <string>

#include "absl/status/status.h"
#include "server/ingest/errors.h"

namespace hh::cli {

inline int Fail(const absl::Status& s) {
  const std::string reason = IngestReasonName(s);
  std::fprintf(stderr, "error: %s%s\n", reason.empty() ? "" : (reason + ": ").c_str(),
               std::string(s.message()).c_str());
  const bool internal =
      s.code() == absl::StatusCode::kInternal || s.code() == absl::StatusCode::kDataLoss;
  return internal ? 1 : 2;
}

inline int FailMsg(const std::string& message) { return Fail(absl::InvalidArgumentError(message)); }

}  // namespace hh::cli

#endif  // HITCHHIKE_SERVER_TOOLS_COMMON_CLI_ERRORS_H_
