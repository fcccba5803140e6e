// ImportJournal: the durable record of forecast imports (ImportForecast), so that an import
// accepted before a crash is, after the restart, either finished or failed with a reason, and its
// operation stays visible.
//
// Layout, all in DATA/imports/ (created by Open):
//   <stem>.pending  the accepted import (PendingImport as JSON); written before the operation is
//                   returned to the client, removed once the import is finished;
//   <stem>.upload.<filename>  the uploaded bytes (content imports; the file name cut to 200
//                   bytes), written before <stem>.pending;
//   <stem>.extra.<filename>  an uploaded extra file (ImportForecastRequest.extra_files: a V,
//                   mesh or mask file named by a reader option), written before <stem>.pending;
//   <stem>.done     the finished Operation (binary hitchhike.v1.Operation), written before the
//                   upload is disposed of and the pending record removed.
// where <stem> is the operation id without "operations/" (e.g. "import-1766043000-4242-0").
//
// Contract:
// - Every write is atomic and durable when it returns OK (temp file, fsync, rename, directory
//   fsync): after a crash a record is either absent or complete.
// - Recover() classifies what a previous process left (see Recovery) and removes stray temp
//   files; it changes nothing else, the Backend acts on the result.
// - Finished operations are kept for LoadFinished (newest `keep` by file name order of the time
//   in the stem; Prune removes older .done files).
// - Not thread-safe per id: the Backend writes each id from one job at a time.
#ifndef HITCHHIKE_SERVER_SERVING_IMPORT_JOURNAL_H_
#define HITCHHIKE_SERVER_SERVING_IMPORT_JOURNAL_H_

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "hitchhike/v1/operations.pb.h"

namespace hh::serving {

struct PendingImport {
  std::string id;        // "operations/import-..."
  std::string filename;  // as the client named it (content) or the inbox file name
  std::string path;      // the file to ingest: the staged upload, or a file in DATA/inbox/
  bool staged = false;   // path is this journal's UploadPath
  std::string source, u_var, v_var;
  // Reader options as given (reader_options.h names), checked when the import was accepted; file
  // options name an extra upload by its filename, or (inbox imports) a file in DATA/inbox/.
  std::vector<std::pair<std::string, std::string>> reader_options;
  std::vector<std::pair<std::string, std::string>> extra;  // (filename, staged path)
  double create_unix_s = 0;
  int attempts = 0;  // times the import job started (persisted before each start)
};

// What a previous process left in DATA/imports/.
struct Recovery {
  std::vector<PendingImport> pending;  // accepted, not finished: run again (or fail)
  // Finished, but the upload was not yet disposed of (or the pending record not removed).
  std::vector<std::pair<PendingImport, hitchhike::v1::Operation>> finished_unclean;
  // Uploads (and extra uploads) with no pending record: the client never got an operation for
  // them.
  std::vector<std::string> orphan_uploads;  // absolute paths
};

class ImportJournal {
 public:
  static absl::StatusOr<std::unique_ptr<ImportJournal>> Open(const std::string& data_dir);

  const std::string& dir() const { return dir_; }
  // The staged upload path of an operation id and its (checked, plain) file name.
  std::string UploadPath(const std::string& id, const std::string& filename) const;
  // The staged path of an extra upload of an operation id.
  std::string ExtraUploadPath(const std::string& id, const std::string& filename) const;
  // Writes the upload durably at `path` (an UploadPath).
  absl::Status StageUpload(const std::string& path, const std::string& content);
  // True if a pending or finished record of `id` exists (ids must not be reused).
  bool Used(const std::string& id) const;
  // Writes (or replaces) the pending record.
  absl::Status PutPending(const PendingImport& p);
  // Writes the finished Operation, then removes the pending record.
  absl::Status Finish(const std::string& id, const hitchhike::v1::Operation& op);
  absl::StatusOr<Recovery> Recover() const;
  // Finished operations, oldest first.
  absl::StatusOr<std::vector<hitchhike::v1::Operation>> LoadFinished() const;
  // Keeps the newest `keep` .done records.
  void Prune(int keep);

 private:
  explicit ImportJournal(std::string dir) : dir_(std::move(dir)) {}
  std::string PathOf(const std::string& id, const char* ext) const;
  absl::Status WriteDurably(const std::string& path, const std::string& bytes) const;

  std::string dir_;
};

// The stem of an operation id ("operations/import-1-2-3" -> "import-1-2-3").
std::string ImportStem(const std::string& id);

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_IMPORT_JOURNAL_H_
