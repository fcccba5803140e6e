// Closed-loop gRPC load generator for PlanningService.ComputeHeading (issue 4).
//
// Keeps `--concurrency` calls outstanding on an async CompletionQueue; each completion
// immediately issues the next call on the same slot. Calls are spread round-robin over
// `--channels` channels. After `--warmup-s` seconds of unrecorded load it records per-call
// latency (steady_clock) for `--duration-s` seconds and prints one line:
//   concurrency=C channels=K qps=Q p50_ms=.. p90_ms=.. p99_ms=.. max_ms=.. calls=N errors=E
// Errors are all non-OK statuses; the first few distinct ones are reported on stderr.
// `--interval-ms` paces each polling thread: it waits that long after a completion before
// issuing the next call (meant for --concurrency 1: a light, sequential client such as the
// victim of scripts/bench_server.sh's flooder-plus-victim section). Latency excludes the wait.

#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "CLI/CLI.hpp"
#include "absl/time/time.h"
#include "hitchhike/v1/planning.grpc.pb.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Call {
  grpc::ClientContext context;
  hitchhike::v1::ComputeHeadingRequest request;
  hitchhike::v1::HeadingAnswer answer;
  grpc::Status status;
  std::unique_ptr<grpc::ClientAsyncResponseReader<hitchhike::v1::HeadingAnswer>> reader;
  Clock::time_point start;
};

struct Options {
  std::string server = "127.0.0.1:50051";
  std::string api_key;
  std::string mission;
  double lon = 0.0;
  double lat = 0.0;
  std::string time;
  int concurrency = 16;
  double duration_s = 10.0;
  double warmup_s = 2.0;
  int channels = 1;
  int threads = 1;
  double jitter_deg = 0.01;
  double interval_ms = 0;
};

// Shared between the polling threads.
struct State {
  std::atomic<bool> recording{false};
  std::atomic<bool> stopping{false};
  std::mutex mu;
  std::vector<double> latencies_ms;            // guarded by mu
  int64_t errors = 0;                          // guarded by mu
  std::map<std::string, int64_t> error_kinds;  // guarded by mu
};

double Percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  size_t index = static_cast<size_t>(q * static_cast<double>(sorted.size() - 1) + 0.5);
  return sorted[std::min(index, sorted.size() - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  CLI::App app{"ComputeHeading gRPC load generator"};
  app.add_option("--server", opt.server, "host:port of the gRPC listener");
  app.add_option("--api-key", opt.api_key, "API key (sent as 'authorization: Bearer KEY')")
      ->required();
  app.add_option("--mission", opt.mission, "mission name, operators/{op}/missions/{m}")->required();
  app.add_option("--lon", opt.lon, "query longitude, degrees")->required();
  app.add_option("--lat", opt.lat, "query latitude, degrees")->required();
  app.add_option("--time", opt.time, "query time, RFC 3339")->required();
  app.add_option("--concurrency", opt.concurrency, "outstanding calls")->check(CLI::PositiveNumber);
  app.add_option("--duration-s", opt.duration_s, "measured seconds")->check(CLI::PositiveNumber);
  app.add_option("--warmup-s", opt.warmup_s, "unmeasured warm-up seconds");
  app.add_option("--channels", opt.channels, "channels to spread calls over")
      ->check(CLI::PositiveNumber);
  app.add_option("--threads", opt.threads, "completion-queue polling threads (1 or 2)")
      ->check(CLI::Range(1, 2));
  app.add_option("--jitter-deg", opt.jitter_deg, "max random offset of the query point, degrees");
  app.add_option("--interval-ms", opt.interval_ms,
                 "wait this long after each completion before the next call (pacing)");
  CLI11_PARSE(app, argc, argv);

  absl::Time query_time;
  std::string parse_error;
  if (!absl::ParseTime(absl::RFC3339_full, opt.time, &query_time, &parse_error)) {
    std::fprintf(stderr, "bad --time '%s': %s\n", opt.time.c_str(), parse_error.c_str());
    return 2;
  }
  const int64_t query_seconds = absl::ToUnixSeconds(query_time);
  const int32_t query_nanos = static_cast<int32_t>(
      absl::ToInt64Nanoseconds(query_time - absl::FromUnixSeconds(query_seconds)));

  std::vector<std::unique_ptr<hitchhike::v1::PlanningService::Stub>> stubs;
  for (int i = 0; i < opt.channels; ++i) {
    grpc::ChannelArguments args;
    // Distinct channel args keep gRPC from sharing one subchannel (one TCP connection).
    args.SetInt("hitchhike.load_gen.channel", i);
    stubs.push_back(hitchhike::v1::PlanningService::NewStub(
        grpc::CreateCustomChannel(opt.server, grpc::InsecureChannelCredentials(), args)));
  }

  const std::string bearer = "Bearer " + opt.api_key;
  std::vector<std::unique_ptr<grpc::CompletionQueue>> queues;
  for (int i = 0; i < opt.threads; ++i) queues.push_back(std::make_unique<grpc::CompletionQueue>());

  State state;
  std::atomic<int64_t> next_channel{0};

  // Starts a new call on `queue`; the Call is its own tag and is deleted on completion.
  auto issue = [&](grpc::CompletionQueue* queue, std::mt19937_64& rng) {
    auto* call = new Call();
    std::uniform_real_distribution<double> jitter(-opt.jitter_deg, opt.jitter_deg);
    call->request.set_mission(opt.mission);
    call->request.mutable_position()->set_lon_deg(opt.lon + jitter(rng));
    call->request.mutable_position()->set_lat_deg(opt.lat + jitter(rng));
    call->request.mutable_time()->set_seconds(query_seconds);
    call->request.mutable_time()->set_nanos(query_nanos);
    call->context.AddMetadata("authorization", bearer);
    auto& stub = stubs[static_cast<size_t>(next_channel.fetch_add(1) % opt.channels)];
    call->start = Clock::now();
    call->reader = stub->AsyncComputeHeading(&call->context, call->request, queue);
    call->reader->Finish(&call->answer, &call->status, call);
  };

  std::vector<std::thread> pollers;
  std::atomic<int> outstanding{opt.concurrency};
  for (int t = 0; t < opt.threads; ++t) {
    pollers.emplace_back([&, t] {
      std::mt19937_64 rng(0x5eed + static_cast<uint64_t>(t));
      grpc::CompletionQueue* queue = queues[static_cast<size_t>(t)].get();
      for (int i = t; i < opt.concurrency; i += opt.threads) {
        issue(queue, rng);
      }
      std::vector<double> local;
      local.reserve(1 << 20);
      int64_t local_errors = 0;
      std::map<std::string, int64_t> local_kinds;
      void* tag = nullptr;
      bool ok = false;
      while (queue->Next(&tag, &ok)) {
        std::unique_ptr<Call> call(static_cast<Call*>(tag));
        const double ms =
            std::chrono::duration<double, std::milli>(Clock::now() - call->start).count();
        if (state.recording.load(std::memory_order_relaxed)) {
          local.push_back(ms);
          if (!ok || !call->status.ok()) {
            ++local_errors;
            std::string kind =
                std::to_string(call->status.error_code()) + " " + call->status.error_message();
            if (local_kinds.size() < 8 || local_kinds.count(kind) > 0) ++local_kinds[kind];
          }
        }
        if (state.stopping.load(std::memory_order_relaxed)) {
          if (outstanding.fetch_sub(1) == 1) {
            for (auto& q : queues) q->Shutdown();
          }
          continue;
        }
        if (opt.interval_ms > 0) {
          std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(opt.interval_ms));
        }
        issue(queue, rng);
      }
      std::lock_guard<std::mutex> lock(state.mu);
      state.latencies_ms.insert(state.latencies_ms.end(), local.begin(), local.end());
      state.errors += local_errors;
      for (const auto& [kind, n] : local_kinds) state.error_kinds[kind] += n;
    });
  }

  std::this_thread::sleep_for(std::chrono::duration<double>(opt.warmup_s));
  const Clock::time_point begin = Clock::now();
  state.recording = true;
  std::this_thread::sleep_for(std::chrono::duration<double>(opt.duration_s));
  state.recording = false;
  const Clock::time_point end = Clock::now();
  state.stopping = true;
  for (auto& poller : pollers) poller.join();

  std::vector<double>& lat = state.latencies_ms;
  std::sort(lat.begin(), lat.end());
  const double seconds = std::chrono::duration<double>(end - begin).count();
  std::printf(
      "concurrency=%d channels=%d threads=%d qps=%.0f p50_ms=%.3f p90_ms=%.3f p99_ms=%.3f "
      "max_ms=%.3f calls=%zu errors=%lld\n",
      opt.concurrency, opt.channels, opt.threads, static_cast<double>(lat.size()) / seconds,
      Percentile(lat, 0.50), Percentile(lat, 0.90), Percentile(lat, 0.99),
      lat.empty() ? 0.0 : lat.back(), lat.size(), static_cast<long long>(state.errors));
  for (const auto& [kind, n] : state.error_kinds) {
    std::fprintf(stderr, "  error %s: %lld\n", kind.c_str(), static_cast<long long>(n));
  }
  return 0;
}
