#include "server/transport/daemon/log.h"

#include <unistd.h>

#include <mutex>

#include "absl/time/clock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "server/planning/common/time_util.h"

namespace hh::daemon {

void Log(const char* level, const std::string& msg, std::initializer_list<LogField> fields) {
  google::protobuf::Struct s;
  auto& f = *s.mutable_fields();
  f["time"].set_string_value(FormatRfc3339(absl::ToDoubleSeconds(absl::Now() - absl::UnixEpoch())));
  f["level"].set_string_value(level);
  f["msg"].set_string_value(msg);
  for (const auto& [k, v] : fields) {
    if (const auto* str = std::get_if<std::string>(&v)) f[k].set_string_value(*str);
    if (const auto* d = std::get_if<double>(&v)) f[k].set_number_value(*d);
    if (const auto* b = std::get_if<bool>(&v)) f[k].set_bool_value(*b);
  }
  std::string line;
  (void)google::protobuf::util::MessageToJsonString(s, &line);
  line += '\n';
  static std::mutex mu;
  std::lock_guard<std::mutex> l(mu);
  (void)!::write(2, line.data(), line.size());
}

}  // namespace hh::daemon
