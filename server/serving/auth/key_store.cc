#include "server/serving/auth/key_store.h"

#include <openssl/evp.h>
#include <openssl/rand.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <array>
#include <chrono>
#include <filesystem>
#include <system_error>
#include <utility>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "storage/sqlite_util.h"

namespace hh::auth {
namespace {

constexpr int kBusyTimeoutMs = 5000;
constexpr int kSchemaVersion = 1;

constexpr char kSchema[] = R"sql(
CREATE TABLE IF NOT EXISTS keys (
  key_id TEXT PRIMARY KEY,
  key_sha256 TEXT NOT NULL UNIQUE,
  operator_id TEXT NOT NULL,
  role TEXT NOT NULL CHECK (role IN ('admin', 'operator')),
  created_unix_s REAL NOT NULL,
  revoked INTEGER NOT NULL DEFAULT 0,
  revoked_unix_s REAL
);
CREATE INDEX IF NOT EXISTS keys_by_operator ON keys (operator_id);
CREATE TABLE IF NOT EXISTS keys_meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
INSERT OR IGNORE INTO keys_meta (key, value) VALUES ('schema_version', '1');
)sql";

double WallUnixS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double SteadyS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

using storage::SqliteExec;
using Stmt = storage::SqliteStmt;

absl::Status Exec(sqlite3* db, const char* sql) { return SqliteExec(db, sql); }

bool IsBase64UrlChar(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' ||
         c == '_';
}

std::string Base64UrlNoPad(const unsigned char* data, size_t n) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
  std::string out;
  out.reserve((n * 4 + 2) / 3);
  size_t i = 0;
  for (; i + 3 <= n; i += 3) {
    const uint32_t v = (uint32_t{data[i]} << 16) | (uint32_t{data[i + 1]} << 8) | data[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (n - i == 1) {
    const uint32_t v = uint32_t{data[i]} << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
  } else if (n - i == 2) {
    const uint32_t v = (uint32_t{data[i]} << 16) | (uint32_t{data[i + 1]} << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
  }
  return out;
}

// Shape check only (no secret-dependent early exit matters here: the shape is public).
absl::Status CheckKeyShape(std::string_view key) {
  if (key.empty()) return absl::UnauthenticatedError("missing API key");
  if (key.size() != kKeyLen || key.substr(0, kKeyPrefixLen) != kKeyPrefix) {
    return absl::UnauthenticatedError(
        "malformed API key (expected \"hhk_\" followed by 43 base64url characters)");
  }
  for (char c : key.substr(kKeyPrefixLen)) {
    if (!IsBase64UrlChar(c)) {
      return absl::UnauthenticatedError(
          "malformed API key (expected \"hhk_\" followed by 43 base64url characters)");
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ValidateOperatorId(std::string_view id) {
  bool ok =
      !id.empty() && id.size() <= 63 && id.front() >= 'a' && id.front() <= 'z' && id.back() != '-';
  for (size_t i = 0; ok && i < id.size(); ++i) {
    const char c = id[i];
    ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-';
  }
  if (ok) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(
      "invalid operator id \"", absl::CHexEscape(std::string(id.substr(0, 80))),
      "\": must be 1 to 63 characters of lower-case letters, digits and hyphens, start with a "
      "letter and not end with a hyphen (AIP-122)"));
}

std::string Sha256Hex(std::string_view data) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> md{};
  unsigned int len = 0;
  if (EVP_Digest(data.data(), data.size(), md.data(), &len, EVP_sha256(), nullptr) != 1) {
    return std::string();  // never equal to a stored hash
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out(2 * len, '0');
  for (unsigned int i = 0; i < len; ++i) {
    out[2 * i] = kHex[md[i] >> 4];
    out[2 * i + 1] = kHex[md[i] & 15];
  }
  return out;
}

absl::StatusOr<std::unique_ptr<KeyStore>> KeyStore::Open(const std::string& data_dir,
                                                         KeyStoreOptions options) {
  if (data_dir.empty()) return absl::InvalidArgumentError("no data directory given");
  std::error_code ec;
  std::filesystem::create_directories(data_dir, ec);
  if (ec) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot create data directory ", data_dir, ": ", ec.message()));
  }
  std::unique_ptr<KeyStore> ks(new KeyStore());
  ks->options_ = std::move(options);
  if (!(ks->options_.refresh_interval_s >= 0)) ks->options_.refresh_interval_s = 1.0;
  if (!ks->options_.clock_s) ks->options_.clock_s = SteadyS;
  ks->db_path_ = (std::filesystem::path(data_dir) / "keys.sqlite").string();

  struct stat st;
  const bool existed = ::stat(ks->db_path_.c_str(), &st) == 0;
  auto db = storage::OpenSqlite(ks->db_path_, kBusyTimeoutMs);
  if (!db.ok()) return db.status();
  ks->db_ = *db;
  // Only hashes are stored, but there is no reason for anyone else to read them.
  if (!existed) ::chmod(ks->db_path_.c_str(), 0600);
  if (absl::Status s = Exec(ks->db_, "BEGIN IMMEDIATE;"); !s.ok()) return s;
  absl::Status s = Exec(ks->db_, kSchema);
  if (s.ok()) s = Exec(ks->db_, "COMMIT;");
  if (!s.ok()) {
    Exec(ks->db_, "ROLLBACK;").IgnoreError();
    return s;
  }
  {
    Stmt q(ks->db_, "SELECT value FROM keys_meta WHERE key = 'schema_version'");
    if (absl::Status qs = q.status(); !qs.ok()) return qs;
    if (q.Step() != SQLITE_ROW) return q.Error();
    if (q.Text(0) != std::to_string(kSchemaVersion)) {
      return absl::FailedPreconditionError(
          absl::StrCat("keys database ", ks->db_path_, " has schema version ", q.Text(0),
                       "; this build understands version ", kSchemaVersion));
    }
  }
  std::lock_guard<std::mutex> lock(ks->db_mu_);
  if (absl::Status rs = ks->ReloadLocked(); !rs.ok()) return rs;
  ks->last_check_s_.store(ks->Now());
  return ks;
}

KeyStore::~KeyStore() {
  if (db_ != nullptr) sqlite3_close(db_);
}

double KeyStore::Now() const { return options_.clock_s(); }

absl::Status KeyStore::ReloadLocked() {
  // data_version first: a commit between the two reads only causes one extra reload later.
  int64_t version = -1;
  {
    Stmt v(db_, "PRAGMA data_version");
    if (absl::Status s = v.status(); !s.ok()) return s;
    if (v.Step() != SQLITE_ROW) return v.Error();
    version = v.Int(0);
  }
  auto keys = std::make_shared<KeyMap>();
  Stmt q(db_, "SELECT key_sha256, key_id, operator_id, role FROM keys WHERE revoked = 0");
  if (absl::Status s = q.status(); !s.ok()) return s;
  int rc;
  while ((rc = q.Step()) == SQLITE_ROW) {
    (*keys)[q.Text(0)] = KeyInfo{q.Text(1), q.Text(2), q.Text(3) == "admin"};
  }
  if (rc != SQLITE_DONE) return q.Error();
  data_version_ = version;
  std::unique_lock<std::shared_mutex> lock(keys_mu_);
  keys_ = std::move(keys);
  return absl::OkStatus();
}

void KeyStore::MaybeRefresh() {
  const double now_s = Now();
  if (now_s - last_check_s_.load(std::memory_order_acquire) < options_.refresh_interval_s) return;
  std::lock_guard<std::mutex> lock(db_mu_);
  if (now_s - last_check_s_.load(std::memory_order_acquire) < options_.refresh_interval_s) return;
  auth_db_queries_.fetch_add(1, std::memory_order_relaxed);
  Stmt v(db_, "PRAGMA data_version");
  if (v.status().ok() && v.Step() == SQLITE_ROW && v.Int(0) != data_version_) {
    // On failure the previous key set stays in use; the next interval retries.
    ReloadLocked().IgnoreError();
  }
  // `now_s` was taken before the query, so the staleness bound holds.
  last_check_s_.store(now_s, std::memory_order_release);
}

absl::StatusOr<KeyInfo> KeyStore::Authenticate(std::string_view key) {
  if (absl::Status s = CheckKeyShape(key); !s.ok()) return s;
  const std::string hash = Sha256Hex(key);
  MaybeRefresh();
  std::shared_lock<std::shared_mutex> lock(keys_mu_);
  if (keys_ != nullptr) {
    auto it = keys_->find(hash);
    if (it != keys_->end()) return it->second;
  }
  return absl::UnauthenticatedError("unknown or revoked API key");
}

absl::StatusOr<std::string> KeyStore::CreateKey(std::string_view operator_id, bool admin) {
  if (absl::Status s = ValidateOperatorId(operator_id); !s.ok()) return s;
  std::lock_guard<std::mutex> lock(db_mu_);
  // A key id collision (48 random bits) is astronomically rare; retry with a fresh key.
  for (int attempt = 0; attempt < 4; ++attempt) {
    std::array<unsigned char, 32> secret{};
    if (RAND_bytes(secret.data(), static_cast<int>(secret.size())) != 1) {
      return absl::InternalError("OpenSSL RAND_bytes failed");
    }
    std::string key = absl::StrCat(kKeyPrefix, Base64UrlNoPad(secret.data(), secret.size()));
    const std::string hash = Sha256Hex(key);
    if (hash.size() != 64) return absl::InternalError("SHA-256 failed");
    Stmt ins(db_,
             "INSERT INTO keys (key_id, key_sha256, operator_id, role, created_unix_s) "
             "VALUES (?, ?, ?, ?, ?)");
    if (absl::Status s = ins.status(); !s.ok()) return s;
    ins.Bind(1, std::string_view(key).substr(kKeyPrefixLen, kKeyIdLen));
    ins.Bind(2, hash);
    ins.Bind(3, operator_id);
    ins.Bind(4, admin ? std::string_view("admin") : std::string_view("operator"));
    ins.Bind(5, WallUnixS());
    const int rc = ins.Step();
    if (rc == SQLITE_CONSTRAINT) continue;
    if (rc != SQLITE_DONE) return ins.Error();
    if (absl::Status s = ReloadLocked(); !s.ok()) return s;
    return key;
  }
  return absl::InternalError("could not allocate a unique key id");
}

absl::Status KeyStore::Revoke(std::string_view key_id) {
  std::lock_guard<std::mutex> lock(db_mu_);
  Stmt q(db_,
         "UPDATE keys SET revoked = 1, revoked_unix_s = COALESCE(revoked_unix_s, ?) "
         "WHERE key_id = ?");
  if (absl::Status s = q.status(); !s.ok()) return s;
  q.Bind(1, WallUnixS());
  q.Bind(2, key_id);
  if (q.Step() != SQLITE_DONE) return q.Error();
  if (sqlite3_changes(db_) == 0) {
    return absl::NotFoundError(
        absl::StrCat("no API key with id \"", absl::CHexEscape(std::string(key_id)), "\""));
  }
  return ReloadLocked();
}

absl::StatusOr<std::vector<KeyRecord>> KeyStore::ListKeys(std::string_view operator_id) {
  std::lock_guard<std::mutex> lock(db_mu_);
  Stmt q(db_,
         "SELECT key_id, operator_id, role, created_unix_s, revoked FROM keys "
         "WHERE ?1 = '' OR operator_id = ?1 ORDER BY created_unix_s, key_id");
  if (absl::Status s = q.status(); !s.ok()) return s;
  q.Bind(1, operator_id);
  std::vector<KeyRecord> out;
  int rc;
  while ((rc = q.Step()) == SQLITE_ROW) {
    out.push_back(
        KeyRecord{q.Text(0), q.Text(1), q.Text(2) == "admin", q.Double(3), q.Int(4) != 0});
  }
  if (rc != SQLITE_DONE) return q.Error();
  return out;
}

}  // namespace hh::auth
