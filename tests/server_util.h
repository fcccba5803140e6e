// Running the `hitchhiked` daemon from tests: fork/exec with a scratch data dir, wait for its
// ports file, kill it; plus small REST (cpp-httplib) and gRPC client helpers.
#ifndef HITCHHIKE_TESTS_SERVER_UTIL_H_
#define HITCHHIKE_TESTS_SERVER_UTIL_H_

#include <fcntl.h>
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "cli_util.h"

namespace hh::test {

inline std::string DaemonBinary() { return absl::StrCat(HH_BINARY_DIR, "/bin/hitchhiked"); }

// One hitchhiked process. Start() returns false (with `error` set to the log) when the ports
// file does not appear within the timeout or the process dies first.
class ServerProcess {
 public:
  ServerProcess() = default;
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;
  ~ServerProcess() {
    if (pid_ > 0) {
      Kill(SIGKILL);
      Wait();
    }
  }

  bool Start(const std::string& data_dir, const std::string& log_path,
             const std::vector<std::string>& extra_args, std::string* error,
             double timeout_s = 30) {
    data_dir_ = data_dir;
    log_path_ = log_path;
    const std::string ports = absl::StrCat(data_dir, "/ports");
    std::error_code ec;
    std::filesystem::remove(ports, ec);
    std::vector<std::string> args = {DaemonBinary(),  "--data-dir",   data_dir,
                                     "--grpc-listen", "127.0.0.1:0",  "--http-listen",
                                     "127.0.0.1:0",   "--ports-file", ports};
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t pid = fork();
    if (pid < 0) {
      *error = "fork failed";
      return false;
    }
    if (pid == 0) {
      const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) {
        dup2(fd, 2);
        dup2(fd, 1);
        ::close(fd);
      }
      const int null_fd = ::open("/dev/null", O_RDONLY);
      if (null_fd >= 0) dup2(null_fd, 0);
      execv(argv[0], argv.data());
      _exit(127);
    }
    pid_ = pid;
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      std::ifstream in(ports);
      int g = 0, h = 0;
      if (in >> g >> h && g > 0 && h > 0) {
        grpc_port_ = g;
        http_port_ = h;
        return true;
      }
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        *error = absl::StrCat("hitchhiked exited early (status ", status, "); log:\n",
                              ReadWhole(log_path));
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    *error = absl::StrCat("no ports file after ", timeout_s, " s; log:\n", ReadWhole(log_path));
    return false;
  }

  void Kill(int sig) {
    if (pid_ > 0) ::kill(pid_, sig);
  }

  // Waits for the process; returns the raw waitpid status (-1 when not running).
  int Wait() {
    if (pid_ <= 0) return -1;
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    return status;
  }

  int grpc_port() const { return grpc_port_; }
  int http_port() const { return http_port_; }
  std::string grpc_target() const { return absl::StrCat("127.0.0.1:", grpc_port_); }
  std::string Log() const { return ReadWhole(log_path_); }

 private:
  pid_t pid_ = -1;
  int grpc_port_ = 0, http_port_ = 0;
  std::string data_dir_, log_path_;
};

// ---- REST ----

struct RestResult {
  int status = 0;  // 0: transport error
  std::string body;
  httplib::Headers headers;
};

inline RestResult RestCall(int port, const std::string& method, const std::string& path,
                           const std::string& key, const std::string& body = "",
                           bool send_auth = true) {
  httplib::Client cli("127.0.0.1", port);
  cli.set_connection_timeout(10);
  cli.set_read_timeout(30);
  httplib::Headers h;
  if (send_auth) h.emplace("authorization", absl::StrCat("Bearer ", key));
  httplib::Result r = method == "GET"      ? cli.Get(path, h)
                      : method == "DELETE" ? cli.Delete(path, h)
                      : method == "PATCH"  ? cli.Patch(path, h, body, "application/json")
                                           : cli.Post(path, h, body, "application/json");
  RestResult out;
  if (!r) {
    out.body = absl::StrCat("transport error ", static_cast<int>(r.error()));
    return out;
  }
  out.status = r->status;
  out.body = r->body;
  out.headers = r->headers;
  return out;
}

// Parses a JSON body into a proto message (unknown fields ignored).
template <typename M>
inline bool ParseJson(const std::string& json, M* out) {
  google::protobuf::util::JsonParseOptions opts;
  opts.ignore_unknown_fields = true;
  return google::protobuf::util::JsonStringToMessage(json, out, opts).ok();
}

// The "status" string of an AIP-193 error body ("" if none).
inline std::string ErrorStatus(const std::string& body) {
  google::protobuf::Struct s;
  if (!ParseJson(body, &s)) return "";
  auto it = s.fields().find("error");
  if (it == s.fields().end() || !it->second.has_struct_value()) return "";
  const auto& f = it->second.struct_value().fields();
  auto st = f.find("status");
  return st == f.end() ? "" : st->second.string_value();
}

inline std::string ErrorMessage(const std::string& body) {
  google::protobuf::Struct s;
  if (!ParseJson(body, &s)) return "";
  auto it = s.fields().find("error");
  if (it == s.fields().end() || !it->second.has_struct_value()) return "";
  const auto& f = it->second.struct_value().fields();
  auto m = f.find("message");
  return m == f.end() ? "" : m->second.string_value();
}

// ---- gRPC ----

inline std::shared_ptr<grpc::Channel> MakeChannel(const std::string& target) {
  return grpc::CreateChannel(target, grpc::InsecureChannelCredentials());
}

inline void PrepareContext(grpc::ClientContext* ctx, const std::string& key,
                           double deadline_s = 30) {
  ctx->AddMetadata("authorization", absl::StrCat("Bearer ", key));
  ctx->set_deadline(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(static_cast<int64_t>(deadline_s * 1000)));
}

// A test with a data dir D, API keys for the operators "acme" (admin) and "other", and a
// ServerProcess slot. Rest() calls the running server's REST port.
class ServerFixture : public CliFixture {
 protected:
  void SetUp() override {
    CliFixture::SetUp();
    if (HasFatalFailure()) return;
    ASSERT_TRUE(std::filesystem::exists(DaemonBinary())) << DaemonBinary();
    data_ = Path("D");
    acme_ = MakeKey("acme", true);
    other_ = MakeKey("other", false);
    ASSERT_FALSE(acme_.empty());
    ASSERT_FALSE(other_.empty());
  }

  std::string MakeKey(const std::string& op, bool admin) {
    std::vector<std::string> args = {"admin", "create-key", "--data-dir", data_, "--operator", op};
    if (admin) args.push_back("--admin");
    std::vector<std::string> lines = NonEmptyLines(RunOk(args).out);
    return lines.size() == 1 ? lines[0] : "";
  }

  RestResult Rest(const std::string& method, const std::string& path, const std::string& key,
                  const std::string& body = "") {
    return RestCall(server_->http_port(), method, path, key, body);
  }

  std::string data_, acme_, other_;
  std::unique_ptr<ServerProcess> server_;
};

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_SERVER_UTIL_H_
