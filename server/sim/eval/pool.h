// Pooling finished navigation runs (one per ocean seed, say) into one table with confidence
// intervals: `hitchhike eval pool RUN...`.
//
// Contract:
// - Each RUN is a directory written by RunNavigation and WriteReports: results.json and
//   journal.jsonl must be there. Every run must list the same controllers in the same order,
//   else InvalidArgument naming the two runs. An eval safety run (options.kind "safety") is
//   InvalidArgument: its baseline tests and reliability are not pooled.
// - The pooled statistics are recomputed from the union of the runs' journal records (skipped
//   missions excluded), with the same functions a single run uses (navigation.h), so the pooled
//   success rates carry their Wilson intervals and the pooled z-tests use all missions.
// - per_run[k] is run k's results.json with its controllers, hindsight_consistency and leads
//   recomputed from its journal the same way (equal to what the run wrote, for a finished run).
// - pooled.mean_forecast_rmse_mps is the mission-weighted mean; pooled.wall_s the sum;
//   pooled.missions_per_minute and forecast_error_by_lead are left empty (they are per run).
#ifndef HITCHHIKE_SERVER_SIM_EVAL_POOL_H_
#define HITCHHIKE_SERVER_SIM_EVAL_POOL_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "hitchhike/eval/v1/navigation.pb.h"

namespace hh::eval {

absl::StatusOr<::hitchhike::eval::v1::PooledResults> PoolRuns(const std::vector<std::string>& dirs);

// A markdown report: one success column per run, then the pooled success with its 95 %
// interval, rho and p against naive; then best in hindsight's consistency per run and pooled.
std::string PoolMarkdown(const ::hitchhike::eval::v1::PooledResults& pooled);

}  // namespace hh::eval

#endif  // HITCHHIKE_SERVER_SIM_EVAL_POOL_H_
