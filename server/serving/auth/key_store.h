// KeyStore: the API keys of one data directory.
//
// Storage: DATA/keys.sqlite (SQLite, WAL, synchronous=FULL, busy timeout 5 s, file mode 0600),
// table `keys` (key_id TEXT PRIMARY KEY, key_sha256 TEXT UNIQUE, operator_id, role
// 'admin'|'operator', created_unix_s, revoked, revoked_unix_s) and `keys_meta` (schema_version
// = 1). Several processes may open the same database at once (the server and
// `hitchhike admin create-key`); writes are serialised by SQLite and wait up to 5 s for a lock.
//
// Contract:
// - A key is "hhk_" + 43 base64url characters (32 bytes from OpenSSL RAND_bytes). CreateKey
//   returns the plaintext exactly once; only its SHA-256 (lower-case hex, over the whole string
//   including the prefix) is stored. Its public id (key_id) is the first 8 characters after the
//   prefix: safe to log and to key rate limits by (the remaining 208 random bits stay secret).
//   Nothing in this module logs or returns a plaintext key, or puts one in an error message.
// - Operator ids are AIP-122 resource ids: ^[a-z]([a-z0-9-]{0,61}[a-z0-9])?$ (InvalidArgument).
// - Authenticate: an empty, wrongly prefixed, wrongly sized or non-base64url key is rejected as
//   Unauthenticated without touching the database; so is an unknown or revoked key. A valid key
//   yields its KeyInfo. Lookups compare SHA-256 hashes, never plaintext.
// - Caching and bounds: every Open()ed KeyStore keeps the set of non-revoked keys in memory
//   (keyed by hash; ~200 bytes per key), so authenticating costs one SHA-256 plus one hash-map
//   lookup under a shared lock. At most once per `refresh_interval_s` (default 1 s, on the
//   clock of KeyStoreOptions) one Authenticate call checks `PRAGMA data_version` and reloads
//   the set if another connection or process changed the database. Hence:
//     * a key created or revoked by another process (or another KeyStore) is seen by every
//       Authenticate call that starts at least refresh_interval_s after that commit;
//     * changes made through this KeyStore are seen immediately;
//     * the database is queried at most once per refresh_interval_s by Authenticate, however
//       many unknown keys are tried (misses never query the database individually).
//   If the database cannot be read during a refresh, the previous set keeps being served.
// - Thread safety: all methods may be called concurrently from any thread. Do not use a
//   KeyStore across fork() (open a new one in the child).
// - Errors are absl::Status; no exceptions escape.
#ifndef HITCHHIKE_SERVER_SERVING_AUTH_KEY_STORE_H_
#define HITCHHIKE_SERVER_SERVING_AUTH_KEY_STORE_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

struct sqlite3;

namespace hh::auth {

inline constexpr char kKeyPrefix[] = "hhk_";
inline constexpr size_t kKeyPrefixLen = 4;
inline constexpr size_t kKeySecretChars = 43;  // base64url of 32 bytes, no padding
inline constexpr size_t kKeyLen = kKeyPrefixLen + kKeySecretChars;
inline constexpr size_t kKeyIdLen = 8;

// Who a key belongs to.
struct KeyInfo {
  std::string key_id;
  std::string operator_id;
  bool admin = false;
};

// One row of the key table (never the key itself).
struct KeyRecord {
  std::string key_id;
  std::string operator_id;
  bool admin = false;
  double created_unix_s = 0;
  bool revoked = false;
};

struct KeyStoreOptions {
  // Upper bound on how stale the in-memory key set may be with respect to other processes.
  double refresh_interval_s = 1.0;
  // Monotonic clock in seconds used for refresh_interval_s (tests inject one); default
  // std::chrono::steady_clock.
  std::function<double()> clock_s;
};

// OK, or InvalidArgument explaining the AIP-122 rule.
absl::Status ValidateOperatorId(std::string_view operator_id);

// Lower-case hex SHA-256 of `data` (what the key table stores for a key).
std::string Sha256Hex(std::string_view data);

class KeyStore {
 public:
  // Opens (creating the directory, the database and the schema if needed) DATA/keys.sqlite.
  static absl::StatusOr<std::unique_ptr<KeyStore>> Open(const std::string& data_dir,
                                                        KeyStoreOptions options = {});
  ~KeyStore();
  KeyStore(const KeyStore&) = delete;
  KeyStore& operator=(const KeyStore&) = delete;

  // Creates a key for the operator; returns the plaintext key (the only time it is available).
  absl::StatusOr<std::string> CreateKey(std::string_view operator_id, bool admin);

  // See the contract. Never returns a status other than OK or Unauthenticated.
  absl::StatusOr<KeyInfo> Authenticate(std::string_view key);

  // Marks the key revoked (NotFound if there is no such key id; revoking twice is OK).
  absl::Status Revoke(std::string_view key_id);

  // Keys of one operator ("" = all), oldest first, revoked ones included.
  absl::StatusOr<std::vector<KeyRecord>> ListKeys(std::string_view operator_id = "");

  const std::string& db_path() const { return db_path_; }
  // Number of times the database was queried on behalf of Authenticate (for tests and metrics).
  int64_t auth_db_queries() const { return auth_db_queries_.load(std::memory_order_relaxed); }

 private:
  using KeyMap = std::unordered_map<std::string, KeyInfo>;  // SHA-256 hex -> info

  KeyStore() = default;
  double Now() const;
  void MaybeRefresh();
  // Requires db_mu_. Reloads the non-revoked keys and the data version.
  absl::Status ReloadLocked();

  KeyStoreOptions options_;
  std::string db_path_;

  std::mutex db_mu_;  // serialises use of db_ (and refreshes)
  sqlite3* db_ = nullptr;
  int64_t data_version_ = -1;  // guarded by db_mu_
  std::atomic<double> last_check_s_{0};
  std::atomic<int64_t> auth_db_queries_{0};

  mutable std::shared_mutex keys_mu_;
  std::shared_ptr<const KeyMap> keys_;  // guarded by keys_mu_
};

}  // namespace hh::auth

#endif  // HITCHHIKE_SERVER_SERVING_AUTH_KEY_STORE_H_
