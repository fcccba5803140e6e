// Running the `hitchhike` binary from tests, as external scripts do: argv, exit code, stdout and
// stderr captured separately, crashes (signals) told apart from exit codes.
#ifndef HITCHHIKE_TESTS_CLI_UTIL_H_
#define HITCHHIKE_TESTS_CLI_UTIL_H_

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace hh::test {

// One literal, not `std::string + const char*`: GCC 12's -Warray-bounds misfires on the inlined
// operator+ (a known false positive) once the test PCH changes what gets inlined.
inline std::string Binary() { return HH_BINARY_DIR "/bin/hitchhike"; }

// ---- Running the binary ----

struct RunResult {
  bool exited = false;  // false: killed by a signal (a crash)
  int exit_code = -1;
  int signal = 0;
  std::string out, err;
  std::string command;
};

inline std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

inline std::string ReadWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::vector<std::string> NonEmptyLines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  }
  return lines;
}

// Runs `binary args...` with stdin from /dev/null; stdout/stderr go through files in scratch_dir.
inline RunResult RunCommand(const std::string& binary, const std::vector<std::string>& args,
                            const std::string& scratch_dir) {
  RunResult r;
  const std::string out = scratch_dir + "/stdout.txt", err = scratch_dir + "/stderr.txt";
  std::string cmd = "exec " + ShellQuote(binary);
  for (const std::string& a : args) cmd.append(" ").append(ShellQuote(a));
  r.command = cmd;
  cmd.append(" >").append(ShellQuote(out));
  cmd.append(" 2>").append(ShellQuote(err));
  cmd.append(" </dev/null");
  const int status = std::system(cmd.c_str());
  if (status != -1 && WIFEXITED(status)) {
    r.exited = true;
    r.exit_code = WEXITSTATUS(status);
  } else if (status != -1 && WIFSIGNALED(status)) {
    r.signal = WTERMSIG(status);
  }
  r.out = ReadWhole(out);
  r.err = ReadWhole(err);
  return r;
}

// A test with its own scratch directory (kept when the test fails) and the binary at hand.
class CliFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::exists(Binary()))
        << "the hitchhike binary is missing at " << Binary()
        << ": build the whole tree (ninja -C build) before running ctest";
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    for (char& c : name) {
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    }
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("hh_cli_" + name + "_" + std::to_string(getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    if (!HasFailure()) std::filesystem::remove_all(dir_, ec);
  }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  RunResult Run(const std::vector<std::string>& args) {
    return RunCommand(Binary(), args, dir_.string());
  }

  // Runs and requires exit code 0.
  RunResult RunOk(const std::vector<std::string>& args) {
    RunResult r = Run(args);
    EXPECT_TRUE(r.exited && r.exit_code == 0)
        << r.command << "\nexit " << r.exit_code << " signal " << r.signal << "\nstdout: " << r.out
        << "\nstderr: " << r.err;
    return r;
  }

  std::filesystem::path dir_;
};

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_CLI_UTIL_H_
