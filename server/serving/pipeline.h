// Pipeline: what every request goes through, whichever transport carried it:
// authenticate the bearer key -> take one of the key's in-flight slots -> rate-limit the key ->
// run the Api method -> count it.
//
// Contract:
// - `authorization` is the raw header/metadata value; it must be "Bearer <key>". A missing,
//   empty or unknown key gives UNAUTHENTICATED before any work is done.
// - Rate classes: ReportPosition and GetHeadingSchedule are vessel polls (their own quota),
//   ImportForecast is admin, everything else is a query. A denial is RESOURCE_EXHAUSTED with
//   RetryInfo (rest/errors.h), which REST turns into 429 + Retry-After.
// - Concurrency budget (RateLimiterConfig::max_in_flight): a key with that many calls in
//   flight gets RESOURCE_EXHAUSTED with RetryInfo (in_flight_retry_after_s) and ErrorInfo
//   reason TOO_MANY_CALLS_IN_FLIGHT, before any rate token or work is spent; other keys are
//   unaffected. The slot is held until the method returns.
// - Errors leave bounded (errors.h BoundForClients): no message or ErrorInfo value grows with
//   the request.
// - Metrics (no vessel or key ids in labels): hh_requests_total{transport,method,code} (calls
//   through Call, and the ones a transport refused before, CountRefused),
//   hh_request_duration_seconds{transport,method} (Call only). Resolved series are cached
//   lock-free.
#ifndef HITCHHIKE_SERVER_SERVING_PIPELINE_H_
#define HITCHHIKE_SERVER_SERVING_PIPELINE_H_

#include <array>
#include <atomic>
#include <memory>
#include <string>
#include <unordered_map>

#include "absl/status/status.h"
#include "google/protobuf/message.h"
#include "server/serving/api.h"
#include "server/serving/auth/key_store.h"
#include "server/serving/auth/rate_limit.h"
#include "server/serving/metrics/metrics.h"

namespace hh::serving {

enum class Transport { kGrpc = 0, kHttp = 1 };

class Pipeline {
 public:
  Pipeline(Api* api, auth::KeyStore* keys, auth::RateLimiter* limiter, metrics::Registry* registry,
           std::function<double()> now, double request_deadline_s = 10);

  absl::Status Call(Transport transport, const std::string& full_method,
                    std::string_view authorization, const google::protobuf::Message& request,
                    google::protobuf::Message* response);

  // Counts a call that a transport refused before it reached Call (a full worker pool, a
  // duplicate authorization) in hh_requests_total with `code`, under its method ("unknown" for
  // a method the Api does not have, e.g. "" for a path no route matches). Thread-safe.
  void CountRefused(Transport transport, const std::string& full_method, absl::StatusCode code);

 private:
  struct MethodSeries {
    std::string short_name;
    auth::RateClass rate_class = auth::RateClass::kQuery;
    std::array<std::array<std::atomic<metrics::Counter*>, 17>, 2> counts{};
    std::array<metrics::Histogram*, 2> latency{};
  };
  absl::StatusOr<Caller> Authenticate(std::string_view authorization);
  metrics::Counter& CountFor(MethodSeries& m, Transport t, absl::StatusCode code);

  Api* api_;
  auth::KeyStore* keys_;
  auth::RateLimiter* limiter_;
  std::function<double()> now_;
  double request_deadline_s_;
  metrics::CounterFamily* requests_ = nullptr;
  metrics::HistogramFamily* durations_ = nullptr;
  std::unordered_map<std::string, std::unique_ptr<MethodSeries>> methods_;
  MethodSeries unknown_;
};

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_PIPELINE_H_
