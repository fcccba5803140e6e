#include "server/transport/daemon/server.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/util/json_util.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/health_check_service_interface.h"
#include "hitchhike/v1/common.pb.h"
#include "hitchhike/v1/forecast.grpc.pb.h"
#include "hitchhike/v1/map.grpc.pb.h"
#include "hitchhike/v1/mission.grpc.pb.h"
#include "hitchhike/v1/operations.grpc.pb.h"
#include "hitchhike/v1/planning.grpc.pb.h"
#include "hitchhike/v1/session.grpc.pb.h"
#include "hitchhike/v1/vessel.grpc.pb.h"
#include "hitchhike/v1/zone.grpc.pb.h"
#include "server/transport/daemon/dashboard.h"
#include "server/transport/daemon/log.h"
#include "storage/fs_util.h"

namespace hh::daemon {
namespace {

double NowS() { return absl::ToDoubleSeconds(absl::Now() - absl::UnixEpoch()); }

absl::StatusOr<std::pair<std::string, int>> SplitHostPort(const std::string& addr,
                                                          const char* flag) {
  const size_t colon = addr.rfind(':');
  int port = -1;
  if (colon == std::string::npos || !absl::SimpleAtoi(addr.substr(colon + 1), &port) || port < 0 ||
      port > 65535) {
    return absl::InvalidArgumentError(absl::StrCat(flag, " must be HOST:PORT, got \"", addr, "\""));
  }
  std::string host = addr.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  return std::make_pair(host, port);
}

// Seconds from `now` to the next HH:MM UTC.
absl::StatusOr<double> SecondsUntilDaily(const std::string& hhmm, double now) {
  std::vector<std::string> p = absl::StrSplit(hhmm, ':');
  int h = -1, m = -1;
  if (p.size() != 2 || !absl::SimpleAtoi(p[0], &h) || !absl::SimpleAtoi(p[1], &m) || h < 0 ||
      h > 23 || m < 0 || m > 59) {
    return absl::InvalidArgumentError("--daily-at must be HH:MM (UTC), got \"" + hhmm + "\"");
  }
  const double day = 86400, at = h * 3600.0 + m * 60.0;
  const double today = std::floor(now / day) * day;
  double next = today + at;
  if (next <= now) next += day;
  return next - now;
}

}  // namespace

Daemon::Daemon(DaemonOptions options) : options_(std::move(options)) {}

Daemon::~Daemon() { Shutdown(); }

rest::RestResponse Daemon::Health() const {
  hitchhike::v1::HealthStatus h;
  const bool serving = ready_.load() != nullptr && !draining_.load();
  h.set_status(serving ? "SERVING" : "NOT_SERVING");
  rest::RestResponse r;
  r.status = serving ? 200 : 503;
  (void)google::protobuf::util::MessageToJsonString(h, &r.body);
  return r;
}

absl::Status Daemon::Start() {
  if (!options_.daily_at.empty()) {
    if (auto s = SecondsUntilDaily(options_.daily_at, NowS()); !s.ok()) return s.status();
  }
  auto grpc_addr = SplitHostPort(options_.grpc_listen, "--grpc-listen");
  if (!grpc_addr.ok()) return grpc_addr.status();
  auto http_addr = SplitHostPort(options_.http_listen, "--http-listen");
  if (!http_addr.ok()) return http_addr.status();
  if (absl::Status s = storage::MakeDir(options_.backend.data_dir); !s.ok()) return s;
  auto keys = auth::KeyStore::Open(options_.backend.data_dir);
  if (!keys.ok()) return keys.status();
  keys_ = *std::move(keys);
  limiter_ = std::make_unique<auth::RateLimiter>(options_.rates);

  // REST routes come from the google.api.http annotations of every service.
  const auto* pool = google::protobuf::DescriptorPool::generated_pool();
  for (const char* svc :
       {"hitchhike.v1.ForecastService", "hitchhike.v1.MissionService", "hitchhike.v1.VesselService",
        "hitchhike.v1.PlanningService", "hitchhike.v1.OperationsService",
        "hitchhike.v1.ZoneService", "hitchhike.v1.MapService", "hitchhike.v1.SessionService"}) {
    const google::protobuf::ServiceDescriptor* sd = pool->FindServiceByName(svc);
    if (sd == nullptr) return absl::InternalError(absl::StrCat("service ", svc, " not linked"));
    absl::Status s = router_.AddServiceMethods(
        sd, [this](const google::protobuf::MethodDescriptor* md) -> rest::Handler {
          const std::string full = absl::StrCat("/", md->service()->full_name(), "/", md->name());
          return [this, full](const rest::RestRequest& http, const google::protobuf::Message& req,
                              google::protobuf::Message* resp) -> absl::Status {
            serving::Pipeline* p = ready_.load(std::memory_order_acquire);
            if (p == nullptr || draining_.load()) {
              return absl::UnavailableError("the server is not serving (loading or draining)");
            }
            std::string_view auth;
            for (const auto& [k, v] : http.headers) {
              if (k == "authorization") auth = v;
            }
            return p->Call(serving::Transport::kHttp, full, auth, req, resp);
          };
        });
    if (!s.ok()) return s;
  }
  rest::HttpServerOptions ho;
  ho.host = http_addr->first;
  ho.port = http_addr->second;
  ho.worker_threads = options_.http_threads;
  ho.io_threads = options_.http_io_threads;
  ho.max_queued_requests = options_.http_max_queued;
  ho.header_timeout_s = options_.http_header_timeout_s;
  ho.read_timeout_s = options_.http_body_timeout_s;
  ho.write_timeout_s = options_.http_write_timeout_s;
  ho.keep_alive_timeout_s = options_.http_keep_alive_timeout_s;
  ho.keep_alive_max_count = options_.http_keep_alive_max_requests;
  ho.max_connections = options_.http_max_connections;
  ho.max_connections_per_ip = options_.http_max_connections_per_ip;
  ho.max_connections_per_key = options_.http_max_connections_per_key;
  ho.max_in_flight_per_key = options_.http_max_in_flight_per_key;
  ho.max_workers_per_key = options_.max_workers_per_key;
  ho.max_request_body_bytes = options_.max_request_bytes;
  ho.tls_cert_path = options_.tls_cert;
  ho.tls_key_path = options_.tls_key;
  ho.cors_origin = options_.cors_origin;
  http_ = std::make_unique<rest::HttpServer>(ho, &router_);
  if (!options_.no_dashboard) {
    if (absl::Status s = AddDashboard(http_.get(), {.tile_url = options_.dashboard_tile_url});
        !s.ok()) {
      return s;
    }
  }
  // Health reads two atomics: answered on the event loop, so it never waits for a worker.
  http_->AddRawHandler(
      "GET", "/v1/health", [this](const rest::RestRequest&) { return Health(); },
      rest::RawHandlerMode::kOnLoop);
  http_->AddRawHandler("GET", "/metrics", [this](const rest::RestRequest&) {
    rest::RestResponse r;
    r.content_type = std::string(metrics::kContentType);
    r.body = metrics_.Render();
    return r;
  });
  // Requests the REST worker pool refused never reach the Pipeline; they are counted all the same.
  http_->SetRefusalObserver([this](const std::string& full_method, int http_status) {
    if (serving::Pipeline* p = ready_.load(std::memory_order_acquire)) {
      p->CountRefused(serving::Transport::kHttp, full_method,
                      http_status == 429 ? absl::StatusCode::kResourceExhausted
                                         : absl::StatusCode::kUnavailable);
    }
  });
  if (absl::Status s = http_->Start(); !s.ok()) return s;

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  std::shared_ptr<grpc::ServerCredentials> creds = grpc::InsecureServerCredentials();
  if (!options_.tls_cert.empty()) {
    auto read = [](const std::string& path, std::string* out) {
      FILE* f = std::fopen(path.c_str(), "rb");
      if (f == nullptr) return false;
      char buf[4096];
      size_t n;
      while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out->append(buf, n);
      std::fclose(f);
      return true;
    };
    grpc::SslServerCredentialsOptions::PemKeyCertPair pair;
    if (!read(options_.tls_cert, &pair.cert_chain) || !read(options_.tls_key, &pair.private_key)) {
      return absl::InvalidArgumentError("cannot read --tls-cert / --tls-key");
    }
    grpc::SslServerCredentialsOptions so;
    so.pem_key_cert_pairs.push_back(pair);
    creds = grpc::SslServerCredentials(so);
  }
  builder.AddListeningPort(options_.grpc_listen, creds, &grpc_port_);
  builder.SetMaxReceiveMessageSize(static_cast<int>(options_.max_request_bytes));
  builder.SetMaxSendMessageSize(512 << 20);
  grpc_pool_ = std::make_unique<rest::WorkerPool>(rest::WorkerPoolOptions{
      .threads = std::max(1, options_.grpc_threads),
      .max_queued = static_cast<size_t>(std::max(0, options_.grpc_max_queued)),
      .max_queued_per_key = static_cast<size_t>(std::max(0, options_.grpc_max_queued_per_key)),
      .max_running_per_key =
          rest::WorkersPerKey(options_.max_workers_per_key, std::max(1, options_.grpc_threads))});
  grpc_services_ =
      std::make_unique<GrpcServices>(&ready_, grpc_pool_.get(), options_.grpc_inline_per_key);
  grpc_services_->RegisterOn(builder);
  grpc_ = builder.BuildAndStart();
  if (grpc_ == nullptr || grpc_port_ == 0) {
    return absl::UnavailableError("cannot listen on --grpc-listen " + options_.grpc_listen);
  }
  grpc_->GetHealthCheckService()->SetServingStatus(false);
  Log("info", "listening", {{"grpc_port", double(grpc_port_)}, {"http_port", double(http_port())}});

  auto solve_hist = metrics_.AddHistogram(
      "hh_job_duration_seconds", "wall time of finished solve and import jobs",
      {0.1, 0.25, 0.5, 1, 2.5, 5, 10, 25, 60, 150, 300, 900}, {"kind", "result"});
  metrics::HistogramFamily* hist = solve_hist.ok() ? *solve_hist : nullptr;
  options_.backend.on_job = [hist](const serving::JobInfo& j, const std::string& kind) {
    const char* state = j.state == serving::JobState::kQueued      ? "queued"
                        : j.state == serving::JobState::kRunning   ? "running"
                        : j.state == serving::JobState::kSucceeded ? "succeeded"
                        : j.state == serving::JobState::kFailed    ? "failed"
                                                                   : "cancelled";
    Log(j.state == serving::JobState::kFailed ? "error" : "info", kind,
        {{"operation", j.id}, {"key", j.key}, {"state", std::string(state)}, {"error", j.error}});
    if (hist != nullptr && j.end_unix_s > 0 && j.start_unix_s > 0) {
      hist->WithLabels({kind, state}).Observe(j.end_unix_s - j.start_unix_s);
    }
  };
  auto backend = serving::Backend::Open(options_.backend);
  if (!backend.ok()) return backend.status();
  backend_ = *std::move(backend);
  api_ = std::make_unique<serving::Api>(backend_.get(), options_.limits);
  pipeline_ =
      std::make_unique<serving::Pipeline>(api_.get(), keys_.get(), limiter_.get(), &metrics_, NowS);
  serving::Backend* b = backend_.get();
  if (auto g = metrics_.AddCallbackGauge("hh_snapshot_age_seconds",
                                         "age of the newest published value function");
      g.ok()) {
    (*g)->WithLabels({}).Set([b] {
      double newest = 0;
      for (const auto& mv : b->snapshot()->values) {
        newest = std::max(newest, mv->computed_unix_s);
      }
      return newest > 0 ? NowS() - newest : 0.0;
    });
  }
  if (auto g = metrics_.AddCallbackGauge("hh_solve_queue_depth", "solve jobs waiting"); g.ok()) {
    (*g)->WithLabels({}).Set([b] { return static_cast<double>(b->queue_depth()); });
  }
  if (auto g = metrics_.AddCallbackGauge("hh_solves_running", "solve jobs running"); g.ok()) {
    (*g)->WithLabels({}).Set([b] { return static_cast<double>(b->running_jobs()); });
  }
  if (auto g = metrics_.AddCallbackGauge("hh_whatif_queue_depth", "what-if operations waiting");
      g.ok()) {
    (*g)->WithLabels({}).Set([b] { return static_cast<double>(b->whatif()->queue_depth()); });
  }
  if (auto g = metrics_.AddCallbackGauge("hh_whatifs_running", "what-if operations running");
      g.ok()) {
    (*g)->WithLabels({}).Set([b] { return static_cast<double>(b->whatif()->running()); });
  }
  if (auto g = metrics_.AddCallbackGauge("hh_last_solve_duration_seconds",
                                         "wall time of the last finished solve");
      g.ok()) {
    (*g)->WithLabels({}).Set([b] {
      double last;
      int64_t ok, failed;
      b->SolveStats(&last, &ok, &failed);
      return last;
    });
  }
  if (auto g = metrics_.AddCallbackGauge("hh_published_missions",
                                         "missions with a published value function");
      g.ok()) {
    (*g)->WithLabels({}).Set([b] { return static_cast<double>(b->snapshot()->values.size()); });
  }
  rest::HttpServer* http = http_.get();
  if (auto g = metrics_.AddCallbackGauge("hh_http_parked_connections",
                                         "REST connections parked now: their key has no free "
                                         "in-flight slot, so they are not read");
      g.ok()) {
    (*g)->WithLabels({}).Set([http] { return static_cast<double>(http->Stats().parked_now); });
  }
  if (auto g = metrics_.AddCallbackGauge("hh_http_parks",
                                         "times a REST connection was parked, since the start");
      g.ok()) {
    (*g)->WithLabels({}).Set([http] { return static_cast<double>(http->Stats().parked_total); });
  }
  if (auto g = metrics_.AddCallbackGauge(
          "hh_http_reads_over_budget",
          "kept-alive REST requests read while their key had no free in-flight slot, since the "
          "start (the backpressure keeps it at 0)");
      g.ok()) {
    (*g)->WithLabels({}).Set(
        [http] { return static_cast<double>(http->Stats().reads_over_budget); });
  }
  ready_.store(pipeline_.get(), std::memory_order_release);
  grpc_->GetHealthCheckService()->SetServingStatus(true);
  Log("info", "serving",
      {{"missions_loaded", double(backend_->snapshot()->values.size())},
       {"data_dir", options_.backend.data_dir}});
  background_ = std::thread([this] { BackgroundLoop(); });
  return absl::OkStatus();
}

void Daemon::BackgroundLoop() {
  double next_inbox = 0;
  double next_daily = 0;
  if (!options_.daily_at.empty())
    next_daily = NowS() + *SecondsUntilDaily(options_.daily_at, NowS());
  std::unique_lock<std::mutex> l(mu_);
  while (!stop_) {
    const double now = NowS();
    if (now >= next_inbox) {
      l.unlock();
      if (absl::Status s = backend_->PollInbox(options_.inbox_min_age_s); !s.ok()) {
        Log("error", "inbox", {{"error", std::string(s.message())}});
      }
      l.lock();
      next_inbox = NowS() + options_.inbox_poll_s;
    }
    if (next_daily > 0 && now >= next_daily) {
      l.unlock();
      Log("info", "daily recompute");
      backend_->ScheduleAll("daily", /*force=*/true);
      l.lock();
      next_daily = NowS() + *SecondsUntilDaily(options_.daily_at, NowS());
    }
    cv_.wait_for(l, std::chrono::milliseconds(200));
  }
}

void Daemon::Shutdown() {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (stop_) return;
    stop_ = true;
  }
  cv_.notify_all();
  draining_.store(true);
  if (grpc_) {
    grpc_->GetHealthCheckService()->SetServingStatus(false);
    const auto deadline =
        std::chrono::system_clock::now() +
        std::chrono::milliseconds(static_cast<int64_t>(options_.drain_timeout_s * 1000));
    grpc_->Shutdown(deadline);
  }
  if (http_) http_->Shutdown();
  if (background_.joinable()) background_.join();
  if (backend_) backend_->Shutdown();
  if (grpc_) grpc_->Wait();
  if (grpc_pool_) grpc_pool_->Stop();
  Log("info", "stopped");
}

}  // namespace hh::daemon
