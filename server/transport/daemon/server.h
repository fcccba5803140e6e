// Daemon: hitchhiked's process-level wiring. Starts the transports first (they answer
// UNAVAILABLE / health 503 while loading), opens the Backend (which loads the stored
// snapshots), then flips to SERVING; runs the inbox watcher and the daily schedule; drains on
// Shutdown().
//
// Contract:
// - GET /v1/health: 200 {"status":"SERVING"} once the snapshots are loaded, 503
//   {"status":"NOT_SERVING"} before and while draining. grpc.health.v1 reports the same.
// - GET / (and the dashboard's files, dashboard.h): the operator dashboard, unless
//   no_dashboard; a bad dashboard_tile_url stops the start with INVALID_ARGUMENT.
// - GET /metrics: Prometheus text (requests, latencies, solves, snapshot age, queue depth).
// - Shutdown(): health goes NOT_SERVING, new requests are refused, in-flight ones get up to
//   drain_timeout_s to finish, background work stops; running solves are cancelled and rerun at
//   the next start.
#ifndef HITCHHIKE_SERVER_TRANSPORT_DAEMON_SERVER_H_
#define HITCHHIKE_SERVER_TRANSPORT_DAEMON_SERVER_H_

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "absl/status/status.h"
#include "grpcpp/grpcpp.h"
#include "server/serving/api.h"
#include "server/serving/auth/key_store.h"
#include "server/serving/auth/rate_limit.h"
#include "server/serving/backend.h"
#include "server/serving/metrics/metrics.h"
#include "server/serving/pipeline.h"
#include "server/transport/daemon/grpc_services.h"
#include "server/transport/rest/http_server.h"
#include "server/transport/rest/router.h"
#include "server/transport/rest/worker_pool.h"

namespace hh::daemon {

struct DaemonOptions {
  serving::BackendOptions backend;
  serving::ApiLimits limits;
  auth::RateLimiterConfig rates;
  std::string grpc_listen = "127.0.0.1:50051";
  std::string http_listen = "127.0.0.1:8080";
  // REST front end (rest::HttpServerOptions): handler workers, event-loop threads, deadlines and
  // admission limits. Connections cost no thread, so http_threads only bounds blocking handlers.
  int http_threads = 16;
  int http_io_threads = 2;  // One per core of the 2-core target machine.
  int http_max_queued = 1024;
  double http_header_timeout_s = 10;
  double http_body_timeout_s = 60;
  double http_write_timeout_s = 10;
  double http_keep_alive_timeout_s = 5;
  int http_keep_alive_max_requests = 100;
  int http_max_connections = 16384;
  int http_max_connections_per_ip = 1024;
  int http_max_connections_per_key = 512;
  int http_max_in_flight_per_key = 16;  // Beyond: the key's further connections are parked.
  // gRPC calls run on their own fair worker pool (rest/worker_pool.h), not on gRPC's threads.
  int grpc_threads = 16;
  int grpc_max_queued = 1024;        // All keys; beyond: UNAVAILABLE.
  int grpc_max_queued_per_key = 64;  // Beyond: RESOURCE_EXHAUSTED.
  int grpc_inline_per_key = 2;       // Calls of a key at once run on gRPC\'s thread (no hand-off).
  // Workers of each pool (REST, gRPC) one key may occupy at once; -1: three quarters.
  int max_workers_per_key = -1;
  size_t max_request_bytes = 64u << 20;
  std::string tls_cert, tls_key;
  // "HH:MM" UTC for the daily recompute; empty = none.
  std::string daily_at;
  double inbox_poll_s = 2;
  // An inbox file must be quiet (unmodified) this long before it is read: scp writes in place
  // under the final name and a slow link can stall it for seconds (rsync's dot-temp names and
  // ".part" names are deferred whatever their age). docs/data.md gives the same 10 s.
  double inbox_min_age_s = 10;
  double drain_timeout_s = 25;
  // REST: CORS for this origin ("*" or one exact origin; empty = off) and the dashboard at /
  // (dashboard.h) with its optional base-map tile URL.
  std::string cors_origin;
  bool no_dashboard = false;
  std::string dashboard_tile_url;
};

class Daemon {
 public:
  explicit Daemon(DaemonOptions options);
  ~Daemon();

  absl::Status Start();
  void Shutdown();
  int grpc_port() const { return grpc_port_; }
  int http_port() const { return http_ ? http_->port() : 0; }

 private:
  void BackgroundLoop();
  rest::RestResponse Health() const;

  DaemonOptions options_;
  metrics::Registry metrics_;
  std::unique_ptr<auth::KeyStore> keys_;
  std::unique_ptr<auth::RateLimiter> limiter_;
  std::unique_ptr<serving::Backend> backend_;
  std::unique_ptr<serving::Api> api_;
  std::unique_ptr<serving::Pipeline> pipeline_;
  std::atomic<serving::Pipeline*> ready_{nullptr};
  std::atomic<bool> draining_{false};
  rest::Router router_;
  std::unique_ptr<rest::HttpServer> http_;
  std::unique_ptr<rest::WorkerPool> grpc_pool_;  // Outlives grpc_ (declared before it).
  std::unique_ptr<GrpcServices> grpc_services_;
  std::unique_ptr<grpc::Server> grpc_;
  int grpc_port_ = 0;
  std::thread background_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
};

}  // namespace hh::daemon

#endif  // HITCHHIKE_SERVER_TRANSPORT_DAEMON_SERVER_H_
