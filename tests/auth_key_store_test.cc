#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/serving/auth/key_store.h"
#include "tests/temp_dir.h"

namespace hh::auth {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string ScratchDir(const std::string& name) { return test::FreshTestDir(name); }

// A manual monotonic clock shared by a test and its KeyStores.
struct FakeClock {
  std::shared_ptr<std::atomic<double>> t = std::make_shared<std::atomic<double>>(100.0);
  std::function<double()> fn() const {
    auto p = t;
    return [p] { return p->load(); };
  }
  void Advance(double dt_s) { t->store(t->load() + dt_s); }
};

std::unique_ptr<KeyStore> OpenOrDie(const std::string& dir, KeyStoreOptions o = {}) {
  absl::StatusOr<std::unique_ptr<KeyStore>> ks = KeyStore::Open(dir, std::move(o));
  EXPECT_TRUE(ks.ok()) << ks.status();
  return ks.ok() ? std::move(*ks) : nullptr;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool IsBase64Url(const std::string& s) {
  for (char c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') return false;
  }
  return true;
}

TEST(KeyStoreTest, CreatedKeyAuthenticatesToItsOperatorAndRole) {
  const std::string dir = ScratchDir("create") + "/data";  // created by Open
  auto ks = OpenOrDie(dir);
  ASSERT_NE(ks, nullptr);
  EXPECT_TRUE(fs::exists(dir + "/keys.sqlite"));

  absl::StatusOr<std::string> op_key = ks->CreateKey("vessel-ops-1", /*admin=*/false);
  ASSERT_TRUE(op_key.ok()) << op_key.status();
  absl::StatusOr<std::string> admin_key = ks->CreateKey("harbour", /*admin=*/true);
  ASSERT_TRUE(admin_key.ok()) << admin_key.status();

  for (const std::string* k : {&*op_key, &*admin_key}) {
    ASSERT_EQ(k->size(), 47u);
    EXPECT_EQ(k->substr(0, 4), "hhk_");
    EXPECT_TRUE(IsBase64Url(k->substr(4))) << "key is not base64url";
  }
  EXPECT_NE(*op_key, *admin_key);

  absl::StatusOr<KeyInfo> a = ks->Authenticate(*op_key);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->operator_id, "vessel-ops-1");
  EXPECT_FALSE(a->admin);
  EXPECT_EQ(a->key_id, op_key->substr(4, 8));

  absl::StatusOr<KeyInfo> b = ks->Authenticate(*admin_key);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->operator_id, "harbour");
  EXPECT_TRUE(b->admin);
  EXPECT_EQ(b->key_id, admin_key->substr(4, 8));

  // Survives reopening (it is in the database, not only in memory).
  ks.reset();
  auto again = OpenOrDie(dir);
  ASSERT_NE(again, nullptr);
  absl::StatusOr<KeyInfo> c = again->Authenticate(*admin_key);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->operator_id, "harbour");
  EXPECT_TRUE(c->admin);

  // A one-character change is a different key.
  std::string tampered = *op_key;
  tampered.back() = tampered.back() == 'A' ? 'B' : 'A';
  EXPECT_EQ(again->Authenticate(tampered).status().code(), absl::StatusCode::kUnauthenticated);
}

TEST(KeyStoreTest, KeysAreDistinctAndRandom) {
  auto ks = OpenOrDie(ScratchDir("distinct"));
  ASSERT_NE(ks, nullptr);
  std::set<std::string> keys, ids;
  for (int i = 0; i < 200; ++i) {
    absl::StatusOr<std::string> k = ks->CreateKey("op", false);
    ASSERT_TRUE(k.ok()) << k.status();
    keys.insert(*k);
    ids.insert(k->substr(4, 8));
  }
  EXPECT_EQ(keys.size(), 200u);
  EXPECT_EQ(ids.size(), 200u);
}

TEST(KeyStoreTest, DatabaseNeverContainsThePlaintextKey) {
  const std::string dir = ScratchDir("plaintext");
  auto ks = OpenOrDie(dir);
  ASSERT_NE(ks, nullptr);
  std::vector<std::string> keys;
  for (int i = 0; i < 5; ++i) {
    absl::StatusOr<std::string> k = ks->CreateKey("op-" + std::to_string(i), i % 2 == 0);
    ASSERT_TRUE(k.ok()) << k.status();
    keys.push_back(*k);
  }
  // Main file plus WAL (the rows may not be checkpointed yet); read while open and after close.
  auto all_bytes = [&] {
    std::string bytes;
    for (const char* suffix : {"", "-wal", "-journal"}) {
      bytes += ReadAll(dir + "/keys.sqlite" + suffix);
    }
    return bytes;
  };
  for (int pass = 0; pass < 2; ++pass) {
    const std::string bytes = all_bytes();
    ASSERT_FALSE(bytes.empty());
    for (const std::string& k : keys) {
      EXPECT_EQ(bytes.find(k), std::string::npos) << "plaintext key in the database";
      // Nor its secret part after the public id.
      EXPECT_EQ(bytes.find(k.substr(12)), std::string::npos) << "secret part in the database";
      // But its hash is (so we did read the rows).
      EXPECT_NE(bytes.find(Sha256Hex(k)), std::string::npos) << "hash not found: wrong file?";
    }
    ks.reset();  // checkpoints the WAL into the main file
  }
}

TEST(KeyStoreTest, Sha256HexMatchesKnownVector) {
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(KeyStoreTest, KeyCreatedByAnotherInstanceIsFound) {
  const std::string dir = ScratchDir("other_instance");
  FakeClock clock;
  KeyStoreOptions o;
  o.refresh_interval_s = 1.0;
  o.clock_s = clock.fn();
  auto server = OpenOrDie(dir, o);
  ASSERT_NE(server, nullptr);
  auto admin_tool = OpenOrDie(dir);  // as `hitchhike admin create-key` would
  ASSERT_NE(admin_tool, nullptr);

  absl::StatusOr<std::string> k = admin_tool->CreateKey("night-shift", false);
  ASSERT_TRUE(k.ok()) << k.status();
  // The server refreshed at Open (t=100); within the interval it may not know the key yet.
  clock.Advance(1.0);
  absl::StatusOr<KeyInfo> a = server->Authenticate(*k);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->operator_id, "night-shift");

  // And again after a miss was recorded (the refresh bound applies to misses too).
  absl::StatusOr<std::string> k2 = admin_tool->CreateKey("day-shift", true);
  ASSERT_TRUE(k2.ok());
  clock.Advance(0.5);
  (void)server->Authenticate(*k2);  // may or may not be seen yet
  clock.Advance(1.0);
  absl::StatusOr<KeyInfo> b = server->Authenticate(*k2);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->operator_id, "day-shift");
  EXPECT_TRUE(b->admin);
}

TEST(KeyStoreTest, KeyCreatedByAnotherProcessIsFound) {
  const std::string dir = ScratchDir("other_process");
  FakeClock clock;
  KeyStoreOptions o;
  o.clock_s = clock.fn();
  auto server = OpenOrDie(dir, o);
  ASSERT_NE(server, nullptr);

  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {  // child: its own KeyStore, like `hitchhike admin create-key`
    ::close(fds[0]);
    int rc = 0;
    {
      absl::StatusOr<std::unique_ptr<KeyStore>> ks = KeyStore::Open(dir);
      absl::StatusOr<std::string> k =
          ks.ok() ? (*ks)->CreateKey("remote-op", false) : absl::StatusOr<std::string>(ks.status());
      if (k.ok()) {
        rc = ::write(fds[1], k->data(), k->size()) == static_cast<ssize_t>(k->size()) ? 0 : 3;
      } else {
        rc = 4;
      }
    }
    ::close(fds[1]);
    ::_exit(rc);
  }
  ::close(fds[1]);
  std::string key;
  char buf[128];
  ssize_t n;
  while ((n = ::read(fds[0], buf, sizeof(buf))) > 0) key.append(buf, static_cast<size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  ASSERT_EQ(key.size(), 47u);

  clock.Advance(1.0);
  absl::StatusOr<KeyInfo> a = server->Authenticate(key);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->operator_id, "remote-op");
}

TEST(KeyStoreTest, ConcurrentCreationFromTwoInstances) {
  const std::string dir = ScratchDir("concurrent");
  constexpr int kPerThread = 40;
  std::vector<std::string> keys[2];
  std::string errors[2];
  std::atomic<int> ready{0};
  auto worker = [&](int t) {
    ready.fetch_add(1);
    while (ready.load() < 2) {
    }
    // Each thread opens its own store at the same moment (schema creation races too).
    absl::StatusOr<std::unique_ptr<KeyStore>> ks = KeyStore::Open(dir);
    if (!ks.ok()) {
      errors[t] = ks.status().ToString();
      return;
    }
    for (int i = 0; i < kPerThread; ++i) {
      absl::StatusOr<std::string> k = (*ks)->CreateKey("op-" + std::to_string(t), t == 1);
      if (!k.ok()) {
        errors[t] = k.status().ToString();
        return;
      }
      keys[t].push_back(*k);
    }
  };
  std::thread a(worker, 0), b(worker, 1);
  a.join();
  b.join();
  EXPECT_EQ(errors[0], "");
  EXPECT_EQ(errors[1], "");
  ASSERT_EQ(keys[0].size(), static_cast<size_t>(kPerThread));
  ASSERT_EQ(keys[1].size(), static_cast<size_t>(kPerThread));

  auto ks = OpenOrDie(dir);
  ASSERT_NE(ks, nullptr);
  for (int t = 0; t < 2; ++t) {
    for (const std::string& k : keys[t]) {
      absl::StatusOr<KeyInfo> info = ks->Authenticate(k);
      ASSERT_TRUE(info.ok()) << info.status();
      EXPECT_EQ(info->operator_id, "op-" + std::to_string(t));
      EXPECT_EQ(info->admin, t == 1);
    }
  }
  absl::StatusOr<std::vector<KeyRecord>> all = ks->ListKeys();
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 2u * kPerThread);
}

TEST(KeyStoreTest, ConcurrentAuthenticateAndCreate) {
  auto ks = OpenOrDie(ScratchDir("concurrent_auth"));
  ASSERT_NE(ks, nullptr);
  absl::StatusOr<std::string> k = ks->CreateKey("op", false);
  ASSERT_TRUE(k.ok());
  std::atomic<bool> stop{false};
  std::atomic<int> failures{0};
  std::vector<std::thread> readers;
  for (int t = 0; t < 3; ++t) {
    readers.emplace_back([&] {
      while (!stop.load()) {
        if (!ks->Authenticate(*k).ok()) failures.fetch_add(1);
      }
    });
  }
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(ks->CreateKey("other", false).ok());
  stop.store(true);
  for (auto& t : readers) t.join();
  EXPECT_EQ(failures.load(), 0);
}

TEST(KeyStoreTest, BadOperatorIdsAreRejected) {
  auto ks = OpenOrDie(ScratchDir("bad_operator"));
  ASSERT_NE(ks, nullptr);
  for (const std::string& bad :
       {std::string(""), std::string("Ops"), std::string("1ops"), std::string("-ops"),
        std::string("ops-"), std::string("ops_team"), std::string("ops team"),
        std::string("ops.team"), std::string("opé"), std::string(64, 'a'), std::string("ops\n"),
        std::string("a\0b", 3)}) {
    absl::StatusOr<std::string> k = ks->CreateKey(bad, false);
    ASSERT_FALSE(k.ok()) << "accepted \"" << bad << "\"";
    EXPECT_EQ(k.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(k.status().message(), HasSubstr("operator id"));
    EXPECT_EQ(ValidateOperatorId(bad).code(), absl::StatusCode::kInvalidArgument);
  }
  for (const std::string& good : {std::string("a"), std::string("ops"), std::string("ops-2"),
                                  std::string("a1"), std::string("x-y-z"), std::string(63, 'a')}) {
    EXPECT_TRUE(ValidateOperatorId(good).ok()) << good;
    EXPECT_TRUE(ks->CreateKey(good, false).ok()) << good;
  }
  absl::StatusOr<std::vector<KeyRecord>> all = ks->ListKeys();
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 6u);  // none of the bad ones were stored
}

TEST(KeyStoreTest, EmptyAndGarbageKeysAreUnauthenticatedWithoutTheDatabase) {
  FakeClock clock;
  KeyStoreOptions o;
  o.clock_s = clock.fn();
  auto ks = OpenOrDie(ScratchDir("garbage"), o);
  ASSERT_NE(ks, nullptr);
  absl::StatusOr<std::string> good = ks->CreateKey("op", false);
  ASSERT_TRUE(good.ok());
  clock.Advance(10);  // any well-formed key would now trigger a refresh check

  const std::string secret = good->substr(4);
  const std::vector<std::string> garbage = {
      "",
      "hhk_",
      "hhk",
      secret,                               // no prefix
      "HHK_" + secret,                      // wrong prefix
      "hhx_" + secret,                      // wrong prefix
      *good + "A",                          // too long
      good->substr(0, 46),                  // too short
      "hhk_" + secret.substr(0, 42) + "=",  // padding is not base64url
      "hhk_" + secret.substr(0, 42) + "+",  // base64 (not url) alphabet
      "hhk_" + secret.substr(0, 42) + "/",  //
      "hhk_" + secret.substr(0, 21) + " " + secret.substr(22),
      std::string("hhk_") + std::string(42, 'A') + '\0',
      "Bearer " + *good,
  };
  for (const std::string& g : garbage) {
    absl::StatusOr<KeyInfo> r = ks->Authenticate(g);
    ASSERT_FALSE(r.ok()) << g.size();
    EXPECT_EQ(r.status().code(), absl::StatusCode::kUnauthenticated);
    // Error messages never echo the key.
    if (g.size() > 8) {
      EXPECT_EQ(std::string(r.status().message()).find(g.substr(4, 8)), std::string::npos);
    }
  }
  EXPECT_EQ(ks->auth_db_queries(), 0) << "malformed keys must not reach the database";
  EXPECT_THAT(std::string(ks->Authenticate("").status().message()), HasSubstr("missing"));

  // A well-formed unknown key is Unauthenticated too.
  absl::StatusOr<KeyInfo> unknown = ks->Authenticate("hhk_" + std::string(43, 'Q'));
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_TRUE(ks->Authenticate(*good).ok());
}

TEST(KeyStoreTest, SprayingUnknownKeysQueriesTheDatabaseAtMostOncePerInterval) {
  FakeClock clock;
  KeyStoreOptions o;
  o.refresh_interval_s = 2.0;
  o.clock_s = clock.fn();
  auto ks = OpenOrDie(ScratchDir("spray"), o);
  ASSERT_NE(ks, nullptr);
  clock.Advance(5);
  for (int i = 0; i < 5000; ++i) {
    std::string k = "hhk_" + std::string(43, 'a');
    const std::string n = std::to_string(i);
    k.replace(k.size() - n.size(), n.size(), n);
    ASSERT_EQ(ks->Authenticate(k).status().code(), absl::StatusCode::kUnauthenticated);
  }
  EXPECT_EQ(ks->auth_db_queries(), 1);
  clock.Advance(1.5);
  ASSERT_FALSE(ks->Authenticate("hhk_" + std::string(43, 'b')).ok());
  EXPECT_EQ(ks->auth_db_queries(), 1);
  clock.Advance(0.5);
  ASSERT_FALSE(ks->Authenticate("hhk_" + std::string(43, 'b')).ok());
  EXPECT_EQ(ks->auth_db_queries(), 2);
}

TEST(KeyStoreTest, RevocationIsHonouredWithinTheRefreshInterval) {
  const std::string dir = ScratchDir("revoke");
  FakeClock clock;
  KeyStoreOptions o;
  o.refresh_interval_s = 1.0;
  o.clock_s = clock.fn();
  auto server = OpenOrDie(dir, o);
  ASSERT_NE(server, nullptr);
  auto admin_tool = OpenOrDie(dir);
  ASSERT_NE(admin_tool, nullptr);

  absl::StatusOr<std::string> k = admin_tool->CreateKey("op", false);
  absl::StatusOr<std::string> other = admin_tool->CreateKey("op", false);
  ASSERT_TRUE(k.ok() && other.ok());
  clock.Advance(1.0);
  absl::StatusOr<KeyInfo> info = server->Authenticate(*k);
  ASSERT_TRUE(info.ok()) << info.status();

  // Revoked by another connection: seen by calls starting >= refresh_interval_s later.
  ASSERT_TRUE(admin_tool->Revoke(info->key_id).ok());
  EXPECT_TRUE(admin_tool->Revoke(info->key_id).ok());  // idempotent
  EXPECT_EQ(admin_tool->Authenticate(*k).status().code(), absl::StatusCode::kUnauthenticated)
      << "the revoking store must see its own change at once";
  clock.Advance(1.0);
  EXPECT_EQ(server->Authenticate(*k).status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_TRUE(server->Authenticate(*other).ok()) << "only the revoked key is affected";

  // Revoked through the same store: immediately.
  absl::StatusOr<KeyInfo> other_info = server->Authenticate(*other);
  ASSERT_TRUE(other_info.ok());
  ASSERT_TRUE(server->Revoke(other_info->key_id).ok());
  EXPECT_EQ(server->Authenticate(*other).status().code(), absl::StatusCode::kUnauthenticated);

  EXPECT_EQ(server->Revoke("nosuchid").code(), absl::StatusCode::kNotFound);

  absl::StatusOr<std::vector<KeyRecord>> list = server->ListKeys("op");
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->size(), 2u);
  EXPECT_TRUE((*list)[0].revoked);
  EXPECT_TRUE((*list)[1].revoked);
  EXPECT_GT((*list)[0].created_unix_s, 1.6e9);

  // Revocation persists.
  server.reset();
  auto reopened = OpenOrDie(dir);
  ASSERT_NE(reopened, nullptr);
  EXPECT_EQ(reopened->Authenticate(*k).status().code(), absl::StatusCode::kUnauthenticated);
}

TEST(KeyStoreTest, ListKeysFiltersByOperator) {
  auto ks = OpenOrDie(ScratchDir("list"));
  ASSERT_NE(ks, nullptr);
  ASSERT_TRUE(ks->CreateKey("alpha", true).ok());
  ASSERT_TRUE(ks->CreateKey("beta", false).ok());
  ASSERT_TRUE(ks->CreateKey("beta", false).ok());
  absl::StatusOr<std::vector<KeyRecord>> beta = ks->ListKeys("beta");
  ASSERT_TRUE(beta.ok());
  ASSERT_EQ(beta->size(), 2u);
  for (const KeyRecord& r : *beta) {
    EXPECT_EQ(r.operator_id, "beta");
    EXPECT_FALSE(r.admin);
    EXPECT_EQ(r.key_id.size(), 8u);
  }
  absl::StatusOr<std::vector<KeyRecord>> alpha = ks->ListKeys("alpha");
  ASSERT_TRUE(alpha.ok());
  ASSERT_EQ(alpha->size(), 1u);
  EXPECT_TRUE((*alpha)[0].admin);
}

}  // namespace
}  // namespace hh::auth
