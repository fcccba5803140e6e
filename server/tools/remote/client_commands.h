// The client subcommands of `hitchhike`: they talk gRPC to hitchhiked through
// hh::client::Client. Global options --server ADDR and --api-key KEY (defaults
// $HITCHHIKE_SERVER, $HITCHHIKE_API_KEY) and --deadline-s S.
//
// Contract: with --json a command prints exactly one line, the response message as
// MessageToJson prints it (server/planning/common/proto_json.h: proto field names, defaults
// included); without it a short human-readable line or table. Times are RFC 3339
// (absl::RFC3339_full); anything else is rejected. Exit codes: 0 success; 2 for what a user can fix
// (bad flags or times, and gRPC errors such as NOT_FOUND, INVALID_ARGUMENT, PERMISSION_DENIED,
// UNAUTHENTICATED); 1 for UNAVAILABLE, INTERNAL, UNKNOWN, DATA_LOSS and DEADLINE_EXCEEDED. Failures
// print one line "error: [CODE: ]message" on stderr; CODE is the canonical gRPC code name for
// server errors.
#ifndef HITCHHIKE_SERVER_TOOLS_REMOTE_CLIENT_COMMANDS_H_
#define HITCHHIKE_SERVER_TOOLS_REMOTE_CLIENT_COMMANDS_H_

#include <CLI/CLI.hpp>
#include <memory>
#include <optional>

#include "server/tools/common/forecasts_args.h"

namespace hh::cli {

struct ClientCommandsState;  // the bound flag values (client_commands.cc)

// Handles of the registered subcommands; keep it alive until the commands have run.
struct ClientCommands {
  ClientCommands();
  ClientCommands(ClientCommands&&) noexcept;
  ~ClientCommands();
  std::unique_ptr<ClientCommandsState> state;
};

// Adds the global options and the client subcommands to `app`, and the remote options of
// `forecasts import` (--file, --inbox-file, --source, --wait, --timeout-s) to the existing
// local `forecasts` subcommand.
ClientCommands RegisterClientCommands(CLI::App& app, CLI::App* forecasts);

// After app.parse(): runs the parsed client subcommand and returns its exit code, or nullopt
// when none was parsed. `forecasts` runs remotely for "import", and for "list" when a server is
// known and no --data-dir was given; otherwise it is left to the local RunForecasts.
std::optional<int> RunClientCommands(const ClientCommands& commands,
                                     const ForecastsArgs& forecasts);

}  // namespace hh::cli

#endif  // HITCHHIKE_SERVER_TOOLS_REMOTE_CLIENT_COMMANDS_H_
