// Catalog: the forecast catalog as an interface, which names no storage (the embedded default,
// SqliteCatalog in sqlite_catalog.h, keeps SQLite and blob files in one data directory), and the
// immutable snapshots readers take.
//
// Contract (every implementation):
// - Ingest is atomic and idempotent: after a crash the forecast is either fully catalogued (row
//   and valid blob) or absent. Ingesting a content hash that is already catalogued writes
//   nothing and reports the existing id.
// - Forecast ids are "fc-<source>-<issue yyyymmddThhmmZ>-<first 8 hex digits of the hash>".
// - Readers take snapshot(): an immutable CatalogSnapshot swapped atomically after every change.
//   Lookups on a snapshot never wait for an ingest; writers (Ingest, Delete, Pin, Unpin,
//   ApplyRetention) are serialised among themselves. A change is in every snapshot taken after
//   its call returned.
// - A pinned forecast is never deleted: Delete() refuses it and ApplyRetention() skips it.
//   Pinning is a flag (not a count), persisted in the catalog. ApplyRetention() also skips the
//   ids in its `keep` set (forecasts the caller uses now, e.g. a served value's), which are not
//   persisted.
// - Thread-safe.
#ifndef HITCHHIKE_STORAGE_CATALOG_H_
#define HITCHHIKE_STORAGE_CATALOG_H_

#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/planning/flow/forecast.h"

namespace hh::storage {

struct ForecastEntry {
  std::string id;
  std::string source;
  std::string product;
  double issue_unix_s = 0;
  double valid_start_unix_s = 0;
  double valid_end_unix_s = 0;
  // Node hull of the grid; lon_max_deg may exceed 180 (grids keep their own longitude range).
  double lon_min_deg = 0, lon_max_deg = 0, lat_min_deg = 0, lat_max_deg = 0;
  int nlon = 0, nlat = 0, num_times = 0;
  std::string content_hash;
  std::string blob_path;  // absolute
  int64_t blob_bytes = 0;
  bool pinned = false;
  double ingested_unix_s = 0;
  std::vector<std::string> files;
  // One time step (a daily or monthly mean): held steady, so it covers every time (flow_field.h).
  bool steady() const { return num_times == 1; }
};

// A lon/lat box in degrees; lon_max_deg >= lon_min_deg (use e.g. 170..190 across the date line).
struct Region {
  double lon_min_deg = 0, lon_max_deg = 0, lat_min_deg = 0, lat_max_deg = 0;
};

// True if the entry's grid hull contains the region (longitudes compared modulo 360).
bool EntryCoversRegion(const ForecastEntry& e, const Region& r);

class CatalogSnapshot {
 public:
  explicit CatalogSnapshot(std::vector<ForecastEntry> entries);

  // Newest issue first (ties: id ascending).
  const std::vector<ForecastEntry>& entries() const { return entries_; }
  int64_t total_blob_bytes() const { return total_bytes_; }
  const ForecastEntry* Get(const std::string& id) const;
  // The newest-issued forecast whose grid contains `region` and whose valid times contain
  // t_unix_s (a steady one contains every time); nullptr if none. Optionally restricted to one
  // source ("" = any).
  const ForecastEntry* LatestCovering(const Region& region, double t_unix_s,
                                      const std::string& source = "") const;
  // Forecasts of `source` ("" = any) issued within [t0, t1], newest first.
  std::vector<const ForecastEntry*> List(const std::string& source, double t0_unix_s,
                                         double t1_unix_s) const;

 private:
  std::vector<ForecastEntry> entries_;
  std::unordered_map<std::string, size_t> by_id_;
  // Flat copies of the coverage keys, in entries_ order, for a cache-friendly scan.
  struct Key {
    double valid_start, valid_end, lon_min, lon_max, lat_min, lat_max;
  };
  std::vector<Key> keys_;
  int64_t total_bytes_ = 0;
};

struct IngestResult {
  std::string id;
  bool already_present = false;  // the content hash was catalogued already; nothing written
};

// 0 means "no limit".
struct RetentionPolicy {
  int max_cycles_per_source = 0;  // keep the newest N issues per source
  int64_t max_total_bytes = 0;    // then delete oldest forecasts until blobs fit the budget
};

// The catalog as its users see it. Catalog::Open picks the embedded default, SqliteCatalog
// (sqlite_catalog.h); another implementation (e.g. a database shared by several nodes) plugs in
// behind the same interface. tests/storage_catalog_contract_test.cc holds every implementation
// to the contract above. The interface names no directory and takes no test hooks: the ingest
// workflow (server/ingest/inbox.h) is given the data directory by its caller, and crash and
// disk-full hooks are options of the implementation (SqliteCatalog::Open).
class Catalog {
 public:
  // The embedded default for `data_dir`: SqliteCatalog::Open.
  static absl::StatusOr<std::unique_ptr<Catalog>> Open(const std::string& data_dir);
  virtual ~Catalog() = default;

  virtual std::shared_ptr<const CatalogSnapshot> snapshot() const = 0;

  // `forecast` is parsed and validated; `content_hash` is HashFiles() of its source files.
  virtual absl::StatusOr<IngestResult> Ingest(const Forecast& forecast,
                                              const std::string& content_hash) = 0;
  // Copies the forecast's blob (checksum verified) into an owning Forecast. NotFound for
  // unknown ids, DataLoss for a damaged blob.
  virtual absl::StatusOr<Forecast> LoadForecast(const std::string& id) const = 0;

  // Removes the row, then the blob. NotFound for unknown ids, FailedPrecondition if pinned.
  virtual absl::Status Delete(const std::string& id) = 0;
  // NotFound for unknown ids.
  virtual absl::Status Pin(const std::string& id) = 0;
  virtual absl::Status Unpin(const std::string& id) = 0;
  // Returns the ids it deleted. Pinned forecasts and the ids in `keep` are kept even if the
  // budget stays exceeded.
  absl::StatusOr<std::vector<std::string>> ApplyRetention(const RetentionPolicy& policy,
                                                          const std::set<std::string>& keep = {}) {
    return DoApplyRetention(policy, keep);
  }

 protected:
  // ApplyRetention without a default argument (virtual functions take none).
  virtual absl::StatusOr<std::vector<std::string>> DoApplyRetention(
      const RetentionPolicy& policy, const std::set<std::string>& keep) = 0;
};

// "fc-<source>-<yyyymmddThhmmZ>-<8 hex>". InvalidArgument unless source is [a-z0-9_]+ (at most
// 32 characters) and the hash has at least 8 hex digits.
absl::StatusOr<std::string> MakeForecastId(const std::string& source, double issue_unix_s,
                                           const std::string& content_hash);

}  // namespace hh::storage

#endif  // HITCHHIKE_STORAGE_CATALOG_H_
