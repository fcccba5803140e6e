// Inbox: files dropped into DATA/inbox/ become catalogued forecasts.
//
// Contract:
// - Each top-level entry of DATA/inbox/ is one forecast cycle: a regular file on its own, or a
//   directory whose regular files (sorted by name) are the cycle's time steps.
// - Entries still being written are deferred (left in place and reported, never read): names
//   ending in ".part" or starting with ".", directories holding such a file, and anything whose
//   mtime (the newest mtime inside a directory) is less than min_age_s old.
// - Every other entry ends in exactly one place: accepted (ingested or duplicate) -> moved to
//   DATA/archive/; rejected (reader error, symlink, invalid forecast) -> moved to DATA/failed/
//   with DATA/failed/<name>.reason beside it ("<CODE>: <message>\n", CODE the ingest reason such
//   as NOT_NETCDF when the reader attached one, else the status code). If the catalog itself
//   fails (e.g. disk full) the entry stays in the inbox and is reported as kDeferred with that
//   status, to be retried. Name clashes in archive/ and failed/ get a ".1", ".2", ... suffix.
//   Nothing is deleted and nothing is skipped silently: every entry appears in the report.
// - Reader options (docs/data.md "Reader options"): an entry NAME may have an options file
//   NAME.options.json beside it in DATA/inbox/, a flat JSON object of reader options by their CLI
//   names ({"vector-frame": "grid", "zero-is-water": true}; reader_options.h parses and checks
//   them). It is not an entry itself: it goes with NAME to archive/ or failed/ (as
//   <moved_to>.options.json), its mtime counts in NAME's quiet time, NAME is deferred while
//   NAME.options.json.part exists, and one without its NAME is reported as kDeferred (with an
//   explaining status) and left in place. Bad JSON or a bad option rejects NAME with the option
//   named. File options (v-file, mesh, mask FILE) name a regular file inside a directory entry
//   (a plain name, no '/'); those files are not time steps. In a single-file entry they are
//   refused (put the cycle in a directory). The reader gets the options (defaults without a
//   file); MakeForecastReader puts them in the content hash.
// - The reason file is written (and synced) before the entry is moved, so a crash never leaves a
//   failed entry without its reason; a crash after ingest but before the move leaves the entry in
//   the inbox, and the next run archives it as a duplicate.
#ifndef HITCHHIKE_SERVER_INGEST_INBOX_H_
#define HITCHHIKE_SERVER_INGEST_INBOX_H_

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/ingest/reader.h"
#include "server/planning/flow/forecast.h"
#include "storage/catalog.h"

namespace hh::ingest {

// Reads and validates the files of one cycle (in time order); returns the merged Forecast and
// the content hash of the files (HashFiles()).
using ForecastReader = std::function<absl::StatusOr<std::pair<Forecast, std::string>>(
    const std::vector<std::string>& paths)>;

// The reader every caller uses: ingest's ReadForecast with `options`, then HashFiles (of the
// paths and the options' v_file, mesh_file and mask_file).
ForecastReader MakeForecastReader(ReadOptions options = {});

// Reads one inbox entry with its options (`entry`: from NAME.options.json, else the defaults).
using InboxReader = std::function<absl::StatusOr<std::pair<Forecast, std::string>>(
    const std::vector<std::string>& paths, const ReadOptions& entry)>;

// The name of the options file of inbox entry `name`.
std::string OptionsFileName(const std::string& name);

struct InboxOptions {
  double min_age_s = 10;  // entries modified more recently than this are deferred
};

enum class InboxOutcome { kIngested, kDuplicate, kRejected, kDeferred };

struct InboxItem {
  std::string name;  // entry name inside inbox/
  InboxOutcome outcome = InboxOutcome::kDeferred;
  std::string forecast_id;  // for kIngested / kDuplicate
  absl::Status status;      // why rejected / deferred (OK for "still being written")
  std::string moved_to;     // absolute path in archive/ or failed/, "" when left in the inbox
};

// Processes every entry of DATA/inbox (DATA = `data_dir`; created if missing), ingesting into
// `catalog` (the caller's catalog of the same data directory). Items are reported in name
// order. Fails only if the inbox cannot be listed or an entry cannot be moved.
absl::StatusOr<std::vector<InboxItem>> ProcessInbox(const std::string& data_dir,
                                                    storage::Catalog& catalog,
                                                    const InboxReader& reader,
                                                    const InboxOptions& options = {});

// Convenience for one-shot tools: opens the Catalog of `data_dir` (so FailedPrecondition while
// another process holds it), processes the inbox and closes the catalog again.
absl::StatusOr<std::vector<InboxItem>> ProcessInbox(const std::string& data_dir,
                                                    const InboxReader& reader,
                                                    const InboxOptions& options = {});

// Moves `from` to DATA/failed/<name> (a free name as above) with its .reason file written and
// synced first, as a rejected inbox entry; returns the new path. For other ingest paths (staged
// uploads) that must end in failed/ too.
absl::StatusOr<std::string> MoveToFailed(const std::string& data_dir, const std::string& from,
                                         const std::string& name, const absl::Status& why);

// The absolute path of `name` inside DATA/inbox/. InvalidArgument for an empty or absolute
// name, any ".." component, a control character (NUL, newline, ... 0x00-0x1f and 0x7f), a
// component over kMaxFileNameBytes, more than kMaxInboxPathBytes in all, or a path that resolves
// (through symlinks) outside the inbox. Messages quote at most 64 bytes of the name.
inline constexpr size_t kMaxFileNameBytes = 255;
inline constexpr size_t kMaxInboxPathBytes = 1024;
absl::StatusOr<std::string> ResolveInboxPath(const std::string& data_dir, const std::string& name);

// An uploaded file's name (ImportForecast filename): OK for 1 to kMaxFileNameBytes bytes of
// A-Z a-z 0-9 . _ - + not starting with '.'; InvalidArgument naming the rule otherwise.
absl::Status CheckUploadFileName(const std::string& name);

// `s` for an error message: at most `max_bytes` bytes, control bytes as '?', "..." when cut.
std::string Quoted(const std::string& s, size_t max_bytes = 64);

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_INBOX_H_
