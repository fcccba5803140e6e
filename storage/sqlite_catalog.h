// SqliteCatalog: the embedded default Catalog (catalog.h): SQLite for the rows, one blob file per
// forecast.
//
// Layout: DATA/catalog.sqlite (one row per forecast), DATA/blobs/<id>.hhb (blob.h format),
// DATA/catalog.lock (the writer lock).
//
// Contract (beyond catalog.h):
// - Ingest writes the blob to blobs/<id>.hhb.tmp, fsyncs it, renames it to blobs/<id>.hhb,
//   fsyncs the directory, then inserts the row in one transaction. A crash at any point leaves
//   either no row (any blob without a row, and every *.tmp, is removed by the next Open) or the
//   full row with a valid blob.
// - At most one open SqliteCatalog per data directory (across processes): Open takes an
//   exclusive flock on DATA/catalog.lock and fails with FailedPrecondition while another holds
//   it, so recovery never removes a blob another writer is about to commit. The lock is released
//   when the catalog is destroyed or its process dies. Do not use one across fork().
#ifndef HITCHHIKE_STORAGE_SQLITE_CATALOG_H_
#define HITCHHIKE_STORAGE_SQLITE_CATALOG_H_

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "storage/blob.h"
#include "storage/catalog.h"

struct sqlite3;

namespace hh::storage {

// The steps of SqliteCatalog::Ingest, in order.
enum class IngestStep {
  kTempWritten,   // blob written to the temp file (not yet synced)
  kTempSynced,    // temp file fsynced
  kRenamed,       // temp renamed to the final blob name
  kDirSynced,     // blobs/ directory fsynced
  kBeforeCommit,  // row inserted, transaction not yet committed
  kCommitted,     // transaction committed (snapshot not yet swapped)
};

// Test hooks, given to SqliteCatalog::Open: on_step runs after each step of every Ingest (a test
// may raise(SIGKILL) there); write_fault is passed to WriteBlobFile (e.g. return ENOSPC to
// simulate a full disk).
struct IngestHooks {
  std::function<void(IngestStep)> on_step;
  WriteFault write_fault;
};

class SqliteCatalog final : public Catalog {
 public:
  // Creates DATA/, DATA/blobs/ and the schema as needed, removes stray *.tmp and unreferenced
  // blobs, and loads the first snapshot. `hooks` run in every Ingest of this catalog.
  static absl::StatusOr<std::unique_ptr<SqliteCatalog>> Open(const std::string& data_dir,
                                                             IngestHooks hooks = {});
  ~SqliteCatalog() override;
  SqliteCatalog(const SqliteCatalog&) = delete;
  SqliteCatalog& operator=(const SqliteCatalog&) = delete;

  // DATA (absolute).
  const std::string& data_dir() const { return data_dir_; }
  std::shared_ptr<const CatalogSnapshot> snapshot() const override;
  absl::StatusOr<IngestResult> Ingest(const Forecast& forecast,
                                      const std::string& content_hash) override;
  // Maps the forecast's blob (checksum verified).
  absl::StatusOr<std::shared_ptr<const MappedBlob>> OpenBlob(const std::string& id) const;
  absl::StatusOr<Forecast> LoadForecast(const std::string& id) const override;
  absl::Status Delete(const std::string& id) override;
  absl::Status Pin(const std::string& id) override;
  absl::Status Unpin(const std::string& id) override;

 private:
  SqliteCatalog() = default;
  absl::StatusOr<std::vector<std::string>> DoApplyRetention(
      const RetentionPolicy& policy, const std::set<std::string>& keep) override;
  absl::Status Recover();
  absl::Status Refresh();  // reloads the snapshot from the database
  absl::Status SetPinned(const std::string& id, bool pinned);
  absl::Status DeleteLocked(const std::string& id);
  std::string BlobPath(const std::string& id) const;

  std::string data_dir_;
  IngestHooks hooks_;
  sqlite3* db_ = nullptr;
  int lock_fd_ = -1;                // holds flock(LOCK_EX) on DATA/catalog.lock
  std::mutex write_mu_;             // serialises writers
  mutable std::mutex snapshot_mu_;  // guards snapshot_ (held only to copy/swap the pointer)
  std::shared_ptr<const CatalogSnapshot> snapshot_;
};

}  // namespace hh::storage

#endif  // HITCHHIKE_STORAGE_SQLITE_CATALOG_H_
