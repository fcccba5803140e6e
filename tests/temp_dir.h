// Scratch directories for tests, unique per test AND per process. ctest runs every test of a
// binary as its own process, in parallel, and two build trees (a CI clone and a developer tree,
// the Release and ASan builds) may run the same test at the same moment; a fixed name under one
// temp dir would let them delete or read each other's files.
//
// The base is TEST_TMPDIR (tests/CMakeLists.txt sets one per build tree) or /tmp.
// - TestTempDir(): <base>/hh_<Suite>_<Test>_<pid>, this test's own directory: created empty on
//   the first call within a test, removed when the test passes (kept when it fails, for
//   inspection). Outside a test body (e.g. a static set up once per process) it is
//   SharedTempDir("") instead.
// - FreshTestDir(name): TestTempDir()/name, emptied and created (for a test that needs several).
// - SharedTempDir(name): <base>/hh_<program>_<pid>_shared/name, created (not emptied), for data
//   built once per process and used by several tests; removed when the program ends with every
//   test passed.
#ifndef HITCHHIKE_TESTS_TEMP_DIR_H_
#define HITCHHIKE_TESTS_TEMP_DIR_H_

#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>

namespace hh::test {
namespace temp_dir_internal {

inline std::filesystem::path Base() {
  const char* env = std::getenv("TEST_TMPDIR");
  return std::filesystem::path(env != nullptr && *env != '\0' ? env : "/tmp");
}

inline std::string Sanitize(std::string s) {
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-') c = '_';
  }
  return s;
}

inline std::string ProgramName() {
  std::ifstream comm("/proc/self/comm");
  std::string name;
  std::getline(comm, name);
  return Sanitize(name.empty() ? "test" : name);
}

// Removes the directories when a test passes / when the program ends with every test passed.
class Registry : public ::testing::EmptyTestEventListener {
 public:
  static Registry& Get() {
    static Registry* r = [] {
      auto* reg = new Registry;
      // gtest owns the listener from here on.
      ::testing::UnitTest::GetInstance()->listeners().Append(reg);
      return reg;
    }();
    return *r;
  }

  std::filesystem::path ForCurrentTest() {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    if (info == nullptr) return Shared();
    std::lock_guard<std::mutex> l(mu_);
    const std::string id = std::string(info->test_suite_name()) + "." + info->name();
    if (id != test_id_ || test_dir_.empty()) {
      test_id_ = id;
      test_dir_ =
          Base() / ("hh_" + Sanitize(std::string(info->test_suite_name()) + "_" + info->name()) +
                    "_" + std::to_string(getpid()));
      std::error_code ec;
      std::filesystem::remove_all(test_dir_, ec);
      std::filesystem::create_directories(test_dir_, ec);
      EXPECT_FALSE(ec) << "cannot create " << test_dir_ << ": " << ec.message();
    }
    return test_dir_;
  }

  std::filesystem::path Shared() {
    std::lock_guard<std::mutex> l(mu_);
    if (shared_dir_.empty()) {
      shared_dir_ = Base() / ("hh_" + ProgramName() + "_" + std::to_string(getpid()) + "_shared");
      std::error_code ec;
      std::filesystem::remove_all(shared_dir_, ec);
      std::filesystem::create_directories(shared_dir_, ec);
    }
    return shared_dir_;
  }

  void OnTestEnd(const ::testing::TestInfo& info) override {
    std::lock_guard<std::mutex> l(mu_);
    if (!test_dir_.empty() && info.result() != nullptr && info.result()->Passed()) {
      std::error_code ec;
      std::filesystem::remove_all(test_dir_, ec);
    }
    test_dir_.clear();
    test_id_.clear();
  }

  void OnTestProgramEnd(const ::testing::UnitTest& unit) override {
    std::lock_guard<std::mutex> l(mu_);
    if (!shared_dir_.empty() && unit.Passed()) {
      std::error_code ec;
      std::filesystem::remove_all(shared_dir_, ec);
    }
  }

 private:
  std::mutex mu_;
  std::string test_id_;
  std::filesystem::path test_dir_, shared_dir_;
};

}  // namespace temp_dir_internal

inline std::string TestTempDir() {
  return temp_dir_internal::Registry::Get().ForCurrentTest().string();
}

inline std::string FreshTestDir(const std::string& name) {
  const std::filesystem::path p = temp_dir_internal::Registry::Get().ForCurrentTest() / name;
  std::error_code ec;
  std::filesystem::remove_all(p, ec);
  std::filesystem::create_directories(p, ec);
  EXPECT_FALSE(ec) << "cannot create " << p << ": " << ec.message();
  return p.string();
}

inline std::string SharedTempDir(const std::string& name) {
  const std::filesystem::path p = temp_dir_internal::Registry::Get().Shared() / name;
  std::error_code ec;
  std::filesystem::create_directories(p, ec);
  EXPECT_FALSE(ec) << "cannot create " << p << ": " << ec.message();
  return p.string();
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_TEMP_DIR_H_
