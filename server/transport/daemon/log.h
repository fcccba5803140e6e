// Structured logging for hitchhiked: one JSON object per line on stderr,
// {"time": RFC 3339 UTC, "level", "msg", ...fields}. Lines are written whole (one write under a
// mutex), so concurrent threads never interleave. JSON comes from google.protobuf.Struct.
#ifndef HITCHHIKE_SERVER_TRANSPORT_DAEMON_LOG_H_
#define HITCHHIKE_SERVER_TRANSPORT_DAEMON_LOG_H_

#include <initializer_list>
#include <string>
#include <utility>
#include <variant>

namespace hh::daemon {

using LogValue = std::variant<std::string, double, bool>;
using LogField = std::pair<std::string, LogValue>;

void Log(const char* level, const std::string& msg, std::initializer_list<LogField> fields = {});

}  // namespace hh::daemon

#endif  // HITCHHIKE_SERVER_TRANSPORT_DAEMON_LOG_H_
