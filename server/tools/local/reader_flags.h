// The reader flags that `plan --currents` and `ingest` share (docs/cli.md, docs/data.md): variable
// names, vector frame, land from zeros, the time-axis overrides, C-grid files and the land mask.
// AddReaderFlags declares them on a CLI11 subcommand; ToReadOptions checks and converts them
// (InvalidArgument naming the flag).
#ifndef HITCHHIKE_SERVER_TOOLS_LOCAL_READER_FLAGS_H_
#define HITCHHIKE_SERVER_TOOLS_LOCAL_READER_FLAGS_H_

#include <string>

#include "absl/status/statusor.h"
#include "server/ingest/reader.h"

namespace CLI {
class App;
}  // namespace CLI

namespace hh::cli {

struct ReaderFlags {
  std::string u_var, v_var;
  std::string vector_frame = "auto";  // auto|east-north|grid
  bool zero_is_water = false;         // u = v = 0 at every time is calm water, not land
  std::string time_units;             // replaces the time variable's units
  std::string time_origin;            // RFC 3339: replaces the date of the time units
  std::string valid_time;             // RFC 3339: the one time of a file without a time axis
  std::string v_file, mesh;           // NEMO C-grid: grid_V file, mesh_mask/coordinates file
  std::string mask;                   // FILE[:VAR], or VAR of the forecast file itself
  bool roms_barotropic = false;       // ROMS/CROCO: ubar/vbar instead of the surface u/v
};

// `scope` prefixes the help texts (e.g. "--currents: "; "" for ingest).
void AddReaderFlags(CLI::App* app, ReaderFlags* flags, const std::string& scope = "");

absl::StatusOr<ReadOptions> ToReadOptions(const ReaderFlags& flags);

}  // namespace hh::cli

#endif  // HITCHHIKE_SERVER_TOOLS_LOCAL_READER_FLAGS_H_
