#include "server/serving/operation_log.h"

#include <algorithm>

#include "absl/strings/str_split.h"
#include "server/serving/names.h"

namespace hh::serving {

using hitchhike::v1::ImportForecastResponse;
using hitchhike::v1::Operation;
using hitchhike::v1::SolveMetadata;

namespace {

SolveMetadata::State ToProto(JobState s) {
  switch (s) {
    case JobState::kQueued:
      return SolveMetadata::QUEUED;
    case JobState::kRunning:
      return SolveMetadata::RUNNING;
    case JobState::kSucceeded:
      return SolveMetadata::SUCCEEDED;
    case JobState::kFailed:
      return SolveMetadata::FAILED;
    case JobState::kCancelled:
      return SolveMetadata::CANCELLED;
  }
  return SolveMetadata::STATE_UNSPECIFIED;
}

}  // namespace

bool IsFinished(SolveMetadata::State s) {
  return s == SolveMetadata::SUCCEEDED || s == SolveMetadata::FAILED ||
         s == SolveMetadata::CANCELLED;
}

template <typename Map, typename Finished>
void OperationLog::PruneLocked(Map* m, Finished finished) {
  std::vector<std::pair<uint64_t, std::string>> done;  // (finish order, id)
  for (const auto& [id, e] : *m) {
    if (finished(e)) done.emplace_back(e.finished_seq, id);
  }
  const int keep = std::max(0, options_.keep_finished);
  if (static_cast<int>(done.size()) <= keep) return;
  std::sort(done.begin(), done.end());
  for (size_t i = 0; i + keep < done.size(); ++i) m->erase(done[i].second);
}

void OperationLog::LoadSolve(const std::string& id, const SolveMetadata& meta) {
  std::lock_guard<std::mutex> l(mu_);
  Solve& s = solves_[id];
  s.meta = meta;
  if (IsFinished(meta.state()) && s.finished_seq == 0) s.finished_seq = next_seq_++;
  PruneLocked(&solves_, [](const Solve& s) { return IsFinished(s.meta.state()); });
}

SolveMetadata OperationLog::RecordSolve(const JobInfo& info, int64_t value_version) {
  std::lock_guard<std::mutex> l(mu_);
  Solve& s = solves_[info.id];
  SolveMetadata& md = s.meta;
  std::vector<std::string> parts = absl::StrSplit(info.key, absl::MaxSplits('@', 1));
  md.set_mission(parts[0]);
  // The key is "mission@forecast", optionally "#obstacles-hash" (Backend's SolveKey).
  if (parts.size() > 1) md.set_forecast_id(parts[1].substr(0, parts[1].find('#')));
  md.set_state(ToProto(info.state));
  md.set_progress_percent(100 * info.progress);
  *md.mutable_create_time() = FromUnixSeconds(info.create_unix_s);
  if (info.start_unix_s > 0) *md.mutable_start_time() = FromUnixSeconds(info.start_unix_s);
  if (info.end_unix_s > 0) *md.mutable_end_time() = FromUnixSeconds(info.end_unix_s);
  if (auto t = triggers_.find(info.key); t != triggers_.end()) {
    md.set_trigger(t->second);
    if (IsFinished(md.state())) triggers_.erase(t);
  }
  md.set_error_message(info.error);
  if (md.state() == SolveMetadata::SUCCEEDED) {
    ++succeeded_;
    if (value_version > 0) md.set_value_version(value_version);
  } else if (md.state() == SolveMetadata::FAILED) {
    ++failed_;
    last_error_[md.mission()] = info.error;
    ++states_generation_;
  }
  const bool failed = md.state() == SolveMetadata::FAILED;
  if (auto [it, added] = latest_failed_.try_emplace(md.mission(), failed);
      added || it->second != failed) {
    it->second = failed;
    ++states_generation_;
  }
  const SolveMetadata out = md;  // `md` may be pruned below
  if (IsFinished(out.state())) {
    if (s.finished_seq == 0) s.finished_seq = next_seq_++;
    PruneLocked(&solves_, [](const Solve& s) { return IsFinished(s.meta.state()); });
  }
  return out;
}

void OperationLog::SetTrigger(const std::string& key, const std::string& trigger) {
  std::lock_guard<std::mutex> l(mu_);
  triggers_.emplace(key, trigger);
}

std::vector<std::string> OperationLog::UnfinishedSolves(const std::string& mission) const {
  std::lock_guard<std::mutex> l(mu_);
  std::vector<std::string> out;
  for (const auto& [id, s] : solves_) {
    if (s.meta.mission() == mission && !IsFinished(s.meta.state())) out.push_back(id);
  }
  return out;
}

std::set<std::string> OperationLog::UnfinishedSolveForecasts() const {
  std::lock_guard<std::mutex> l(mu_);
  std::set<std::string> out;
  for (const auto& [id, s] : solves_) {
    if (!IsFinished(s.meta.state()) && !s.meta.forecast_id().empty()) {
      out.insert(s.meta.forecast_id());
    }
  }
  return out;
}

std::string OperationLog::SolveMission(const std::string& id) const {
  std::lock_guard<std::mutex> l(mu_);
  auto it = solves_.find(id);
  return it == solves_.end() ? "" : it->second.meta.mission();
}

void OperationLog::AddImport(const std::string& id, const std::string& filename,
                             double create_unix_s) {
  std::lock_guard<std::mutex> l(mu_);
  Import& j = imports_[id];
  j.meta.set_filename(filename);
  *j.meta.mutable_create_time() = FromUnixSeconds(create_unix_s);
}

void OperationLog::RecordImport(const JobInfo& info) {
  std::lock_guard<std::mutex> l(mu_);
  Import& j = imports_[info.id];
  j.meta.set_progress_percent(100 * info.progress);
  if (info.end_unix_s > 0) *j.meta.mutable_end_time() = FromUnixSeconds(info.end_unix_s);
  if (info.state != JobState::kQueued && info.state != JobState::kRunning) {
    if (j.finished_seq == 0) j.finished_seq = next_seq_++;
    PruneLocked(&imports_, [](const Import& j) { return j.finished_seq > 0; });
  }
}

void OperationLog::SetImportResponse(const std::string& id, ImportForecastResponse response) {
  std::lock_guard<std::mutex> l(mu_);
  Import& j = imports_[id];
  j.response = std::move(response);
}

void OperationLog::FinishImport(const Operation& op) {
  std::lock_guard<std::mutex> l(mu_);
  Import& j = imports_[op.name()];
  (void)op.metadata().UnpackTo(&j.meta);
  j.final_op = op;
  if (j.finished_seq == 0) j.finished_seq = next_seq_++;
  PruneLocked(&imports_, [](const Import& j) { return j.finished_seq > 0; });
}

void OperationLog::SetError(const std::string& mission, const std::string& error) {
  std::lock_guard<std::mutex> l(mu_);
  last_error_[mission] = error;
  ++states_generation_;
}

void OperationLog::ClearError(const std::string& mission) {
  std::lock_guard<std::mutex> l(mu_);
  if (last_error_.erase(mission)) ++states_generation_;
}

void OperationLog::ForgetMission(const std::string& mission) {
  std::lock_guard<std::mutex> l(mu_);
  if (last_error_.erase(mission) + latest_failed_.erase(mission) > 0) ++states_generation_;
}

std::map<std::string, OperationLog::MissionState> OperationLog::MissionStates() const {
  uint64_t generation = 0;  // never current: generations start at 1
  return *MissionStatesSince(&generation);
}

std::optional<std::map<std::string, OperationLog::MissionState>> OperationLog::MissionStatesSince(
    uint64_t* generation) const {
  std::lock_guard<std::mutex> l(mu_);
  if (*generation == states_generation_) return std::nullopt;
  *generation = states_generation_;
  std::map<std::string, MissionState> out;
  for (const auto& [m, e] : last_error_) out[m].error = e;
  for (const auto& [m, f] : latest_failed_) {
    if (f) out[m].latest_solve_failed = true;
  }
  return out;
}

absl::StatusOr<Operation> OperationLog::Get(const std::string& name,
                                            const absl::StatusOr<JobInfo>& live) const {
  Operation op;
  op.set_name(name);
  std::lock_guard<std::mutex> l(mu_);
  if (auto it = imports_.find(name); it != imports_.end()) {
    if (it->second.final_op) return *it->second.final_op;
    hitchhike::v1::ImportForecastMetadata md = it->second.meta;
    if (!live.ok()) return absl::NotFoundError("operation " + name + " not found");
    md.set_progress_percent(100 * live->progress);
    op.mutable_metadata()->PackFrom(md);
    op.set_done(live->state != JobState::kQueued && live->state != JobState::kRunning);
    if (live->state == JobState::kSucceeded && it->second.response) {
      op.mutable_response()->PackFrom(*it->second.response);
    } else if (op.done()) {
      op.mutable_error()->set_code(live->state == JobState::kCancelled ? 1 : 3);
      op.mutable_error()->set_message(live->error);
    }
    return op;
  }
  auto it = solves_.find(name);
  if (it == solves_.end()) return absl::NotFoundError("operation " + name + " not found");
  SolveMetadata md = it->second.meta;
  if (live.ok() && live->state == JobState::kRunning) {
    md.set_progress_percent(100 * live->progress);
  }
  op.mutable_metadata()->PackFrom(md);
  op.set_done(IsFinished(md.state()));
  if (md.state() == SolveMetadata::SUCCEEDED) {
    op.mutable_response()->PackFrom(md);
  } else if (md.state() == SolveMetadata::FAILED || md.state() == SolveMetadata::CANCELLED) {
    op.mutable_error()->set_code(md.state() == SolveMetadata::CANCELLED ? 1 : 13);
    op.mutable_error()->set_message(md.error_message());
  }
  return op;
}

std::vector<std::string> OperationLog::Ids(const std::string& mission) const {
  std::lock_guard<std::mutex> l(mu_);
  std::vector<std::string> ids;
  for (const auto& [id, s] : solves_) {
    if (mission.empty() || s.meta.mission() == mission) ids.push_back(id);
  }
  if (mission.empty()) {
    for (const auto& [id, j] : imports_) ids.push_back(id);
  }
  return ids;
}

void OperationLog::Counts(int64_t* succeeded, int64_t* failed) const {
  std::lock_guard<std::mutex> l(mu_);
  *succeeded = succeeded_;
  *failed = failed_;
}

}  // namespace hh::serving
