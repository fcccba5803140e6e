// `hitchhike whatif`: what-if simulations of vessels from given starts.
//
// Remote (--server HOST:PORT --api-key KEY --mission NAME; the global --server/--api-key work
// too): creates a PlanningService.CreateWhatIf operation. Without --wait it prints the
// operation name (--json: the Operation); with --wait it polls (progress on stderr) and prints
// the WhatIfResult (--json: its REST JSON, one line).
// Local (--data-dir DATA --mission-target LON,LAT,RADIUS_M --u-max U): runs the same engine
// (serving/whatif.h) offline on DATA's catalogue and bathymetry, with the same defaults and
// limits as the server, so the same request gives the same result. The catalogue is locked
// while hitchhiked runs on DATA: stop the server (or copy DATA) first.
//
// Options: --start LON,LAT[,RFC3339] (repeatable; default time: now), --controller NAME
// (default mtr), --u-max MPS (0: the mission's), --t-max-hours H (default 150), --dt-s S
// (default 600), --members N --error-rmse-mps E --seed S (ensemble), --timeout-s (--wait limit,
// default 3600), --poll-interval-s (default 1), --obstacles-min-depth-m (local).
// Exit codes and error lines as the other client commands (client_commands.h); a cancelled
// what-if exits 2 with "error: CANCELLED: ...".
#ifndef HITCHHIKE_SERVER_TOOLS_LOCAL_WHATIF_COMMANDS_H_
#define HITCHHIKE_SERVER_TOOLS_LOCAL_WHATIF_COMMANDS_H_

#include <CLI/CLI.hpp>

namespace hh::cli {

// Adds `whatif` to app. The command runs from its CLI11 callback during app.parse() and ends
// the process with its exit code, so main() needs nothing else.
void RegisterWhatIfCommand(CLI::App& app);

}  // namespace hh::cli

#endif  // HITCHHIKE_SERVER_TOOLS_LOCAL_WHATIF_COMMANDS_H_
