// The data-directory subcommands of `hitchhike`: ingest, forecasts list|show|delete,
// bathymetry import, and the forecast source used by `plan --data-dir`. Same exit-code rules as
// commands.h: 0 success, 2 bad input (one "error: ..." line on stderr), 1 internal failure.
#ifndef HITCHHIKE_SERVER_TOOLS_LOCAL_DATA_COMMANDS_H_
#define HITCHHIKE_SERVER_TOOLS_LOCAL_DATA_COMMANDS_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/forecast.h"
#include "server/tools/common/forecasts_args.h"
#include "server/tools/local/reader_flags.h"

namespace hh::cli {

struct IngestArgs {
  std::vector<std::string> files;
  std::string data_dir;
  ReaderFlags reader;  // with --source, --issued and --grid-deg
  bool json = false;
};
int RunIngest(const IngestArgs& a);

int RunForecasts(const ForecastsArgs& a);

struct BathymetryImportArgs {
  std::string file;
  std::string data_dir;
  double min_depth_m = 150;
};
int RunBathymetryImport(const BathymetryImportArgs& a);

struct InboxArgs {
  std::string data_dir;
  double min_age_s = 10;  // entries modified more recently are left for the next run
  bool json = false;
};
// Ingests everything in DATA/inbox/ once (for a cron job or a manual run): accepted cycles move
// to archive/, rejected ones to failed/ with a .reason file. Exit 0 even if some were rejected
// (they are reported); exit 2 only if the inbox itself cannot be processed.
int RunInbox(const InboxArgs& a);

// For `plan --data-dir DIR --forecast ID|latest`: loads the forecast (latest = the newest one
// covering the target at the start time) and, when `min_depth_m` >= 0 or a bathymetry was
// imported, adds its obstacles (shallower than min_depth_m, default the imported setting).
// *forecast_id receives the catalog id.
absl::StatusOr<Forecast> LoadPlanningForecast(const std::string& data_dir,
                                              const std::string& forecast, double target_lon_deg,
                                              double target_lat_deg, double start_unix_s,
                                              double obstacles_min_depth_m,
                                              std::string* forecast_id);

}  // namespace hh::cli

#endif  // HITCHHIKE_SERVER_TOOLS_LOCAL_DATA_COMMANDS_H_
