// The resumable run directory shared by `eval navigation` (navigation.h) and `eval fleet`
// (fleet.h): options.json pins the run's identity, journal.jsonl holds one record per finished
// mission, and missions run on a few threads in any order.
//
// Contract:
// - CheckOrWriteOptions: DIR/options.json is written (atomically) on the first run; a later run
//   whose options differ (MessageDifferencer::Equals) fails with FailedPrecondition, and so does
//   a file that does not parse as the options message.
// - Journal records are protobuf messages with `index` and `infeasible` fields, one JSON object
//   per line (no unknown fields). ReadJournalOf keeps complete lines with an index in
//   [0, missions), the first of a duplicated index, and drops a torn line; NotFound without a
//   journal. RunJournaled: checks-or-writes the options, reloads the journal (rewritten without
//   a torn line), runs the missing indices with `threads` workers, appends and flushes each
//   record as it finishes and returns every record by index. Any mission error stops the run
//   (finished records stay journaled); a run that fails before its first journaled mission
//   removes the options.json, empty journal and directory it created, so a corrected rerun on
//   the same DIR starts.
// - Results do not depend on the thread count: evaluate(i) must depend on i only.
#ifndef HITCHHIKE_SERVER_SIM_EVAL_RUN_JOURNAL_H_
#define HITCHHIKE_SERVER_SIM_EVAL_RUN_JOURNAL_H_

#include <google/protobuf/message.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "storage/fs_util.h"

namespace hh::eval {

struct Progress {
  int done = 0;  // missions finished, including those resumed from the journal
  int total = 0;
  int resumed = 0;  // found in the journal at start
  int skipped = 0;  // of done: skipped as infeasible
  double elapsed_s = 0;
};

std::string ToJsonLine(const google::protobuf::Message& m);
bool FromJsonLine(const std::string& json, google::protobuf::Message* m);

absl::Status CheckOrWriteOptions(const std::string& dir, const google::protobuf::Message& options,
                                 bool* created);

// Removes what a run created when it fails before its first journaled mission (see contract).
class StartCleanup {
 public:
  StartCleanup(std::string dir, bool created_dir)
      : dir_(std::move(dir)), created_dir_(created_dir) {}
  ~StartCleanup();
  void set_created_options(bool created) { created_options_ = created; }
  void Disarm() { armed_ = false; }

 private:
  std::string dir_;
  bool created_dir_;
  bool created_options_ = false;
  bool armed_ = true;
};

template <typename Record>
absl::StatusOr<std::map<int, Record>> ReadJournalOf(const std::string& path, int missions,
                                                    std::string* kept = nullptr) {
  std::ifstream f(path);
  if (!f) return absl::NotFoundError(absl::StrCat("no journal at ", path));
  std::map<int, Record> out;
  std::string line;
  while (std::getline(f, line)) {
    Record r;
    if (line.empty() || !FromJsonLine(line, &r)) continue;  // a line torn by a kill
    if (r.index() < 0 || r.index() >= missions || out.count(r.index())) continue;
    out[r.index()] = r;
    if (kept != nullptr) absl::StrAppend(kept, line, "\n");
  }
  return out;
}

struct JournaledRun {
  std::string out_dir;
  const google::protobuf::Message* options = nullptr;
  int missions = 0;
  int threads = 1;
};

template <typename Record>
struct JournalOutcome {
  std::map<int, Record> records;
  int ran = 0;  // missions run now (not resumed)
  double wall_s = 0;
};

template <typename Record>
absl::StatusOr<JournalOutcome<Record>> RunJournaled(
    const JournaledRun& run, const std::function<absl::StatusOr<Record>(int)>& evaluate,
    const std::function<void(const Progress&)>& on_progress) {
  namespace fs = std::filesystem;
  if (run.options == nullptr) return absl::InvalidArgumentError("a run without options");
  std::error_code ec;
  const bool dir_existed = fs::exists(run.out_dir, ec);
  fs::create_directories(run.out_dir, ec);
  if (ec) {
    return absl::InternalError(absl::StrCat("cannot create ", run.out_dir, ": ", ec.message()));
  }
  StartCleanup cleanup(run.out_dir, !dir_existed);
  bool created_options = false;
  absl::Status options_status = CheckOrWriteOptions(run.out_dir, *run.options, &created_options);
  cleanup.set_created_options(created_options);
  if (!options_status.ok()) return options_status;
  const std::string journal_path = run.out_dir + "/journal.jsonl";
  JournalOutcome<Record> out;
  if (fs::exists(journal_path)) {
    std::string kept;
    auto done = ReadJournalOf<Record>(journal_path, run.missions, &kept);
    if (!done.ok()) return done.status();
    if (absl::Status s = storage::WriteFileAtomically(journal_path, kept); !s.ok()) return s;
    out.records = *std::move(done);
  }
  std::vector<int> todo;
  for (int i = 0; i < run.missions; ++i) {
    if (!out.records.count(i)) todo.push_back(i);
  }
  std::ofstream journal(journal_path, std::ios::app);
  if (!journal) return absl::InternalError(absl::StrCat("cannot append to ", journal_path));
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  Progress progress;
  progress.done = progress.resumed = static_cast<int>(out.records.size());
  progress.total = run.missions;
  for (const auto& [i, rec] : out.records) progress.skipped += rec.infeasible();
  if (on_progress) on_progress(progress);
  std::mutex mu;
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  absl::Status first_error;
  auto worker = [&] {
    for (;;) {
      const size_t k = next.fetch_add(1);
      if (k >= todo.size() || failed.load()) return;
      auto rec = evaluate(todo[k]);
      std::lock_guard<std::mutex> lock(mu);
      if (!rec.ok()) {
        if (!failed.exchange(true)) first_error = rec.status();
        return;
      }
      journal << ToJsonLine(*rec) << "\n";
      journal.flush();
      progress.skipped += rec->infeasible();
      out.records[rec->index()] = *std::move(rec);
      ++progress.done;
      progress.elapsed_s = elapsed();
      if (on_progress) on_progress(progress);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < run.threads; ++t) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  if (!first_error.ok()) return first_error;
  if (!journal) return absl::InternalError(absl::StrCat("cannot write ", journal_path));
  journal.close();
  cleanup.Disarm();
  out.ran = static_cast<int>(todo.size());
  out.wall_s = elapsed();
  return out;
}

}  // namespace hh::eval

#endif  // HITCHHIKE_SERVER_SIM_EVAL_RUN_JOURNAL_H_
