// Reader options by name: the one table and parser behind the `hitchhike ingest` / `plan
// --currents` flags, ImportForecastRequest.reader_options and the inbox's sidecar options files
// (docs/data.md "Reader options"), so that none of them can drift from the others.
//
// Contract:
// - ReaderOptionSpecs() lists every option once: its name (the CLI flag without "--"), whether it
//   takes a value (else a flag: "true"/"false"), whether it names a file, and whether it is for
//   ingest only (`plan --currents` has its own --grid-deg, and no --source or --issued).
// - ApplyReaderOptions sets `out` from (name, value) pairs. Every failure is InvalidArgument and
//   starts with context.prefix and the option's name ("--vector-frame: ..."): an unknown name
//   (listing the known ones), an option given twice, a bad value (a time that is not RFC 3339,
//   time units that do not parse, a frame or source not in the list, --grid-deg outside
//   [0, 10], a flag that is not true/false), --roms-barotropic with --u-var/--v-var, and a file
//   that context.resolve refuses. Nothing is read from the files here.
// - File options (v-file, mesh, and the FILE of mask FILE[:VAR]) go through context.resolve,
//   which maps the name given to the path to read (the CLI: the path as given; the server: a
//   file of the import or of the inbox entry). A mask without ':' is a FILE when it contains
//   '/' or ends in ".nc", or when context.exists says a file of that name exists; else a
//   variable of the forecast file.
// - ReadOptionsFingerprint is a canonical text of the options that change what is read ("" when
//   all are at their defaults; limits and deadlines are not in it), for content hashes: the same
//   files read with other options are another forecast.
// - ParseOptionsJson reads a flat JSON object ({"name": "text" | true | false | number}) into
//   pairs in file order; InvalidArgument on anything else.
#ifndef HITCHHIKE_SERVER_INGEST_READER_OPTIONS_H_
#define HITCHHIKE_SERVER_INGEST_READER_OPTIONS_H_

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/ingest/reader.h"

namespace hh::ingest {

struct ReaderOptionSpec {
  const char* name;  // e.g. "vector-frame"
  bool takes_value;  // false: a flag ("true"/"false")
  bool names_file;   // v-file, mesh, mask (FILE[:VAR])
  bool ingest_only;  // not on `plan --currents`
  const char* help;  // one line, for --help and docs
};

const std::vector<ReaderOptionSpec>& ReaderOptionSpecs();

using ReaderOptionValues = std::vector<std::pair<std::string, std::string>>;

struct ReaderOptionContext {
  std::string prefix = "--";  // put before the option's name in messages
  // Name given to a file option -> path to read; an error is reported with the option's name.
  std::function<absl::StatusOr<std::string>(const std::string& name)> resolve =
      [](const std::string& name) -> absl::StatusOr<std::string> { return name; };
  // Whether a file of that name exists (decides FILE or VAR for a mask without ':').
  std::function<bool(const std::string& name)> exists;  // empty: std::filesystem::exists
};

absl::Status ApplyReaderOptions(const ReaderOptionValues& values,
                                const ReaderOptionContext& context, ReadOptions* out);

std::string ReadOptionsFingerprint(const ReadOptions& options);

absl::StatusOr<ReaderOptionValues> ParseOptionsJson(const std::string& json);

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_READER_OPTIONS_H_
