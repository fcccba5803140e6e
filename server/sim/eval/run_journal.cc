#include "server/sim/eval/run_journal.h"

#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>

#include <memory>

#include "server/planning/common/proto_json.h"

namespace hh::eval {

namespace fs = std::filesystem;

std::string ToJsonLine(const google::protobuf::Message& m) {
  std::string out;
  (void)MessageToJson(m, &out);
  return out;
}

bool FromJsonLine(const std::string& json, google::protobuf::Message* m) {
  google::protobuf::util::JsonParseOptions o;
  o.ignore_unknown_fields = false;
  return google::protobuf::util::JsonStringToMessage(json, m, o).ok();
}

absl::Status CheckOrWriteOptions(const std::string& dir, const google::protobuf::Message& options,
                                 bool* created) {
  *created = false;
  const std::string path = dir + "/options.json";
  if (fs::exists(path)) {
    std::ifstream f(path);
    std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::unique_ptr<google::protobuf::Message> stored(options.New());
    if (!FromJsonLine(text, stored.get())) {
      return absl::FailedPreconditionError(
          absl::StrCat(path, " is not a run's options file; use a new --out directory"));
    }
    if (!google::protobuf::util::MessageDifferencer::Equals(*stored, options)) {
      return absl::FailedPreconditionError(
          absl::StrCat(dir, " holds a run with different options (", path,
                       "); resume it with the same options or use a new --out directory"));
    }
    return absl::OkStatus();
  }
  absl::Status s = storage::WriteFileAtomically(path, ToJsonLine(options) + "\n");
  *created = s.ok();
  return s;
}

StartCleanup::~StartCleanup() {
  if (!armed_) return;
  std::error_code ec;
  const std::string journal = dir_ + "/journal.jsonl";
  if (fs::exists(journal, ec) && fs::file_size(journal, ec) > 0) return;
  fs::remove(journal, ec);
  if (created_options_) fs::remove(dir_ + "/options.json", ec);
  if (created_dir_ && fs::is_empty(dir_, ec)) fs::remove(dir_, ec);
}

}  // namespace hh::eval
