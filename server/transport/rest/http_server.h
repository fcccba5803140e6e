// HttpServer: the REST front end, an httplib server (HTTP, or HTTPS when a certificate and key
// are given) that hands every request to a Router.
//
// Contract:
// - Raw handlers (exact method + raw path, e.g. GET /metrics) are tried first, then the Router.
//   HEAD is routed as GET (httplib drops the body). Every error response, including the ones
//   httplib produces itself (malformed requests, 413 for bodies over max_request_body_bytes), has
//   an AIP-193 JSON body; exceptions from handlers become 500 with an AIP-193 body and never
//   escape into httplib.
// - The observer, when set, is called once per request on the worker thread, after the response
//   is built, with the route ("<METHOD> <template>", "<METHOD> <raw path>" for raw handlers, or
//   "unmatched"), the HTTP status and the handling time in seconds. Requests httplib rejects
//   before any handler runs (e.g. 413 by Content-Length) report "unmatched" with duration 0.
// - Configure (AddRawHandler, SetObserver) before Start; Start binds (port 0 = ephemeral; port()
//   then reports the bound one) and serves on a background thread with worker_threads workers.
// - Shutdown (idempotent; also run by the destructor) closes the listening socket and returns
//   once every worker has finished: httplib's stop() makes the accept loop exit, then its thread
//   pool drains the queued connections and joins the workers, so a request in flight completes
//   and its response is written. A worker idling on a keep-alive connection only notices the
//   stop after keep_alive_timeout_s (it may still serve one more request on that connection in
//   that window), so Shutdown can take up to that long; a slow client can hold it for up to
//   read_timeout_s per request.
// Limitations of httplib 0.11.4: only GET/HEAD/POST/PUT/PATCH/DELETE/OPTIONS reach handlers
// (custom HTTP verbs get 400); request URIs are limited to 8192 bytes; bodies sent as
// application/x-www-form-urlencoded are capped at 8192 bytes (413), so clients should send
// Content-Type: application/json.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_HTTP_SERVER_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_HTTP_SERVER_H_

#include <atomic>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/status.h"
#include "server/transport/rest/router.h"

namespace httplib {
class Server;
}  // namespace httplib

namespace hh::rest {

struct HttpServerOptions {
  std::string host = "127.0.0.1";
  int port = 0;  // 0: an ephemeral port, see HttpServer::port().
  int worker_threads = 8;
  int listen_backlog = 128;                 // Pending connections the kernel queues before accept.
  size_t max_request_body_bytes = 1 << 20;  // Larger bodies get 413.
  double read_timeout_s = 10;
  double write_timeout_s = 10;
  bool keep_alive = true;
  int keep_alive_max_count = 100;  // Requests per connection.
  int keep_alive_timeout_s = 2;    // Idle time before a kept-alive connection is closed.
  // Both set: HTTPS with these PEM files; both empty: plain HTTP.
  std::string tls_cert_path;
  std::string tls_key_path;
};

using RawHandler = std::function<RestResponse(const RestRequest&)>;
using RequestObserver =
    std::function<void(const std::string& route, int http_status, double duration_s)>;

class HttpServer {
 public:
  // `router` must outlive the server and must not change after Start.
  HttpServer(HttpServerOptions options, const Router* router);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  void AddRawHandler(std::string method, std::string exact_path, RawHandler handler);
  void SetObserver(RequestObserver observer);

  // InvalidArgument for bad options or unreadable TLS files, Unavailable when the address cannot
  // be bound, FailedPrecondition when already started.
  absl::Status Start();
  int port() const { return port_; }
  void Shutdown();

  // The request as the Router sees it (exposed for tests and raw handlers).
  RestResponse HandleForTest(const RestRequest& request, std::string* route) const;

 private:
  RestResponse Dispatch(const RestRequest& request, std::string* route) const;

  HttpServerOptions options_;
  const Router* router_;
  std::map<std::string, RawHandler> raw_handlers_;  // Key: "<METHOD> <path>".
  RequestObserver observer_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  std::atomic<bool> listen_returned_{false};
  int port_ = -1;
};

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_HTTP_SERVER_H_
