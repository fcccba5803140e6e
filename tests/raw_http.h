// Raw HTTP/1.1 over loopback TCP for the front-end tests (rest_http_server_test,
// server_slow_clients_e2e_test): byte-exact requests that no client library would send (no
// Content-Length, duplicate headers, trickled headers), and a response reader with a deadline.
// POSIX sockets; every function returns a failure value instead of throwing.
#ifndef HITCHHIKE_TESTS_RAW_HTTP_H_
#define HITCHHIKE_TESTS_RAW_HTTP_H_

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>

namespace hh::test {

// A connected socket to 127.0.0.1:port, or -1.
inline int RawConnect(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    ::close(fd);
    return -1;
  }
  int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  return fd;
}

inline bool RawSend(int fd, const std::string& bytes) {
  size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<size_t>(n);
  }
  return true;
}

struct RawResponse {
  int status = 0;  // 0: no complete status line before the deadline or EOF.
  std::string head, body;
  bool closed = false;  // The server closed the connection.
};

// Reads one response: the head, then Content-Length bytes of body (none for 1xx, 204 and 304;
// until EOF or the deadline without a Content-Length).
inline RawResponse RawRead(int fd, double timeout_s) {
  RawResponse out;
  std::string data;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  size_t head_end = std::string::npos;
  size_t want = std::string::npos;
  for (;;) {
    if (head_end == std::string::npos) {
      head_end = data.find("\r\n\r\n");
      if (head_end != std::string::npos) {
        out.head = data.substr(0, head_end);
        if (out.head.size() > 12 && out.head.compare(0, 5, "HTTP/") == 0) {
          out.status = std::atoi(out.head.c_str() + 9);
        }
        std::string lower;
        for (char c : out.head) lower.push_back(static_cast<char>(std::tolower(c)));
        const size_t cl = lower.find("\r\ncontent-length:");
        if (cl != std::string::npos) want = std::strtoul(out.head.c_str() + cl + 17, nullptr, 10);
        if (out.status / 100 == 1 || out.status == 204 || out.status == 304) want = 0;
      }
    }
    if (head_end != std::string::npos && want != std::string::npos &&
        data.size() >= head_end + 4 + want) {
      out.body = data.substr(head_end + 4, want);
      return out;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    if (left <= 0) break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left)) <= 0) break;
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
    if (n <= 0) {
      out.closed = true;
      break;
    }
    data.append(buf, static_cast<size_t>(n));
  }
  if (head_end != std::string::npos) out.body = data.substr(head_end + 4);
  return out;
}

// One request on a fresh connection; the response (status 0 on failure).
inline RawResponse RawRoundTrip(int port, const std::string& request, double timeout_s = 10) {
  const int fd = RawConnect(port);
  if (fd < 0) return {};
  RawResponse r = RawSend(fd, request) ? RawRead(fd, timeout_s) : RawResponse{};
  ::close(fd);
  return r;
}

// Raises this process's open-file soft limit to its hard limit (tests holding 1000+ sockets).
inline void RaiseFdLimit() {
  rlimit rl{};
  if (::getrlimit(RLIMIT_NOFILE, &rl) == 0 && rl.rlim_cur < rl.rlim_max) {
    rl.rlim_cur = rl.rlim_max;
    ::setrlimit(RLIMIT_NOFILE, &rl);
  }
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_RAW_HTTP_H_
