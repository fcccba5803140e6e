#include "server/serving/metrics/metrics.h"

#include <charconv>
#include <limits>
#include <utility>

#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace hh::metrics {
namespace {

bool IsAsciiLetter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool IsAsciiDigit(char c) { return c >= '0' && c <= '9'; }

// Length of the well-formed UTF-8 sequence at s[i] (Unicode Table 3-7), or 0 if ill-formed.
std::size_t Utf8SequenceLength(absl::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  if (c < 0x80) return 1;
  std::size_t len;
  unsigned char lo = 0x80, hi = 0xBF;  // range of the second byte
  if (c >= 0xC2 && c <= 0xDF) {
    len = 2;
  } else if (c == 0xE0) {
    len = 3, lo = 0xA0;
  } else if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) {
    len = 3;
  } else if (c == 0xED) {
    len = 3, hi = 0x9F;  // no surrogates
  } else if (c == 0xF0) {
    len = 4, lo = 0x90;
  } else if (c >= 0xF1 && c <= 0xF3) {
    len = 4;
  } else if (c == 0xF4) {
    len = 4, hi = 0x8F;  // <= U+10FFFF
  } else {
    return 0;
  }
  if (i + len > s.size()) return 0;
  if (byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < len; ++k) {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  }
  return len;
}

bool IsValidUtf8(absl::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t len = Utf8SequenceLength(s, i);
    if (len == 0) return false;
    i += len;
  }
  return true;
}

// Each byte that does not start a well-formed sequence becomes U+FFFD.
std::string SanitizeUtf8(absl::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t len = Utf8SequenceLength(s, i);
    if (len == 0) {
      out.append("\xEF\xBF\xBD");
      ++i;
    } else {
      out.append(s.data() + i, len);
      i += len;
    }
  }
  return out;
}

// Text-format escaping: backslash and newline always; double quotes only in label values
// (HELP text keeps them).
void AppendEscaped(absl::string_view v, bool escape_quote, std::string* out) {
  for (const char c : v) {
    if (c == '\\') {
      out->append("\\\\");
    } else if (c == '\n') {
      out->append("\\n");
    } else if (c == '"' && escape_quote) {
      out->append("\\\"");
    } else {
      out->push_back(c);
    }
  }
}

void AppendEscapedLabelValue(absl::string_view v, std::string* out) { AppendEscaped(v, true, out); }

void AppendEscapedHelp(absl::string_view v, std::string* out) { AppendEscaped(v, false, out); }

void AppendValue(double v, std::string* out) {
  if (std::isnan(v)) {
    out->append("NaN");
    return;
  }
  if (std::isinf(v)) {
    out->append(v > 0 ? "+Inf" : "-Inf");
    return;
  }
  char buf[64];
  std::to_chars_result r;
  if (v == std::trunc(v) && std::fabs(v) < 0x1p63) {
    r = std::to_chars(buf, buf + sizeof(buf), static_cast<std::int64_t>(v));
  } else {
    r = std::to_chars(buf, buf + sizeof(buf), v);  // shortest round-trip representation
  }
  out->append(buf, r.ptr);
}

void AppendValue(std::uint64_t v, std::string* out) {
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, r.ptr);
}

template <typename A, typename B>
bool LexLess(const A& a, const B& b) {
  return std::lexicographical_compare(
      a.begin(), a.end(), b.begin(), b.end(),
      [](absl::string_view x, absl::string_view y) { return x < y; });
}

std::vector<std::string> FormatBounds(const std::vector<double>& bounds) {
  std::vector<std::string> texts;
  for (const double b : bounds) texts.push_back(FormatValue(b));
  return texts;
}

void AppendSample(absl::string_view name, absl::string_view suffix, absl::string_view labels,
                  std::string* out) {
  absl::StrAppend(out, name, suffix);
  if (!labels.empty()) absl::StrAppend(out, "{", labels, "}");
  out->push_back(' ');
}

template <typename T>
constexpr absl::string_view TypeName() {
  if constexpr (std::is_same_v<T, Counter>) {
    return "counter";
  } else if constexpr (std::is_same_v<T, Histogram>) {
    return "histogram";
  } else {
    return "gauge";
  }
}

}  // namespace

bool IsValidMetricName(absl::string_view name) {
  if (name.empty()) return false;
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (!(IsAsciiLetter(c) || c == '_' || c == ':' || (i > 0 && IsAsciiDigit(c)))) return false;
  }
  return true;
}

bool IsValidLabelName(absl::string_view name) {
  if (name.empty()) return false;
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (!(IsAsciiLetter(c) || c == '_' || (i > 0 && IsAsciiDigit(c)))) return false;
  }
  return true;
}

std::string FormatValue(double v) {
  std::string out;
  AppendValue(v, &out);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Series.

double Counter::Value() const { return static_cast<double>(IntegerValue()) + FractionalValue(); }

void CallbackGauge::Set(std::function<double()> fn) {
  std::shared_ptr<const std::function<double()>> p;
  if (fn) p = std::make_shared<const std::function<double()>>(std::move(fn));
  std::lock_guard<std::mutex> lock(mu_);
  fn_.swap(p);
  // The old callback (now in p) is destroyed after the lock is released.
}

std::shared_ptr<const std::function<double()>> CallbackGauge::callback() const {
  std::lock_guard<std::mutex> lock(mu_);
  return fn_;
}

Histogram::Histogram(absl::Span<const double> bounds)
    : bounds_(bounds.data()),
      num_bounds_(bounds.size()),
      counts_(std::make_unique<std::atomic<std::uint64_t>[]>(bounds.size() + 1)) {}

std::vector<std::uint64_t> Histogram::CumulativeCounts() const {
  std::vector<std::uint64_t> out(num_bounds_ + 1);
  std::uint64_t total = 0;
  for (std::size_t i = 0; i <= num_bounds_; ++i) {
    total += counts_[i].load(std::memory_order_relaxed);
    out[i] = total;
  }
  return out;
}

std::uint64_t Histogram::Count() const { return CumulativeCounts().back(); }

// ---------------------------------------------------------------------------------------------
// Family.

template <typename T>
bool Family<T>::KeyLess::operator()(const std::vector<std::string>& a,
                                    const std::vector<std::string>& b) const {
  return LexLess(a, b);
}
template <typename T>
bool Family<T>::KeyLess::operator()(const std::vector<std::string>& a,
                                    absl::Span<const absl::string_view> b) const {
  return LexLess(a, b);
}
template <typename T>
bool Family<T>::KeyLess::operator()(absl::Span<const absl::string_view> a,
                                    const std::vector<std::string>& b) const {
  return LexLess(a, b);
}

template <typename T>
Family<T>::Family(std::string name, std::string help, std::vector<std::string> label_names,
                  std::vector<double> bounds)
    : FamilyBase(std::move(name), std::move(help), std::move(label_names)),
      bounds_(std::move(bounds)),
      le_texts_(FormatBounds(bounds_)) {}

template <typename T>
std::unique_ptr<T> Family<T>::NewSeries() const {
  if constexpr (std::is_same_v<T, Histogram>) {
    return std::unique_ptr<T>(new Histogram(bounds_));
  } else {
    return std::unique_ptr<T>(new T());
  }
}

template <typename T>
T& Family<T>::WithLabels(absl::Span<const absl::string_view> values) {
  if (values.size() != label_names_.size()) {
    std::lock_guard<std::mutex> lock(mu_);
    if (detached_ == nullptr) detached_ = NewSeries();
    return *detached_;
  }
  for (const absl::string_view v : values) {
    if (!IsValidUtf8(v)) {
      std::vector<std::string> clean;
      for (const absl::string_view w : values) clean.push_back(SanitizeUtf8(w));
      const std::vector<absl::string_view> views(clean.begin(), clean.end());
      return Resolve(views);
    }
  }
  return Resolve(values);
}

template <typename T>
absl::StatusOr<T*> Family<T>::TryWithLabels(absl::Span<const absl::string_view> values) {
  if (values.size() != label_names_.size()) {
    return absl::InvalidArgumentError(absl::StrCat("metric ", name_, " has ", label_names_.size(),
                                                   " labels, got ", values.size(), " values"));
  }
  return &WithLabels(values);
}

template <typename T>
T& Family<T>::Resolve(absl::Span<const absl::string_view> values) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = series_.find(values);
  if (it != series_.end()) return *it->second.series;
  Entry entry;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) entry.labels_text.push_back(',');
    absl::StrAppend(&entry.labels_text, label_names_[i], "=\"");
    AppendEscapedLabelValue(values[i], &entry.labels_text);
    entry.labels_text.push_back('"');
  }
  entry.series = NewSeries();
  T& series = *entry.series;
  series_.emplace(std::vector<std::string>(values.begin(), values.end()), std::move(entry));
  return series;
}

template <typename T>
void Family<T>::RenderTo(std::string* out) const {
  std::string body;
  if constexpr (std::is_same_v<T, CallbackGauge>) {
    // Snapshot under the lock, evaluate without it: callbacks may use the registry.
    std::vector<std::pair<const std::string*, std::shared_ptr<const std::function<double()>>>>
        callbacks;
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (const auto& [key, entry] : series_) {
        auto fn = entry.series->callback();
        if (fn != nullptr) callbacks.emplace_back(&entry.labels_text, std::move(fn));
      }
    }
    // Entries are never removed, so the label text pointers stay valid.
    for (const auto& [labels, fn] : callbacks) {
      AppendSample(name_, "", *labels, &body);
      AppendValue((*fn)(), &body);
      body.push_back('\n');
    }
  } else {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& [key, entry] : series_) {
      const T& s = *entry.series;
      if constexpr (std::is_same_v<T, Counter>) {
        AppendSample(name_, "", entry.labels_text, &body);
        const double fraction = s.FractionalValue();
        if (fraction == 0) {
          AppendValue(s.IntegerValue(), &body);
        } else {
          AppendValue(static_cast<double>(s.IntegerValue()) + fraction, &body);
        }
        body.push_back('\n');
      } else if constexpr (std::is_same_v<T, Gauge>) {
        AppendSample(name_, "", entry.labels_text, &body);
        AppendValue(s.Value(), &body);
        body.push_back('\n');
      } else {
        static_assert(std::is_same_v<T, Histogram>);
        const std::vector<std::uint64_t> counts = s.CumulativeCounts();
        const double sum = s.Sum();
        const std::string prefix =
            entry.labels_text.empty() ? std::string() : absl::StrCat(entry.labels_text, ",");
        for (std::size_t i = 0; i < counts.size(); ++i) {
          absl::StrAppend(&body, name_, "_bucket{", prefix, "le=\"",
                          i < le_texts_.size() ? le_texts_[i] : "+Inf", "\"} ");
          AppendValue(counts[i], &body);
          body.push_back('\n');
        }
        AppendSample(name_, "_sum", entry.labels_text, &body);
        AppendValue(sum, &body);
        body.push_back('\n');
        AppendSample(name_, "_count", entry.labels_text, &body);
        AppendValue(counts.back(), &body);
        body.push_back('\n');
      }
    }
  }
  if (body.empty()) return;
  absl::StrAppend(out, "# HELP ", name_);
  if (!help_.empty()) {
    out->push_back(' ');
    AppendEscapedHelp(help_, out);
  }
  absl::StrAppend(out, "\n# TYPE ", name_, " ", TypeName<T>(), "\n", body);
}

template class Family<Counter>;
template class Family<Gauge>;
template class Family<CallbackGauge>;
template class Family<Histogram>;

// ---------------------------------------------------------------------------------------------
// Registry.

Registry::Registry() = default;
Registry::~Registry() = default;

absl::Status Registry::CheckAndReserve(absl::string_view name,
                                       const std::vector<std::string>& label_names,
                                       bool histogram) {
  if (!IsValidMetricName(name)) {
    return absl::InvalidArgumentError(absl::StrCat("invalid metric name \"", absl::CEscape(name),
                                                   "\": must match [a-zA-Z_:][a-zA-Z0-9_:]*"));
  }
  for (std::size_t i = 0; i < label_names.size(); ++i) {
    const std::string& label = label_names[i];
    if (!IsValidLabelName(label)) {
      return absl::InvalidArgumentError(absl::StrCat("metric ", name, ": invalid label name \"",
                                                     absl::CEscape(label),
                                                     "\": must match [a-zA-Z_][a-zA-Z0-9_]*"));
    }
    if (absl::StartsWith(label, "__")) {
      return absl::InvalidArgumentError(
          absl::StrCat("metric ", name, ": label names starting with __ are reserved: ", label));
    }
    if (histogram && label == "le") {
      return absl::InvalidArgumentError(
          absl::StrCat("histogram ", name, ": label name \"le\" is reserved"));
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (label_names[j] == label) {
        return absl::InvalidArgumentError(
            absl::StrCat("metric ", name, ": duplicate label name ", label));
      }
    }
  }
  std::vector<std::string> samples = {std::string(name)};
  if (histogram) {
    for (const char* suffix : {"_bucket", "_sum", "_count"}) {
      samples.push_back(absl::StrCat(name, suffix));
    }
  }
  for (const std::string& s : samples) {
    if (sample_names_.contains(s)) {
      return absl::AlreadyExistsError(
          absl::StrCat("metric ", name, ": sample name ", s, " is already registered"));
    }
  }
  sample_names_.insert(samples.begin(), samples.end());
  return absl::OkStatus();
}

template <typename T>
absl::StatusOr<Family<T>*> Registry::Add(absl::string_view name, absl::string_view help,
                                         std::vector<std::string> label_names,
                                         std::vector<double> bounds) {
  std::lock_guard<std::mutex> lock(mu_);
  if (absl::Status s = CheckAndReserve(name, label_names, std::is_same_v<T, Histogram>); !s.ok()) {
    return s;
  }
  const bool unlabelled = label_names.empty();
  auto family = std::unique_ptr<Family<T>>(new Family<T>(
      std::string(name), std::string(help), std::move(label_names), std::move(bounds)));
  Family<T>* raw = family.get();
  // An unlabelled family always has its single series, so it renders from the start.
  if (unlabelled) raw->WithLabels({});
  families_.push_back(std::move(family));
  return raw;
}

absl::StatusOr<CounterFamily*> Registry::AddCounter(absl::string_view name, absl::string_view help,
                                                    std::vector<std::string> label_names) {
  if (!absl::EndsWith(name, "_total") || name.size() == 6) {
    return absl::InvalidArgumentError(
        absl::StrCat("counter name \"", absl::CEscape(name), "\" must end in _total"));
  }
  return Add<Counter>(name, help, std::move(label_names), {});
}

absl::StatusOr<GaugeFamily*> Registry::AddGauge(absl::string_view name, absl::string_view help,
                                                std::vector<std::string> label_names) {
  return Add<Gauge>(name, help, std::move(label_names), {});
}

absl::StatusOr<CallbackGaugeFamily*> Registry::AddCallbackGauge(
    absl::string_view name, absl::string_view help, std::vector<std::string> label_names) {
  return Add<CallbackGauge>(name, help, std::move(label_names), {});
}

absl::StatusOr<HistogramFamily*> Registry::AddHistogram(absl::string_view name,
                                                        absl::string_view help,
                                                        std::vector<double> bucket_bounds,
                                                        std::vector<std::string> label_names) {
  if (!bucket_bounds.empty() && bucket_bounds.back() == std::numeric_limits<double>::infinity()) {
    bucket_bounds.pop_back();
  }
  for (std::size_t i = 0; i < bucket_bounds.size(); ++i) {
    if (!std::isfinite(bucket_bounds[i])) {
      return absl::InvalidArgumentError(absl::StrCat(
          "histogram ", name, ": bucket bound ", FormatValue(bucket_bounds[i]), " is not finite"));
    }
    if (i > 0 && !(bucket_bounds[i] > bucket_bounds[i - 1])) {
      return absl::InvalidArgumentError(
          absl::StrCat("histogram ", name, ": bucket bounds must be strictly increasing"));
    }
  }
  return Add<Histogram>(name, help, std::move(label_names), std::move(bucket_bounds));
}

std::string Registry::Render() const {
  std::vector<const FamilyBase*> families;
  {
    std::lock_guard<std::mutex> lock(mu_);
    families.reserve(families_.size());
    for (const auto& f : families_) families.push_back(f.get());
  }
  // Families are never removed, and rendering them needs no registry lock.
  std::string out;
  for (const FamilyBase* f : families) f->RenderTo(&out);
  return out;
}

}  // namespace hh::metrics
