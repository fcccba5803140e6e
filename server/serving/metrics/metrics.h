// Metrics: a small thread-safe Prometheus registry that renders text exposition format 0.0.4
// (prometheus-cpp is not packaged in Debian 12).
//
// Contract:
// - Thread safety: every method of Registry, Family<T> and the series types may be called from
//   any thread at any time. Updating a resolved series (Counter::Inc/Add, Gauge::Set/Inc/Dec,
//   Histogram::Observe) is lock-free: relaxed atomics only, no mutex, no allocation.
//   Family::WithLabels takes the family's mutex (and allocates the first time a label set is
//   seen), so on hot paths resolve a series once and keep the reference.
// - Reference stability: families and series are never removed or moved. A Family* and a series
//   reference stay valid for the lifetime of the Registry that created them.
// - Naming: metric names match [a-zA-Z_:][a-zA-Z0-9_:]*; label names match [a-zA-Z_][a-zA-Z0-9_]*,
//   must not start with "__", must be unique within a family, and histograms may not use "le".
//   Counter names end in "_total". Names are unique per registry, including a histogram's
//   <name>_bucket, <name>_sum and <name>_count. Violations make the Add* call return
//   InvalidArgument (AlreadyExists for a taken name); nothing crashes. Put base units in names:
//   hh_rpc_duration_seconds, hh_response_bytes_total (histogram observations are in seconds).
// - Output: Render() returns the text format 0.0.4 (serve with kContentType). Families appear in
//   registration order as "# HELP", "# TYPE", then their series sorted bytewise by label values
//   (in declared label order); a labelled family with no series yet is omitted, an unlabelled one
//   always appears (0 until updated). Label values are escaped (\\ \" \n) and invalid UTF-8 is
//   replaced with U+FFFD; HELP text is escaped (\\ \n). Integral values with magnitude < 2^63
//   print as plain integers (uint64 counters exactly), others as the shortest decimal that
//   round-trips, and the specials as +Inf, -Inf, NaN.
// - Consistency: a scrape reads each atomic once. Under concurrent updates a histogram's buckets
//   are cumulative and its _count always equals its +Inf bucket, but _sum may include or miss
//   observations that are in flight.
// - Callback gauges are evaluated during Render(), on the rendering thread, with no registry
//   lock held (a callback may use the registry); they must be thread-safe and cheap.
#ifndef HITCHHIKE_SERVER_SERVING_METRICS_METRICS_H_
#define HITCHHIKE_SERVER_SERVING_METRICS_METRICS_H_

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"

namespace hh::metrics {

// The Content-Type header value for a Render() response.
inline constexpr absl::string_view kContentType = "text/plain; version=0.0.4; charset=utf-8";

template <typename T>
class Family;

// A monotonic counter. Integer increments go to an exact uint64 (wrapping at 2^64); fractional
// amounts (Add) go to a separate double, and the exported value is their sum.
class alignas(64) Counter {
 public:
  Counter(const Counter&) = delete;
  Counter& operator=(const Counter&) = delete;

  void Inc() { integer_.fetch_add(1, std::memory_order_relaxed); }
  // Negative n is ignored (counters never go down).
  template <std::integral I>
  void Inc(I n) {
    if constexpr (std::is_signed_v<I>) {
      if (n < 0) return;
    }
    integer_.fetch_add(static_cast<std::uint64_t>(n), std::memory_order_relaxed);
  }
  // Adds a non-negative amount (e.g. seconds of CPU); negative values and NaN are ignored.
  void Add(double v) {
    if (v > 0) fraction_.fetch_add(v, std::memory_order_relaxed);
  }

  double Value() const;
  std::uint64_t IntegerValue() const { return integer_.load(std::memory_order_relaxed); }
  double FractionalValue() const { return fraction_.load(std::memory_order_relaxed); }

 private:
  template <typename T>
  friend class Family;
  Counter() = default;

  std::atomic<std::uint64_t> integer_{0};
  std::atomic<double> fraction_{0.0};
};

// A value that goes up and down.
class alignas(64) Gauge {
 public:
  Gauge(const Gauge&) = delete;
  Gauge& operator=(const Gauge&) = delete;

  void Set(double v) { value_.store(v, std::memory_order_relaxed); }
  void Inc(double d = 1.0) { value_.fetch_add(d, std::memory_order_relaxed); }
  void Dec(double d = 1.0) { value_.fetch_sub(d, std::memory_order_relaxed); }
  double Value() const { return value_.load(std::memory_order_relaxed); }

 private:
  template <typename T>
  friend class Family;
  Gauge() = default;

  std::atomic<double> value_{0.0};
};

// A gauge whose value is computed by a callback at scrape time. A series with no callback set is
// not rendered.
class CallbackGauge {
 public:
  CallbackGauge(const CallbackGauge&) = delete;
  CallbackGauge& operator=(const CallbackGauge&) = delete;

  // Replaces the callback; an empty function removes it.
  void Set(std::function<double()> fn);
  // The current callback (null if none); used by Render.
  std::shared_ptr<const std::function<double()>> callback() const;

 private:
  template <typename T>
  friend class Family;
  CallbackGauge() = default;

  mutable std::mutex mu_;
  std::shared_ptr<const std::function<double()>> fn_;
};

// A histogram with fixed bucket upper bounds (inclusive, as Prometheus' "le"). Observations are in
// base units (seconds for durations). NaN goes to the +Inf bucket (and makes _sum NaN).
class Histogram {
 public:
  Histogram(const Histogram&) = delete;
  Histogram& operator=(const Histogram&) = delete;

  void Observe(double v) {
    const std::size_t i = std::isnan(v)
                              ? num_bounds_
                              : static_cast<std::size_t>(
                                    std::lower_bound(bounds_, bounds_ + num_bounds_, v) - bounds_);
    counts_[i].fetch_add(1, std::memory_order_relaxed);
    sum_.fetch_add(v, std::memory_order_relaxed);
  }

  // Finite upper bounds in increasing order (the +Inf bucket is implicit).
  absl::Span<const double> bounds() const { return {bounds_, num_bounds_}; }
  // Cumulative counts, one per bound plus the +Inf bucket (whose value is the total count).
  std::vector<std::uint64_t> CumulativeCounts() const;
  std::uint64_t Count() const;
  double Sum() const { return sum_.load(std::memory_order_relaxed); }

 private:
  template <typename T>
  friend class Family;
  explicit Histogram(absl::Span<const double> bounds);  // bounds outlive the series

  const double* bounds_;
  std::size_t num_bounds_;
  std::unique_ptr<std::atomic<std::uint64_t>[]> counts_;  // per bucket, not cumulative
  std::atomic<double> sum_{0.0};
};

// Observes the time from construction to destruction (steady_clock, seconds) into a histogram.
class ScopedTimer {
 public:
  explicit ScopedTimer(Histogram& histogram)
      : histogram_(&histogram), start_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() {
    if (histogram_ != nullptr) histogram_->Observe(ElapsedSeconds());
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

  double ElapsedSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  // Nothing is observed at destruction.
  void Cancel() { histogram_ = nullptr; }

 private:
  Histogram* histogram_;
  std::chrono::steady_clock::time_point start_;
};

// Internal base of Family<T>; only the registry uses it.
class FamilyBase {
 public:
  virtual ~FamilyBase() = default;
  FamilyBase(const FamilyBase&) = delete;
  FamilyBase& operator=(const FamilyBase&) = delete;

  const std::string& name() const { return name_; }
  const std::vector<std::string>& label_names() const { return label_names_; }

 protected:
  FamilyBase(std::string name, std::string help, std::vector<std::string> label_names)
      : name_(std::move(name)), help_(std::move(help)), label_names_(std::move(label_names)) {}
  // Appends "# HELP", "# TYPE" and the samples to *out (nothing if there are no samples).
  virtual void RenderTo(std::string* out) const = 0;

  const std::string name_;
  const std::string help_;  // unescaped
  const std::vector<std::string> label_names_;

 private:
  friend class Registry;
};

// A metric family: one name, one set of label names, one series per distinct label values.
template <typename T>
class Family final : public FamilyBase {
 public:
  // The series for these label values (one per declared label name, in order), created on first
  // use. Thread-safe; the reference stays valid for the registry's lifetime. A wrong number of
  // values is a programming error: it returns a detached series that is never rendered (use
  // TryWithLabels to get an error instead).
  T& WithLabels(absl::Span<const absl::string_view> values);
  // As WithLabels, but a wrong number of values is InvalidArgument.
  absl::StatusOr<T*> TryWithLabels(absl::Span<const absl::string_view> values);

 private:
  friend class Registry;
  struct Entry {
    std::string labels_text;  // rendered and escaped: a="x",b="y"
    std::unique_ptr<T> series;
  };
  struct KeyLess {
    using is_transparent = void;
    bool operator()(const std::vector<std::string>& a, const std::vector<std::string>& b) const;
    bool operator()(const std::vector<std::string>& a, absl::Span<const absl::string_view> b) const;
    bool operator()(absl::Span<const absl::string_view> a, const std::vector<std::string>& b) const;
  };

  Family(std::string name, std::string help, std::vector<std::string> label_names,
         std::vector<double> bounds);
  T& Resolve(absl::Span<const absl::string_view> values);  // values are valid UTF-8
  std::unique_ptr<T> NewSeries() const;
  void RenderTo(std::string* out) const override;

  const std::vector<double> bounds_;         // histograms only
  const std::vector<std::string> le_texts_;  // histograms only: formatted bounds
  mutable std::mutex mu_;
  std::map<std::vector<std::string>, Entry, KeyLess> series_;
  std::unique_ptr<T> detached_;
};

extern template class Family<Counter>;
extern template class Family<Gauge>;
extern template class Family<CallbackGauge>;
extern template class Family<Histogram>;

using CounterFamily = Family<Counter>;
using GaugeFamily = Family<Gauge>;
using CallbackGaugeFamily = Family<CallbackGauge>;
using HistogramFamily = Family<Histogram>;

// Owns metric families. Usually one per process, owned by the server.
class Registry {
 public:
  Registry();
  ~Registry();
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  // Name must end in "_total".
  absl::StatusOr<CounterFamily*> AddCounter(absl::string_view name, absl::string_view help,
                                            std::vector<std::string> label_names = {});
  absl::StatusOr<GaugeFamily*> AddGauge(absl::string_view name, absl::string_view help,
                                        std::vector<std::string> label_names = {});
  // Exported as TYPE gauge; set each series' callback with WithLabels(...).Set(fn).
  absl::StatusOr<CallbackGaugeFamily*> AddCallbackGauge(absl::string_view name,
                                                        absl::string_view help,
                                                        std::vector<std::string> label_names = {});
  // bucket_bounds: strictly increasing finite upper bounds (a trailing +Inf is accepted and
  // dropped; the +Inf bucket is always exported). May be empty.
  absl::StatusOr<HistogramFamily*> AddHistogram(absl::string_view name, absl::string_view help,
                                                std::vector<double> bucket_bounds,
                                                std::vector<std::string> label_names = {});

  // The exposition text (format 0.0.4) of every family.
  std::string Render() const;

 private:
  // Validates names and reserves the sample names; caller holds mu_.
  absl::Status CheckAndReserve(absl::string_view name, const std::vector<std::string>& label_names,
                               bool histogram);
  template <typename T>
  absl::StatusOr<Family<T>*> Add(absl::string_view name, absl::string_view help,
                                 std::vector<std::string> label_names, std::vector<double> bounds);

  mutable std::mutex mu_;
  std::vector<std::unique_ptr<FamilyBase>> families_;
  std::set<std::string, std::less<>> sample_names_;
};

// Exposed for tests and for other exporters.
bool IsValidMetricName(absl::string_view name);
bool IsValidLabelName(absl::string_view name);
// A sample value as the text format spells it (see the contract above).
std::string FormatValue(double v);

}  // namespace hh::metrics

#endif  // HITCHHIKE_SERVER_SERVING_METRICS_METRICS_H_
