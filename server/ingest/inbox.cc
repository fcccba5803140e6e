#include "server/ingest/inbox.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <memory>
#include <set>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "server/ingest/errors.h"
#include "server/ingest/reader_options.h"
#include "storage/fs_util.h"
#include "storage/hash.h"

namespace hh::ingest {

using storage::AbsolutePath;
using storage::Catalog;
using storage::ErrnoError;
using storage::FsyncPath;
using storage::HashFiles;
using storage::IngestResult;
using storage::ListDirectory;
using storage::MakeDir;
using storage::WriteFileAtomically;

ForecastReader MakeForecastReader(ReadOptions options) {
  return [options](const std::vector<std::string>& paths)
             -> absl::StatusOr<std::pair<Forecast, std::string>> {
    auto fc = ReadForecast(paths, options);
    if (!fc.ok()) return fc.status();
    std::vector<std::string> hashed = paths;  // the V, mesh and mask files shape it too
    for (const std::string* extra : {&options.v_file, &options.mesh_file, &options.mask_file}) {
      if (!extra->empty()) hashed.push_back(*extra);
    }
    auto hash = HashFiles(hashed);
    if (!hash.ok()) return hash.status();
    // Other options read the same files into another forecast: they are part of its content.
    // Default options keep the files' hash (the ids of earlier ingests stay valid).
    const std::string fingerprint = ReadOptionsFingerprint(options);
    if (!fingerprint.empty()) {
      const std::string text = absl::StrCat(*hash, "\n", fingerprint);
      *hash = storage::HashToHex(storage::Xxh64(text.data(), text.size()));
    }
    return std::make_pair(*std::move(fc), *std::move(hash));
  };
}
namespace {

namespace fs = std::filesystem;

// Best effort: a failed directory fsync does not undo a completed rename.
void FsyncDir(const std::string& dir) { (void)FsyncPath(dir, true); }

bool InProgressName(const std::string& name) {
  return name.empty() || name[0] == '.' || absl::EndsWith(name, ".part");
}

double MtimeS(const struct stat& st) {
  return static_cast<double>(st.st_mtim.tv_sec) + 1e-9 * static_cast<double>(st.st_mtim.tv_nsec);
}

double NowS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// A free name "<dir>/<name>", "<dir>/<name>.1", ... (also free of "<candidate>.reason").
std::string FreeName(const std::string& dir, const std::string& name) {
  for (int k = 0;; ++k) {
    const std::string p =
        k == 0 ? absl::StrCat(dir, "/", name) : absl::StrCat(dir, "/", name, ".", k);
    struct stat st;
    if (::lstat(p.c_str(), &st) != 0 && ::lstat((p + ".reason").c_str(), &st) != 0) return p;
  }
}

absl::Status MoveTo(const std::string& from, const std::string& to) {
  if (::rename(from.c_str(), to.c_str()) != 0) {
    return ErrnoError(absl::StrCat("cannot move ", from, " to ", to));
  }
  FsyncDir(fs::path(to).parent_path());
  FsyncDir(fs::path(from).parent_path());
  return absl::OkStatus();
}

// The stable reason code the readers attach (errors.h), else the status code's name.
std::string ReasonCode(const absl::Status& why) {
  const std::string reason = IngestReasonName(why);
  return reason.empty() ? absl::StatusCodeToString(why.code()) : reason;
}

absl::Status WriteReason(const std::string& path, const absl::Status& why) {
  return WriteFileAtomically(path, absl::StrCat(ReasonCode(why), ": ", why.message(), "\n"));
}

// Collects the files of one inbox entry; sets *in_progress when it must be deferred.
absl::StatusOr<std::vector<std::string>> EntryFiles(const std::string& path, double min_age_s,
                                                    bool* in_progress) {
  *in_progress = false;
  struct stat st;
  if (::lstat(path.c_str(), &st) != 0) return ErrnoError(absl::StrCat("cannot stat ", path));
  const double now = NowS();
  if (S_ISLNK(st.st_mode)) {
    return absl::InvalidArgumentError("symbolic links are not accepted in the inbox");
  }
  if (S_ISREG(st.st_mode)) {
    *in_progress = now - MtimeS(st) < min_age_s;
    return std::vector<std::string>{path};
  }
  if (!S_ISDIR(st.st_mode)) return absl::InvalidArgumentError("not a regular file or directory");
  double newest = MtimeS(st);
  absl::StatusOr<std::vector<std::string>> names = ListDirectory(path);
  if (!names.ok()) return names.status();
  std::vector<std::string> files;
  for (const std::string& name : *names) {
    const std::string file = absl::StrCat(path, "/", name);
    struct stat fst;
    if (::lstat(file.c_str(), &fst) != 0) return ErrnoError(absl::StrCat("cannot stat ", file));
    newest = std::max(newest, MtimeS(fst));
    if (InProgressName(name)) {
      *in_progress = true;
      continue;
    }
    if (!S_ISREG(fst.st_mode)) {
      return absl::InvalidArgumentError(
          absl::StrCat("cycle directory holds ", name, ", which is not a regular file"));
    }
    files.push_back(file);
  }
  if (now - newest < min_age_s) *in_progress = true;
  if (!*in_progress && files.empty()) return absl::InvalidArgumentError("empty cycle directory");
  std::sort(files.begin(), files.end());
  return files;
}

constexpr char kOptionsSuffix[] = ".options.json";

absl::StatusOr<std::string> ReadSmallFile(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return ErrnoError(absl::StrCat("cannot stat ", path));
  if (st.st_size > (1 << 16)) {
    return absl::InvalidArgumentError(absl::StrCat(path, " is over 64 KiB"));
  }
  FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return ErrnoError(absl::StrCat("cannot read ", path));
  std::string out(static_cast<size_t>(st.st_size), '\0');
  const size_t got = std::fread(out.data(), 1, out.size(), f);
  std::fclose(f);
  out.resize(got);
  return out;
}

// The options of entry `name` (path `entry`, a directory when `is_dir`) from its options file
// (`options_path`, existing): file options resolve to regular files inside the directory, which
// go into *extra. Errors name the options file.
absl::Status LoadEntryOptions(const std::string& options_path, const std::string& name,
                              const std::string& entry, bool is_dir, ReadOptions* out,
                              std::vector<std::string>* extra) {
  const std::string shown = OptionsFileName(name);
  absl::StatusOr<std::string> text = ReadSmallFile(options_path);
  if (!text.ok()) return text.status();
  absl::StatusOr<ReaderOptionValues> values = ParseOptionsJson(*text);
  if (!values.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(shown, ": ", values.status().message()));
  }
  ReaderOptionContext ctx;
  ctx.prefix = absl::StrCat(shown, ": ");
  ctx.resolve = [&](const std::string& file) -> absl::StatusOr<std::string> {
    if (!is_dir) {
      return absl::InvalidArgumentError(absl::StrCat(
          "names the file '", file, "', but ", name,
          " is a single file: put the cycle's files in a directory DATA/inbox/CYCLE/ and its "
          "options in DATA/inbox/CYCLE.options.json"));
    }
    if (file.empty() || file.find('/') != std::string::npos || file == "." || file == ".." ||
        InProgressName(file)) {
      return absl::InvalidArgumentError(
          absl::StrCat("'", file, "' must be the plain name of a file in ", name, "/"));
    }
    const std::string path = absl::StrCat(entry, "/", file);
    struct stat st;
    if (::lstat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
      return absl::NotFoundError(absl::StrCat("no regular file '", file, "' in ", name, "/"));
    }
    return path;
  };
  ctx.exists = [&](const std::string& file) { return is_dir && ctx.resolve(file).ok(); };
  if (absl::Status s = ApplyReaderOptions(*values, ctx, out); !s.ok()) return s;
  for (const std::string* f : {&out->v_file, &out->mesh_file, &out->mask_file}) {
    if (!f->empty()) extra->push_back(*f);
  }
  return absl::OkStatus();
}

bool IsCatalogFailure(const absl::Status& s) {
  return s.code() == absl::StatusCode::kResourceExhausted ||
         s.code() == absl::StatusCode::kInternal || s.code() == absl::StatusCode::kUnavailable;
}

}  // namespace

std::string OptionsFileName(const std::string& name) { return name + kOptionsSuffix; }

absl::StatusOr<std::string> MoveToFailed(const std::string& data_dir, const std::string& from,
                                         const std::string& name, const absl::Status& why) {
  const std::string failed = data_dir + "/failed";
  if (absl::Status s = MakeDir(failed); !s.ok()) return s;
  const std::string to = FreeName(failed, name);
  if (absl::Status s = WriteReason(to + ".reason", why); !s.ok()) return s;
  if (absl::Status s = MoveTo(from, to); !s.ok()) return s;
  return to;
}

std::string Quoted(const std::string& s, size_t max_bytes) {
  std::string out = "\"";
  for (size_t i = 0; i < s.size() && i < max_bytes; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    out += c < 0x20 || c == 0x7f ? '?' : s[i];
  }
  if (s.size() > max_bytes) out += "...";
  return out + "\"";
}

absl::Status CheckUploadFileName(const std::string& name) {
  const auto bad = [&name](const char* why) {
    return absl::InvalidArgumentError(absl::StrCat(
        "filename ", Quoted(name), " (", name.size(), " bytes) ", why, ": a file name is 1 to ",
        kMaxFileNameBytes, " bytes of A-Z a-z 0-9 . _ - + and does not start with '.'"));
  };
  if (name.empty()) return bad("is empty");
  if (name.size() > kMaxFileNameBytes) return bad("is too long");
  if (name[0] == '.') return bad("starts with '.'");
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-' || c == '+';
    if (!ok) return bad("has a character that is not allowed");
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> ResolveInboxPath(const std::string& data_dir, const std::string& name) {
  if (name.empty()) return absl::InvalidArgumentError("empty inbox file name");
  if (name.find('\0') != std::string::npos) {
    return absl::InvalidArgumentError("inbox file name contains a NUL byte");
  }
  for (char c : name) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      return absl::InvalidArgumentError(absl::StrCat(
          "inbox file name ", Quoted(name), " contains a control character (newline, tab, ...)"));
    }
  }
  if (name.size() > kMaxInboxPathBytes) {
    return absl::InvalidArgumentError(absl::StrCat("inbox file name ", Quoted(name), " has ",
                                                   name.size(), " bytes, more than ",
                                                   kMaxInboxPathBytes));
  }
  for (const fs::path& part : fs::path(name)) {
    if (part.native().size() > kMaxFileNameBytes) {
      return absl::InvalidArgumentError(absl::StrCat(
          "inbox file name ", Quoted(name), " has a component over ", kMaxFileNameBytes, " bytes"));
    }
  }
  const fs::path rel(name);
  if (rel.is_absolute() || rel.has_root_name() || rel.has_root_directory()) {
    return absl::InvalidArgumentError(
        absl::StrCat("inbox file name ", Quoted(name), " is absolute"));
  }
  for (const fs::path& part : rel) {
    if (part == "..") {
      return absl::InvalidArgumentError(
          absl::StrCat("inbox file name ", Quoted(name), " leaves the inbox"));
    }
  }
  absl::StatusOr<std::string> abs_dir = AbsolutePath(data_dir);
  if (!abs_dir.ok()) return abs_dir.status();
  const fs::path inbox = (fs::path(*abs_dir) / "inbox").lexically_normal();
  const fs::path full = (inbox / rel).lexically_normal();
  std::error_code ec;
  const fs::path real_inbox = fs::weakly_canonical(inbox, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot resolve ", inbox.string()));
  const fs::path real = fs::weakly_canonical(full, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot resolve ", full.string()));
  const auto [a, b] = std::mismatch(real_inbox.begin(), real_inbox.end(), real.begin(), real.end());
  if (a != real_inbox.end() || real == real_inbox) {
    return absl::InvalidArgumentError(
        absl::StrCat("inbox file name ", Quoted(name), " resolves outside the inbox"));
  }
  return full.string();
}

absl::StatusOr<std::vector<InboxItem>> ProcessInbox(const std::string& data_dir, Catalog& catalog,
                                                    const InboxReader& reader,
                                                    const InboxOptions& options) {
  absl::StatusOr<std::string> abs_dir = AbsolutePath(data_dir);
  if (!abs_dir.ok()) return abs_dir.status();
  const std::string& data = *abs_dir;
  const std::string inbox = data + "/inbox";
  const std::string archive = data + "/archive";
  const std::string failed = data + "/failed";
  for (const std::string& d : {inbox, archive, failed}) {
    if (absl::Status s = MakeDir(d); !s.ok()) return s;
  }
  absl::StatusOr<std::vector<std::string>> listed = ListDirectory(inbox);
  if (!listed.ok()) return listed.status();
  std::vector<std::string> names = *std::move(listed);
  std::sort(names.begin(), names.end());

  const std::set<std::string> present(names.begin(), names.end());

  std::vector<InboxItem> items;
  for (const std::string& name : names) {
    InboxItem item;
    item.name = name;
    if (absl::EndsWith(name, kOptionsSuffix)) {
      const std::string owner = name.substr(0, name.size() - std::strlen(kOptionsSuffix));
      if (present.contains(owner)) continue;  // read, and moved, with its entry
      item.status = absl::FailedPreconditionError(absl::StrCat(
          "options file without its entry ", Quoted(owner), ": left in place until it arrives"));
      items.push_back(std::move(item));  // kDeferred
      continue;
    }
    absl::StatusOr<std::string> path = ResolveInboxPath(data, name);
    const std::string options_path = absl::StrCat(inbox, "/", OptionsFileName(name));
    struct stat ost;
    const bool has_options =
        !InProgressName(name) && ::lstat(options_path.c_str(), &ost) == 0 && S_ISREG(ost.st_mode);
    // Moves the options file (if any) beside the entry's new place `to`.
    const auto move_options = [&](const std::string& to) -> absl::Status {
      if (!has_options) return absl::OkStatus();
      return MoveTo(options_path, to + kOptionsSuffix);
    };
    const auto reject = [&](const absl::Status& why) -> absl::Status {
      item.outcome = InboxOutcome::kRejected;
      item.status = why;
      const std::string from = path.ok() ? *path : absl::StrCat(inbox, "/", name);
      item.moved_to = FreeName(failed, name);
      if (absl::Status s = WriteReason(item.moved_to + ".reason", why); !s.ok()) return s;
      if (absl::Status s = MoveTo(from, item.moved_to); !s.ok()) return s;
      return move_options(item.moved_to);
    };
    if (InProgressName(name) || present.contains(OptionsFileName(name) + ".part")) {
      items.push_back(std::move(item));  // kDeferred, OK: still being written
      continue;
    }
    if (!path.ok()) {
      if (absl::Status s = reject(path.status()); !s.ok()) return s;
      items.push_back(std::move(item));
      continue;
    }
    bool in_progress = false;
    absl::StatusOr<std::vector<std::string>> files =
        EntryFiles(*path, options.min_age_s, &in_progress);
    if (has_options && NowS() - MtimeS(ost) < options.min_age_s) in_progress = true;
    if (in_progress) {
      items.push_back(std::move(item));
      continue;
    }
    ReadOptions entry_options;
    if (files.ok() && has_options) {
      std::vector<std::string> extra;
      struct stat est;
      const bool is_dir = ::lstat(path->c_str(), &est) == 0 && S_ISDIR(est.st_mode);
      absl::Status loaded =
          LoadEntryOptions(options_path, name, *path, is_dir, &entry_options, &extra);
      if (!loaded.ok()) {
        files = loaded;
      } else {
        std::erase_if(*files, [&extra](const std::string& f) {
          return std::find(extra.begin(), extra.end(), f) != extra.end();
        });
        if (files->empty()) {
          files = absl::InvalidArgumentError(
              "the cycle directory holds only the files its options name (no forecast file)");
        }
      }
    }
    if (!files.ok()) {
      if (absl::Status s = reject(files.status()); !s.ok()) return s;
      items.push_back(std::move(item));
      continue;
    }
    absl::StatusOr<std::pair<Forecast, std::string>> read = reader(*files, entry_options);
    if (!read.ok()) {
      if (absl::Status s = reject(read.status()); !s.ok()) return s;
      items.push_back(std::move(item));
      continue;
    }
    absl::StatusOr<IngestResult> ingested = catalog.Ingest(read->first, read->second);
    if (!ingested.ok()) {
      if (IsCatalogFailure(ingested.status())) {
        item.status = ingested.status();  // kDeferred: retried on the next run
      } else if (absl::Status s = reject(ingested.status()); !s.ok()) {
        return s;
      }
      items.push_back(std::move(item));
      continue;
    }
    item.outcome = ingested->already_present ? InboxOutcome::kDuplicate : InboxOutcome::kIngested;
    item.forecast_id = ingested->id;
    item.moved_to = FreeName(archive, name);
    if (absl::Status s = MoveTo(*path, item.moved_to); !s.ok()) return s;
    if (absl::Status s = move_options(item.moved_to); !s.ok()) return s;
    items.push_back(std::move(item));
  }
  return items;
}

absl::StatusOr<std::vector<InboxItem>> ProcessInbox(const std::string& data_dir,
                                                    const InboxReader& reader,
                                                    const InboxOptions& options) {
  absl::StatusOr<std::unique_ptr<Catalog>> catalog = Catalog::Open(data_dir);
  if (!catalog.ok()) return catalog.status();
  return ProcessInbox(data_dir, **catalog, reader, options);
}

}  // namespace hh::ingest
