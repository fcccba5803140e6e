// The reader flags that `plan --currents` and `ingest` share (docs/cli.md, docs/data.md), declared
// from the one option table of ingest (server/ingest/reader_options.h) that ImportForecast's
// reader_options and the inbox's options files use too: variable names, vector frame, land from
// zeros, the time-axis overrides, C-grid files, the land mask, and for ingest also --source,
// --issued and --grid-deg. AddReaderFlags declares them on a CLI11 subcommand; ToReadOptions
// checks and converts the given ones with ingest::ApplyReaderOptions (InvalidArgument naming
// the flag).
#ifndef HITCHHIKE_SERVER_TOOLS_LOCAL_READER_FLAGS_H_
#define HITCHHIKE_SERVER_TOOLS_LOCAL_READER_FLAGS_H_

#include <map>
#include <string>

#include "absl/status/statusor.h"
#include "server/ingest/reader.h"

namespace CLI {
class App;
}  // namespace CLI

namespace hh::cli {

struct ReaderFlags {
  std::map<std::string, std::string> values;  // option name (no "--") -> value, when given
  std::map<std::string, bool> flags;          // flag name -> set
};

// `scope` prefixes the help texts (e.g. "--currents: "; "" for ingest). `ingest` adds the
// ingest-only options (--source, --issued, --grid-deg).
void AddReaderFlags(CLI::App* app, ReaderFlags* flags, const std::string& scope = "",
                    bool ingest = false);

absl::StatusOr<ReadOptions> ToReadOptions(const ReaderFlags& flags);

}  // namespace hh::cli

#endif  // HITCHHIKE_SERVER_TOOLS_LOCAL_READER_FLAGS_H_
