// OperationLog: the metadata of solve and import jobs as Operations show them, the reason each
// pending solve was submitted (its trigger) and the last solve error of every mission.
//
// Contract:
// - Solve entries are keyed by operation id and built from the scheduler's JobInfo (key
//   "mission@forecast"); import entries hold the filename and, once the job succeeded, its
//   response. The job's live state (progress, import state) comes from the scheduler and is
//   passed to Get().
// - Bounded: beyond `keep_finished` finished entries of a kind (solves; imports), the ones that
//   finished first are forgotten (as the Scheduler forgets its jobs); an unfinished entry is
//   never pruned. A forgotten operation is NotFound.
// - A trigger is consumed when its solve job finishes. LatestSolveFailed(mission) tells whether
//   the newest solve job change of the mission was a failure (what value_state FAILED shows).
// - An import given its final Operation (FinishImport, or LoadImport at startup from the import
//   journal, import_journal.h) is shown as that Operation from then on, whether or not the job
//   queue still knows the job.
// - Plain in-memory state, nothing persisted here (the Backend writes solve rows to the
//   registry and imports to the import journal). Thread-safe: one internal lock, never held while
//   calling out.
#ifndef HITCHHIKE_SERVER_SERVING_OPERATION_LOG_H_
#define HITCHHIKE_SERVER_SERVING_OPERATION_LOG_H_

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "hitchhike/v1/forecast.pb.h"
#include "hitchhike/v1/operations.pb.h"
#include "server/serving/job_queue.h"

namespace hh::serving {

struct OperationLogOptions {
  // Finished entries kept per kind (solves, imports); oldest forgotten first.
  int keep_finished = 256;
};

bool IsFinished(hitchhike::v1::SolveMetadata::State s);

class OperationLog {
 public:
  explicit OperationLog(OperationLogOptions options = {}) : options_(options) {}

  // Solve jobs. LoadSolve records a stored job (at startup) as it is.
  void LoadSolve(const std::string& id, const hitchhike::v1::SolveMetadata& meta);
  // Records a solve job change and returns the new metadata. `value_version` is the mission's
  // published version, stored when the job succeeded.
  hitchhike::v1::SolveMetadata RecordSolve(const JobInfo& info, int64_t value_version);
  // Sets the trigger of a solve key ("mission@forecast") unless one is pending.
  void SetTrigger(const std::string& key, const std::string& trigger);
  // Ids of unfinished solve jobs of a mission.
  std::vector<std::string> UnfinishedSolves(const std::string& mission) const;
  // The forecast ids of unfinished solve jobs.
  std::set<std::string> UnfinishedSolveForecasts() const;
  // The mission of a solve operation ("" when unknown).
  std::string SolveMission(const std::string& id) const;

  // Import jobs.
  void AddImport(const std::string& id, const std::string& filename, double create_unix_s);
  void RecordImport(const JobInfo& info);
  void SetImportResponse(const std::string& id, hitchhike::v1::ImportForecastResponse response);
  // The final Operation of a finished import (its name is the id); LoadImport at startup.
  void FinishImport(const hitchhike::v1::Operation& op);
  void LoadImport(const hitchhike::v1::Operation& op) { FinishImport(op); }

  // Last solve errors by mission.
  void SetError(const std::string& mission, const std::string& error);
  void ClearError(const std::string& mission);
  // Forgets a deleted mission's error and latest state.
  void ForgetMission(const std::string& mission);
  struct MissionState {
    std::optional<std::string> error;
    bool latest_solve_failed = false;
  };
  std::map<std::string, MissionState> MissionStates() const;
  // MissionStates() with its generation (>= 1), which changes with every change of them:
  // nullopt when *generation is still the current one, else the states, with *generation set
  // to theirs. Lets a publisher skip recomposing missions when nothing changed.
  std::optional<std::map<std::string, MissionState>> MissionStatesSince(uint64_t* generation) const;

  // The operation `name` as GetOperation shows it; `live` is the scheduler's view of the job
  // (required for imports). NotFound when unknown or forgotten.
  absl::StatusOr<hitchhike::v1::Operation> Get(const std::string& name,
                                               const absl::StatusOr<JobInfo>& live) const;
  // Solve ids of `mission` (every solve and then every import when mission is ""), by id.
  std::vector<std::string> Ids(const std::string& mission) const;
  // Counts of solve jobs that finished SUCCEEDED / FAILED since the start.
  void Counts(int64_t* succeeded, int64_t* failed) const;

 private:
  struct Solve {
    uint64_t finished_seq = 0;  // > 0 once finished: the order of finishing
    hitchhike::v1::SolveMetadata meta;
  };
  struct Import {
    uint64_t finished_seq = 0;
    hitchhike::v1::ImportForecastMetadata meta;
    std::optional<hitchhike::v1::ImportForecastResponse> response;
    std::optional<hitchhike::v1::Operation> final_op;
  };
  template <typename Map, typename Finished>
  void PruneLocked(Map* m, Finished finished);  // requires mu_

  const OperationLogOptions options_;
  mutable std::mutex mu_;  // guards everything below
  uint64_t next_seq_ = 1;  // finish order
  std::map<std::string, Solve> solves_;
  std::map<std::string, Import> imports_;
  std::map<std::string, std::string> triggers_;    // solve key -> why it was submitted
  std::map<std::string, std::string> last_error_;  // mission -> last solve error
  std::map<std::string, bool> latest_failed_;      // mission -> its newest solve change failed
  int64_t succeeded_ = 0, failed_ = 0;
  uint64_t states_generation_ = 1;  // bumped by every change of last_error_ or latest_failed_
};

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_OPERATION_LOG_H_
