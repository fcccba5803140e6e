#include "server/serving/pipeline.h"

#include <chrono>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "server/serving/errors.h"

namespace hh::serving {
namespace {

const std::vector<double>& LatencyBuckets() {
  static const std::vector<double> b = {25e-6,  50e-6, 100e-6, 250e-6, 500e-6, 1e-3,
                                        2.5e-3, 5e-3,  10e-3,  25e-3,  50e-3,  0.1,
                                        0.25,   0.5,   1,      2.5,    5,      10};
  return b;
}

const char* TransportName(Transport t) { return t == Transport::kGrpc ? "grpc" : "http"; }

}  // namespace

Pipeline::Pipeline(Api* api, auth::KeyStore* keys, auth::RateLimiter* limiter,
                   metrics::Registry* registry, std::function<double()> now,
                   double request_deadline_s)
    : api_(api),
      keys_(keys),
      limiter_(limiter),
      now_(std::move(now)),
      request_deadline_s_(request_deadline_s) {
  auto req = registry->AddCounter("hh_requests_total", "API requests by transport, method and code",
                                  {"transport", "method", "code"});
  auto dur =
      registry->AddHistogram("hh_request_duration_seconds", "API request latency inside the server",
                             LatencyBuckets(), {"transport", "method"});
  requests_ = req.ok() ? *req : nullptr;
  durations_ = dur.ok() ? *dur : nullptr;
  unknown_.short_name = "unknown";
  for (const std::string& name : api_->MethodNames()) {
    auto m = std::make_unique<MethodSeries>();
    m->short_name = name.substr(name.rfind('/') + 1);
    if (m->short_name == "ReportPosition" || m->short_name == "GetHeadingSchedule") {
      m->rate_class = auth::RateClass::kVesselPoll;
    } else if (m->short_name == "ImportForecast") {
      m->rate_class = auth::RateClass::kAdmin;
    }
    for (Transport t : {Transport::kGrpc, Transport::kHttp}) {
      if (durations_) {
        m->latency[static_cast<int>(t)] =
            &durations_->WithLabels({TransportName(t), m->short_name});
      }
    }
    methods_[name] = std::move(m);
  }
}

metrics::Counter& Pipeline::CountFor(MethodSeries& m, Transport t, absl::StatusCode code) {
  const int c = std::clamp(static_cast<int>(code), 0, 16);
  std::atomic<metrics::Counter*>& slot = m.counts[static_cast<int>(t)][c];
  metrics::Counter* p = slot.load(std::memory_order_acquire);
  if (p == nullptr) {
    p = &requests_->WithLabels({TransportName(t), m.short_name, CodeName(code)});
    slot.store(p, std::memory_order_release);
  }
  return *p;
}

void Pipeline::CountRefused(Transport transport, const std::string& full_method,
                            absl::StatusCode code) {
  if (requests_ == nullptr) return;
  auto it = methods_.find(full_method);
  CountFor(it == methods_.end() ? unknown_ : *it->second, transport, code).Inc();
}

absl::StatusOr<Caller> Pipeline::Authenticate(std::string_view authorization) {
  std::string_view key = authorization;
  if (key.empty()) {
    return absl::UnauthenticatedError(
        "missing API key: send the header authorization: Bearer <key>");
  }
  if (key.size() < 7 || !absl::EqualsIgnoreCase(absl::string_view(key.data(), 7), "bearer ")) {
    return absl::UnauthenticatedError("the authorization value must be \"Bearer <key>\"");
  }
  key.remove_prefix(7);
  auto info = keys_->Authenticate(key);
  if (!info.ok()) return info.status();
  return Caller{info->key_id, info->operator_id, info->admin};
}

absl::Status Pipeline::Call(Transport transport, const std::string& full_method,
                            std::string_view authorization,
                            const google::protobuf::Message& request,
                            google::protobuf::Message* response) {
  const auto t0 = std::chrono::steady_clock::now();
  auto it = methods_.find(full_method);
  MethodSeries& series = it == methods_.end() ? unknown_ : *it->second;
  absl::Status status = [&]() -> absl::Status {
    const Api::Method* method = api_->Find(full_method);
    if (method == nullptr) return absl::UnimplementedError("unknown method " + full_method);
    auto caller = Authenticate(authorization);
    if (!caller.ok()) return caller.status();
    // The key's concurrency budget first: a denial there costs no rate token.
    const auth::InFlightSlot slot(limiter_, caller->key_id);
    if (!slot.ok()) {
      const double retry_s = limiter_->in_flight_retry_after_s();
      return WithRetryAfter(
          WithErrorInfo(absl::ResourceExhaustedError(
                            absl::StrCat("this key already has ", limiter_->max_in_flight(),
                                         " calls in flight (its concurrency budget); retry after ",
                                         auth::RetryAfterHeaderSeconds(retry_s), " s")),
                        "TOO_MANY_CALLS_IN_FLIGHT",
                        {{"max_in_flight", absl::StrCat(limiter_->max_in_flight())}}),
          retry_s);
    }
    const auth::Decision d = limiter_->Acquire(caller->key_id, series.rate_class, now_());
    if (!d.allowed) {
      return WithRetryAfter(
          absl::ResourceExhaustedError(
              absl::StrCat("rate limit of this key for ", auth::RateClassName(series.rate_class),
                           " requests exceeded; retry after ",
                           auth::RetryAfterHeaderSeconds(d.retry_after_s), " s")),
          d.retry_after_s);
    }
    caller->deadline_unix_s = now_() + request_deadline_s_;
    return (*method)(*caller, request, response);
  }();
  status = BoundForClients(std::move(status));
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (requests_) CountFor(series, transport, status.code()).Inc();
  if (metrics::Histogram* h = series.latency[static_cast<int>(transport)]) h->Observe(dt);
  return status;
}

}  // namespace hh::serving
