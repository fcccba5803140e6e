#include "server/planning/common/proto_json.h"

#include <google/protobuf/util/json_util.h>

namespace hh {

absl::Status MessageToJson(const google::protobuf::Message& message, std::string* out,
                           JsonLayout layout) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  options.add_whitespace = layout == JsonLayout::kIndented;
  const auto printed = google::protobuf::util::MessageToJsonString(message, out, options);
  if (printed.ok()) return absl::OkStatus();
  return absl::InternalError(std::string(printed.message().data(), printed.message().size()));
}

}  // namespace hh
