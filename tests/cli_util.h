// Running the `hitchhike` binary from tests, as external scripts do: argv, exit code, stdout and
// stderr captured separately, crashes (signals) told apart from exit codes.
#ifndef HITCHHIKE_TESTS_CLI_UTIL_H_
#define HITCHHIKE_TESTS_CLI_UTIL_H_

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace hh::test {

inline std::string Binary() { return std::string(HH_BINARY_DIR) + "/server/hitchhike"; }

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

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_CLI_UTIL_H_
