// HttpServer: the REST front end, an event-driven HTTP/1.1 server on Boost.Beast/Asio (HTTP, or
// HTTPS when a certificate and key are given) that hands every request to a Router.
//
// Contract:
// - Connections live on io_threads event-loop threads (epoll): an idle or slow connection costs
//   memory (a few KiB; more under TLS), never a thread. Handlers run on a bounded pool of
//   worker_threads (they may block); at most max_queued_requests wait for a worker, beyond that
//   a request gets 503 UNAVAILABLE with Retry-After. On plain HTTP the worker also sends the
//   response when the socket takes it whole (the loop writes what is left, and all of it under
//   TLS), so a request wakes one other thread, not two. Raw handlers added with kOnLoop (cheap and
//   non-blocking, e.g. GET /v1/health) are answered on the event loop itself, so they are served
//   even when every worker is busy.
// - Fair sharing between keys (Authorization values): the requests waiting for a worker are
//   queued per key and served round-robin over the keys (worker_pool.h), and one key's requests
//   occupy at most max_workers_per_key workers at once (default: all but a quarter), so a
//   flooding key's backlog never sits ahead of another key's request and cannot hold every
//   worker, however slow its calls are. One key's requests waiting for a worker are at most
//   half of max_queued_requests (beyond: 429 TOO_MANY_REQUESTS_IN_FLIGHT), so one key can never
//   fill the queue and get another key's request a 503.
// - Deadlines cover whole phases, not single reads: header_timeout_s from the start of a request
//   to the end of its header (on a fresh connection, from the accept), read_timeout_s for the
//   whole body, write_timeout_s for the whole response, keep_alive_timeout_s of idleness between
//   two requests. A connection past a deadline is closed. A connection serves at most
//   keep_alive_max_count requests (keep_alive false: one).
// - Limits (0 = none): max_connections in total (503 then close) and max_connections_per_ip (429
//   then close; on HTTPS the connection is just closed), checked at accept;
//   max_connections_per_key connections per Authorization value (429 then close). Request
//   reading rules and their refusals (413 as soon as a Content-Length is too big, 431, duplicate
//   Authorization 400, bodiless POST = empty body): http_request_reader.h.
// - Backpressure (in_flight_budget.h): a request holds one of its key's max_in_flight_per_key
//   slots (the key: the Authorization value, or the client address when there is none) from
//   the arrival of its first bytes on a kept-alive connection (on a new connection: from the end
//   of its header) until its handler returns. A connection whose key has no free slot is parked
//   instead of refused: a kept-alive one before its next request is read (its bytes wait in the
//   socket), a new one with its first request read. A parked connection costs no read, timer or
//   answer; when one of its key's requests ends, the oldest parked connection of that key gets
//   the slot. So a flooding key has at most max_in_flight_per_key connections being read or
//   handled, and a key with nothing in flight is never parked. Handlers on the loop (health)
//   need no slot; health on a parked connection waits with it.
// - Raw handlers (exact method + raw path, e.g. GET /metrics) are tried first, then the Router.
//   HEAD is routed as GET (the body is dropped, Content-Length kept). Every error response has
//   an AIP-193 JSON body; exceptions from handlers become 500 with an AIP-193 body.
// - Conditional GETs: a 200 answer to GET (and HEAD) without an ETag of its own gets a strong
//   ETag of its body (a 64-bit hash, valid for the life of the process); a request whose
//   If-None-Match lists it (or "*") gets 304 with no body. Such a JSON answer of 1 KiB or more is
//   sent gzipped (Content-Encoding: gzip, its ETag suffixed "-gz"; either tag revalidates) when
//   the request accepts gzip (gzip_body.h), with Vary: Accept-Encoding either way. Every answer
//   carries X-Content-Type-Options: nosniff.
// - CORS is off unless cors_origin is set ("*" or one exact origin such as
//   "https://ops.example.org"): then a request whose Origin matches gets
//   Access-Control-Allow-Origin (and Vary: Origin), and a preflight (OPTIONS with
//   Access-Control-Request-Method) is answered 204 with the allowed methods and headers
//   (authorization, content-type, if-none-match). Without it, no CORS header is ever sent and a
//   preflight gets what any OPTIONS gets (405 or 404).
// - The observer, when set, is called once per answered request, after the response is built and
//   before it is sent, with the route ("<METHOD> <template>", "<METHOD> <raw path>" for raw
//   handlers, or "unmatched"), the HTTP status and the handling time in seconds. Requests refused
//   by the reading rules or the limits report "unmatched"; connections refused at accept and
//   requests never completed (deadline, disconnect) report nothing.
// - Configure (AddRawHandler, SetObserver) before Start; Start binds (port 0 = ephemeral; port()
//   then reports the bound one) and serves on background threads.
// - Shutdown (idempotent; also run by the destructor) stops accepting, closes every connection
//   that is not handling a request (idle or half-read ones at once), lets each request in flight
//   finish and its response be written (Connection: close), then joins every thread. It takes as
//   long as the slowest handler in flight plus at most write_timeout_s.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_HTTP_SERVER_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_HTTP_SERVER_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "server/transport/rest/router.h"

namespace hh::rest {

struct HttpServerOptions {
  std::string host = "127.0.0.1";
  int port = 0;  // 0: an ephemeral port, see HttpServer::port().
  int worker_threads = 8;
  int io_threads = 1;                       // Event-loop threads.
  int max_queued_requests = 1024;           // Waiting for a worker; beyond: 503.
  int listen_backlog = 1024;                // Pending connections the kernel queues before accept.
  size_t max_request_body_bytes = 1 << 20;  // Larger bodies get 413.
  size_t max_header_bytes = 16 << 10;       // Request line + fields; larger: 431.
  double header_timeout_s = 10;             // Whole header.
  double read_timeout_s = 60;               // Whole body.
  double write_timeout_s = 10;              // Whole response.
  bool keep_alive = true;
  int keep_alive_max_count = 100;     // Requests per connection.
  double keep_alive_timeout_s = 5;    // Idle time before a kept-alive connection is closed.
  int max_connections = 16384;        // In total.
  int max_connections_per_ip = 1024;  // Per client address.
  int max_connections_per_key = 512;  // Per Authorization header value.
  int max_in_flight_per_key = 16;     // Requests read, queued or handled per key; beyond: parked.
  // Workers one Authorization value may occupy at once; -1: WorkersPerKey's default, 0: no cap.
  int max_workers_per_key = -1;
  // Both set: HTTPS with these PEM files; both empty: plain HTTP.
  std::string tls_cert_path;
  std::string tls_key_path;
  // See "CORS" above; empty: off.
  std::string cors_origin;
};

// The per-key worker cap for max_workers_per_key: < 0 (the default) gives 1 for one worker and
// otherwise worker_threads - max(1, worker_threads / 4) (12 of 16, 1 of 2), so another key
// always has a worker; >= 0 gives the value itself, 0 meaning no cap.
int WorkersPerKey(int max_workers_per_key, int worker_threads);

using RawHandler = std::function<RestResponse(const RestRequest&)>;
using RequestObserver =
    std::function<void(const std::string& route, int http_status, double duration_s)>;
// Called for each request refused before its handler ran because the worker pool would not queue
// it (429 / 503), with the RPC the request was for ("/pkg.Service/Method" from the Router; "" for
// raw handlers and paths no route matches).
using RefusalObserver = std::function<void(const std::string& full_method, int http_status)>;

struct HttpServerStats {
  int64_t parked_total = 0;       // Connections parked so far (InFlightBudget::waited_total).
  int parked_now = 0;             // Connections parked now.
  int64_t reads_over_budget = 0;  // Kept-alive requests read while their key had no free slot.
};

// Where a raw handler runs: on a worker (may block) or on the event loop (must be cheap and never
// block; served even when every worker is busy, and exempt from the per-key in-flight limit).
enum class RawHandlerMode { kWorker, kOnLoop };

class HttpServer {
 public:
  // `router` must outlive the server and must not change after Start.
  HttpServer(HttpServerOptions options, const Router* router);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  void AddRawHandler(std::string method, std::string exact_path, RawHandler handler,
                     RawHandlerMode mode = RawHandlerMode::kWorker);
  void SetObserver(RequestObserver observer);
  void SetRefusalObserver(RefusalObserver observer);

  // InvalidArgument for bad options or unreadable TLS files, Unavailable when the address cannot
  // be bound, FailedPrecondition when already started.
  absl::Status Start();
  int port() const { return port_; }
  void Shutdown();
  HttpServerStats Stats() const;  // Zeros before Start.

  // The request as the Router sees it (exposed for tests and raw handlers).
  RestResponse HandleForTest(const RestRequest& request, std::string* route) const;

  struct Impl;  // The event loop and its connections (http_server.cc).

 private:
  struct Raw {
    RawHandler handler;
    RawHandlerMode mode;
  };
  RestResponse Dispatch(const RestRequest& request, std::string* route) const;
  // Dispatch, plus an AIP-193 body for a raw handler's bare error.
  RestResponse Serve(const RestRequest& request, std::string* route) const;
  bool OnLoop(const RestRequest& request) const;
  void Observe(const std::string& route, int status, double duration_s) const;
  void ObserveRefusal(const std::string& method, const std::string& path, int status) const;

  HttpServerOptions options_;
  const Router* router_;
  std::map<std::string, Raw> raw_handlers_;  // Key: "<METHOD> <path>".
  RequestObserver observer_;
  RefusalObserver refusal_observer_;
  std::unique_ptr<Impl> impl_;
  int port_ = -1;
};

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_HTTP_SERVER_H_
