#include "server/serving/import_journal.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "hitchhike/v1/forecast.pb.h"
#include "storage/fs_util.h"

namespace hh::serving {

using hitchhike::v1::Operation;

namespace {

constexpr char kPending[] = ".pending";
constexpr char kDone[] = ".done";
constexpr char kUpload[] = ".upload";
constexpr char kExtra[] = ".extra";

absl::StatusOr<std::string> ReadAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return storage::ErrnoError("cannot read " + path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string ToJson(const PendingImport& p) {
  google::protobuf::Struct s;
  auto& f = *s.mutable_fields();
  f["id"].set_string_value(p.id);
  f["filename"].set_string_value(p.filename);
  f["path"].set_string_value(p.path);
  f["staged"].set_bool_value(p.staged);
  f["source"].set_string_value(p.source);
  f["u_var"].set_string_value(p.u_var);
  f["v_var"].set_string_value(p.v_var);
  auto& opts = *f["reader_options"].mutable_struct_value()->mutable_fields();
  for (const auto& [k, v] : p.reader_options) opts[k].set_string_value(v);
  auto& extra = *f["extra"].mutable_list_value();
  for (const auto& [name, path] : p.extra) {
    auto& e = *extra.add_values()->mutable_struct_value()->mutable_fields();
    e["filename"].set_string_value(name);
    e["path"].set_string_value(path);
  }
  f["create_unix_s"].set_number_value(p.create_unix_s);
  f["attempts"].set_number_value(p.attempts);
  std::string out;
  (void)google::protobuf::util::MessageToJsonString(s, &out);
  return out;
}

absl::StatusOr<PendingImport> FromJson(const std::string& json, const std::string& path) {
  google::protobuf::Struct s;
  if (!google::protobuf::util::JsonStringToMessage(json, &s).ok()) {
    return absl::DataLossError("cannot parse " + path);
  }
  const auto& f = s.fields();
  const auto str = [&f](const char* k) {
    auto it = f.find(k);
    return it == f.end() ? std::string() : it->second.string_value();
  };
  const auto num = [&f](const char* k) {
    auto it = f.find(k);
    return it == f.end() ? 0.0 : it->second.number_value();
  };
  PendingImport p;
  p.id = str("id");
  p.filename = str("filename");
  p.path = str("path");
  auto staged = f.find("staged");
  p.staged = staged != f.end() && staged->second.bool_value();
  p.source = str("source");
  p.u_var = str("u_var");
  p.v_var = str("v_var");
  if (auto it = f.find("reader_options"); it != f.end()) {
    for (const auto& [k, v] : it->second.struct_value().fields()) {
      p.reader_options.emplace_back(k, v.string_value());
    }
    std::sort(p.reader_options.begin(), p.reader_options.end());
  }
  if (auto it = f.find("extra"); it != f.end()) {
    for (const auto& v : it->second.list_value().values()) {
      const auto& e = v.struct_value().fields();
      const auto get = [&e](const char* k) {
        auto j = e.find(k);
        return j == e.end() ? std::string() : j->second.string_value();
      };
      p.extra.emplace_back(get("filename"), get("path"));
    }
  }
  p.create_unix_s = num("create_unix_s");
  p.attempts = static_cast<int>(num("attempts"));
  if (!absl::StartsWith(p.id, "operations/import-") || p.path.empty()) {
    return absl::DataLossError("incomplete import record " + path);
  }
  return p;
}

double CreateTime(const Operation& op) {
  hitchhike::v1::ImportForecastMetadata md;
  if (!op.metadata().UnpackTo(&md)) return 0;
  return static_cast<double>(md.create_time().seconds()) + 1e-9 * md.create_time().nanos();
}

}  // namespace

std::string ImportStem(const std::string& id) {
  absl::string_view s = id;
  absl::ConsumePrefix(&s, "operations/");
  return std::string(s);
}

absl::StatusOr<std::unique_ptr<ImportJournal>> ImportJournal::Open(const std::string& data_dir) {
  const std::string dir = data_dir + "/imports";
  if (absl::Status s = storage::MakeDir(dir); !s.ok()) return s;
  return std::unique_ptr<ImportJournal>(new ImportJournal(dir));
}

std::string ImportJournal::PathOf(const std::string& id, const char* ext) const {
  return absl::StrCat(dir_, "/", ImportStem(id), ext);
}

std::string ImportJournal::UploadPath(const std::string& id, const std::string& filename) const {
  // The stem (about 30 bytes) and at most 200 bytes of the name stay within NAME_MAX (255).
  return absl::StrCat(PathOf(id, kUpload), ".", filename.substr(0, 200));
}

std::string ImportJournal::ExtraUploadPath(const std::string& id,
                                           const std::string& filename) const {
  return absl::StrCat(PathOf(id, kExtra), ".", filename.substr(0, 200));
}

absl::Status ImportJournal::WriteDurably(const std::string& path, const std::string& bytes) const {
  if (absl::Status s = storage::WriteFileAtomically(path, bytes); !s.ok()) return s;
  return storage::FsyncPath(dir_, /*directory=*/true);
}

absl::Status ImportJournal::StageUpload(const std::string& path, const std::string& content) {
  return WriteDurably(path, content);
}

bool ImportJournal::Used(const std::string& id) const {
  struct stat st;
  return ::stat(PathOf(id, kPending).c_str(), &st) == 0 ||
         ::stat(PathOf(id, kDone).c_str(), &st) == 0;
}

absl::Status ImportJournal::PutPending(const PendingImport& p) {
  return WriteDurably(PathOf(p.id, kPending), ToJson(p));
}

absl::Status ImportJournal::Finish(const std::string& id, const Operation& op) {
  if (absl::Status s = WriteDurably(PathOf(id, kDone), op.SerializeAsString()); !s.ok()) return s;
  const std::string pending = PathOf(id, kPending);
  if (::unlink(pending.c_str()) != 0 && errno != ENOENT) {
    return storage::ErrnoError("cannot remove " + pending);
  }
  return storage::FsyncPath(dir_, /*directory=*/true);
}

absl::StatusOr<Recovery> ImportJournal::Recover() const {
  auto names = storage::ListDirectory(dir_);
  if (!names.ok()) return names.status();
  std::set<std::string> pending, done;
  std::map<std::string, std::string> uploads;              // stem -> file name in dir_
  std::map<std::string, std::vector<std::string>> extras;  // stem -> extra upload names
  for (const std::string& n : *names) {
    const std::string path = absl::StrCat(dir_, "/", n);
    // Stems hold no '.': "<stem>.pending", "<stem>.done", "<stem>.upload.<filename>".
    const size_t dot = n.find('.');
    const std::string stem = n.substr(0, dot);
    const absl::string_view kind = dot == std::string::npos ? "" : absl::string_view(n).substr(dot);
    if (absl::EndsWith(n, ".tmp")) {
      ::unlink(path.c_str());  // a write that never completed (never acknowledged)
    } else if (kind == kPending) {
      pending.insert(stem);
    } else if (kind == kDone) {
      done.insert(stem);
    } else if (absl::StartsWith(kind, absl::StrCat(kUpload, "."))) {
      uploads[stem] = n;
    } else if (absl::StartsWith(kind, absl::StrCat(kExtra, "."))) {
      extras[stem].push_back(n);
    }
  }
  Recovery r;
  for (const std::string& stem : pending) {
    const std::string path = absl::StrCat(dir_, "/", stem, kPending);
    auto json = ReadAll(path);
    if (!json.ok()) return json.status();
    auto p = FromJson(*json, path);
    if (!p.ok()) return p.status();
    if (done.count(stem)) {
      auto bytes = ReadAll(absl::StrCat(dir_, "/", stem, kDone));
      if (!bytes.ok()) return bytes.status();
      Operation op;
      if (!op.ParseFromString(*bytes)) return absl::DataLossError("cannot parse " + stem + kDone);
      r.finished_unclean.emplace_back(*std::move(p), std::move(op));
    } else {
      r.pending.push_back(*std::move(p));
    }
  }
  std::set<std::string> stems;  // with an upload or extra uploads and no pending record
  for (const auto& [stem, name] : uploads) stems.insert(stem);
  for (const auto& [stem, names_of] : extras) stems.insert(stem);
  for (const std::string& stem : stems) {
    if (pending.count(stem)) continue;
    const auto up = uploads.find(stem);
    const std::string path = up == uploads.end() ? "" : absl::StrCat(dir_, "/", up->second);
    std::vector<std::string> extra_paths;
    if (auto ex = extras.find(stem); ex != extras.end()) {
      for (const std::string& n : ex->second) extra_paths.push_back(absl::StrCat(dir_, "/", n));
    }
    if (done.count(stem)) {
      // Finished and the pending record removed: only the disposal of the uploads was left.
      auto bytes = ReadAll(absl::StrCat(dir_, "/", stem, kDone));
      Operation op;
      if (bytes.ok() && op.ParseFromString(*bytes)) {
        PendingImport p;
        p.id = "operations/" + stem;
        p.path = path;
        p.staged = !path.empty();
        for (const std::string& e : extra_paths) p.extra.emplace_back("", e);
        hitchhike::v1::ImportForecastMetadata md;
        if (op.metadata().UnpackTo(&md)) p.filename = md.filename();
        r.finished_unclean.emplace_back(std::move(p), std::move(op));
        continue;
      }
    }
    if (!path.empty()) r.orphan_uploads.push_back(path);
    for (const std::string& e : extra_paths) r.orphan_uploads.push_back(e);
  }
  return r;
}

absl::StatusOr<std::vector<Operation>> ImportJournal::LoadFinished() const {
  auto names = storage::ListDirectory(dir_);
  if (!names.ok()) return names.status();
  std::vector<Operation> out;
  for (const std::string& n : *names) {
    if (!absl::EndsWith(n, kDone)) continue;
    auto bytes = ReadAll(absl::StrCat(dir_, "/", n));
    if (!bytes.ok()) return bytes.status();
    Operation op;
    if (!op.ParseFromString(*bytes)) continue;  // unreadable: skipped, the others still load
    out.push_back(std::move(op));
  }
  std::sort(out.begin(), out.end(), [](const Operation& a, const Operation& b) {
    const double ta = CreateTime(a), tb = CreateTime(b);
    return ta != tb ? ta < tb : a.name() < b.name();
  });
  return out;
}

void ImportJournal::Prune(int keep) {
  auto ops = LoadFinished();
  if (!ops.ok()) return;
  const size_t k = static_cast<size_t>(std::max(0, keep));
  for (size_t i = 0; i + k < ops->size(); ++i) {
    const std::string path = PathOf((*ops)[i].name(), kDone);
    ::unlink(path.c_str());
  }
}

}  // namespace hh::serving
